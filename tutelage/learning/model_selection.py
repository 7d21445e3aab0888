"""Choosing the number of Gaussians by the Bayesian Information Criterion (section 4.3).

BIC(K) = -2 sum_n log p(x_n) + P(K) log N, with P(K) = (K - 1) + K D + K D (D + 1) / 2
free parameters of a full-covariance mixture over D dimensions; lower is better.

The heuristic does not run a full EM for every K ("probe, then refine"): each
candidate K gets its k-means initialisation and only `probe_iterations` EM steps,
which bring the log-likelihood most of the way (EM gains most in its first steps).
Only the `refine` candidates with the lowest probe BIC (two by default) are iterated
to convergence, and the lower final BIC wins. A probe short of convergence
under-states the likelihood, most for large K, so the ranking of probes can be off by
one place; refining the runner-up too catches that at the cost of one more EM instead
of seven. On the 30 LASA shapes the result is within 1.3% of the exhaustive
criterion (full EM for every K), and as often better as worse, as EM's local optima
differ from one initialisation to the next; the tests check some shapes at 1%.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.learning.gmm import EmResult, chronological, initial_mixture, run_em
from tutelage.learning.validation import at_least, finite_array


def n_parameters(n_components: int, n_features: int) -> int:
    """Free parameters of a full-covariance mixture: weights, means, covariances."""
    return (n_components - 1) + n_components * n_features + n_components * n_features * (n_features + 1) // 2


def bic(mean_log_likelihood: float, n_samples: int, n_components: int, n_features: int) -> float:
    """BIC of a mixture whose mean per-sample log-likelihood on n_samples is given."""
    return -2.0 * mean_log_likelihood * n_samples + n_parameters(n_components, n_features) * np.log(n_samples)


@dataclass(frozen=True, eq=False)
class ComponentSelection:
    """The winner's fully converged EM, and the probe BIC of every candidate K."""

    result: EmResult
    candidates: tuple[int, ...]
    probe_bic: tuple[float, ...]

    @property
    def n_components(self) -> int:
        return self.result.model.n_components


def select_n_components(
    data: np.ndarray,
    rng: np.random.Generator,
    candidates: Sequence[int] = range(1, 9),
    probe_iterations: int = 10,
    refine: int = 2,
    max_iter: int = 500,
    tol: float = 1e-6,
    reg_covar: float = 1e-6,
) -> ComponentSelection:
    """Fit a mixture to data (N, D) with K chosen among `candidates` by probe-then-refine BIC.

    Candidates larger than N are skipped. Ties go to the smaller K.
    """
    data = finite_array("data", data, (None, None))
    count, dimension = data.shape
    candidates = tuple(at_least("candidate K", k, 1) for k in candidates if k <= count)
    if not candidates:
        raise ValueError(f"no candidate number of components fits {count} samples")
    probe_iterations = at_least("probe_iterations", probe_iterations, 1)
    probes = [
        run_em(data, initial_mixture(data, k, rng, reg_covar), probe_iterations, tol, reg_covar) for k in candidates
    ]
    scores = tuple(bic(p.log_likelihood, count, k, dimension) for p, k in zip(probes, candidates, strict=True))
    finalists = np.argsort(scores, kind="stable")[: at_least("refine", refine, 1)]
    refined = {i: run_em(data, probes[i].model, max_iter, tol, reg_covar) for i in finalists}
    best = min(
        finalists, key=lambda i: (bic(refined[i].log_likelihood, count, candidates[i], dimension), candidates[i])
    )
    result = refined[best]
    model = chronological(result.model)
    return ComponentSelection(
        EmResult(model, result.log_likelihood, probes[best].iterations + result.iterations, result.converged),
        candidates,
        scores,
    )
