"""The consistency score of eq. (8) and the ranking of the task-space pool.

For n time-aligned demonstrations x_k(t) in a task space, the inter-trial variance at
step t is the trace of their sample covariance,

    sigma_t = 1/(n - 1) sum_k |x_k(t) - mean_k x_k(t)|^2       (m^2 for positions, rad^2 for angles),

the summed per-axis variance, invariant to the orientation of the task frame. The score

    C = sum_t 1 / (1 + s sigma_t)                                                    (8)

lies in (0, T]; its per-step terms are what Fig. 12 of the paper plots. The default
scale s = 1e4 m^-2 is one over (1 cm)^2: a phase in which the demonstrations spread by
1 cm RMS (summed over the axes) scores 1/2 per step, a millimetre-tight one about 1.
For angle spaces the default is s = 1 / (0.1 rad)^2.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from tutelage.learning.validation import finite_array, positive

POSITION_SCALE = 1e4  # m^-2
ANGLE_SCALE = 1e2  # rad^-2
TIE = 1e-9
"""Scores closer than this share of their size tie. Spaces that differ by a constant offset
score alike up to rounding: the feature points of an object that is the same in every
demonstration, expressed in that object's own frame (the one bottle of every pour)."""


@dataclass(frozen=True, eq=False)
class SpaceScore:
    """The consistency of one task space: score C and its (T,) per-step terms."""

    name: str
    score: float
    terms: np.ndarray


def inter_trial_variance(aligned: np.ndarray) -> np.ndarray:
    """sigma_t (T,) of aligned demonstrations (n, T, D), n >= 2."""
    aligned = finite_array("aligned demonstrations", aligned, (None, None, None))
    if aligned.shape[0] < 2:
        raise ValueError(f"the inter-trial variance needs at least 2 demonstrations, got {aligned.shape[0]}")
    return aligned.var(axis=0, ddof=1).sum(axis=1)


def consistency_terms(aligned: np.ndarray, scale: float = POSITION_SCALE) -> np.ndarray:
    """The (T,) terms 1 / (1 + s sigma_t) of eq. (8)."""
    return 1.0 / (1.0 + positive("scale", scale) * inter_trial_variance(aligned))


def score_space(name: str, aligned: np.ndarray, scale: float = POSITION_SCALE) -> SpaceScore:
    """Eq. (8) for one task space of aligned demonstrations (n, T, D)."""
    terms = consistency_terms(aligned, scale)
    return SpaceScore(name, float(terms.sum()), terms)


def tied(a: float, b: float) -> bool:
    """Whether two scores tie (see `TIE`)."""
    return abs(a - b) <= TIE * max(abs(a), abs(b))


def rank(scores: Iterable[SpaceScore], tie_break: Callable[[SpaceScore], float] | None = None) -> list[SpaceScore]:
    """Scores from the most to the least consistent space.

    Tied scores are ordered by `tie_break` (higher first), or else keep the input order.
    """
    ordered = sorted(scores, key=lambda s: -s.score)
    if tie_break is None:
        return ordered
    ranked: list[SpaceScore] = []
    while ordered:
        ties = [s for s in ordered if tied(s.score, ordered[0].score)]
        ranked += sorted(ties, key=lambda s: -tie_break(s))
        ordered = [s for s in ordered if s not in ties]
    return ranked
