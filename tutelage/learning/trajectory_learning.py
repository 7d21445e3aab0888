"""Learning one time-indexed movement from demonstrations given as plain arrays.

The core of section 4.3 without the task-space pool: demonstrations (N_k, D) at times
(N_k,) are put on a common time base of T steps (`tutelage.learning.dtw`), a GMM over
(t, x) is fitted with K chosen by BIC, and GMR reproduces the movement as a mean and
covariance at every step. Used by `skill_learning` for the selected task space and on
its own for any D-dimensional movement (e.g. the LASA handwriting shapes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.learning.dtw import dtw_batch, normalize_time, resample
from tutelage.learning.gmm import GaussianMixture
from tutelage.learning.gmr import GaussianSeries, regress
from tutelage.learning.model_selection import ComponentSelection, select_n_components
from tutelage.learning.validation import at_least, positive


def time_data(aligned: np.ndarray, duration: float) -> np.ndarray:
    """Stack aligned demonstrations (n, T, D) into GMM samples (n T, 1 + D) of (t, x), t in 0..duration s."""
    count, steps, _ = aligned.shape
    times = np.tile(np.linspace(0.0, positive("duration", duration), steps), count)
    return np.column_stack([times, aligned.reshape(count * steps, -1)])


def fit_trajectory_model(
    aligned: np.ndarray, duration: float, rng: np.random.Generator, max_components: int = 8
) -> ComponentSelection:
    """GMM over (t, x) of aligned demonstrations (n, T, D), K chosen by BIC among 1..max_components."""
    candidates = range(1, at_least("max_components", max_components, 1) + 1)
    return select_n_components(time_data(aligned, duration), rng, candidates)


@dataclass(frozen=True, eq=False)
class TrajectoryModel:
    """A GMM over (t, x) with axis 0 the time in seconds, on a base of `time_steps` over `duration`."""

    gmm: GaussianMixture
    duration: float
    time_steps: int

    def times(self) -> np.ndarray:
        """(T,) the time base in seconds."""
        return np.linspace(0.0, self.duration, self.time_steps)

    def reproduce(self) -> GaussianSeries:
        """GMR at every step of the time base: means (T, D), covariances (T, D, D)."""
        return regress(self.gmm, self.times())


def learn_trajectories(
    times: Sequence[np.ndarray],
    trajectories: Sequence[np.ndarray],
    time_steps: int = 100,
    max_components: int = 8,
    seed: int = 0,
    window: int | None = None,
) -> TrajectoryModel:
    """Learn a movement from demonstrations (N_k, D) at times (N_k,): DTW, GMM with BIC, ready for GMR.

    The duration of the time base is the mean demonstration duration.
    """
    alignment = normalize_time(times, trajectories, time_steps, window)
    duration = float(np.mean([np.asarray(t, dtype=float)[-1] - np.asarray(t, dtype=float)[0] for t in times]))
    selection = fit_trajectory_model(alignment.trajectories, duration, np.random.default_rng(seed), max_components)
    return TrajectoryModel(selection.result.model, duration, time_steps)


@dataclass(frozen=True, eq=False)
class ReproductionError:
    """How far a reproduction (T, D) is from demonstrations, each resampled to T steps.

    rmse: per demonstration, sqrt(mean_t |r_t - x_t|^2) step by step (no warping).
    dtw: per demonstration, the DTW distance (sqrt of the summed squared distances along
    the best warping path, dtaidistance's convention), so timing differences are forgiven.
    Both (n,), in the units of the data.
    """

    rmse: np.ndarray
    dtw: np.ndarray


def reproduction_error(
    reproduction: np.ndarray, times: Sequence[np.ndarray], trajectories: Sequence[np.ndarray]
) -> ReproductionError:
    """Compare a reproduction (T, D) with demonstrations (N_k, D) at times (N_k,)."""
    steps = reproduction.shape[0]
    resampled = np.stack([resample(t, x, steps) for t, x in zip(times, trajectories, strict=True)])
    rmse = np.sqrt(((resampled - reproduction[None]) ** 2).sum(axis=2).mean(axis=1))
    distances, _ = dtw_batch(np.repeat(reproduction[None], len(resampled), axis=0), resampled, paths=False)
    return ReproductionError(rmse, distances)
