"""The metric of imitation (Calinon & Billard): how likely a trajectory is under a model.

L = sum_j log p(xi_j) over the N samples xi_j = (t_j, x_j) of a trajectory, p being the
learned mixture over (time, task-space position). Higher is better; L / N, the mean
log-likelihood per sample, compares trajectories of different lengths.
"""

from __future__ import annotations

import numpy as np

from tutelage.learning.gmm import GaussianMixture
from tutelage.learning.validation import finite_array


def imitation_metric(model: GaussianMixture, times: np.ndarray, trajectory: np.ndarray) -> float:
    """L for a trajectory (N, D - 1) at times (N,) under a mixture over D = 1 + task dimensions."""
    times = finite_array("times", times, (None,))
    trajectory = finite_array("trajectory", trajectory, (times.size, model.n_features - 1))
    return float(model.log_pdf(np.column_stack([times, trajectory])).sum())
