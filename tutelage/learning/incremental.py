"""Incremental learning of a mixture without the old data: Calinon & Billard's "direct update".

The model learned so far (pi0, mu0, Sigma0) keeps, for each component, only its summed
responsibility on the data it has seen, E0_k = sum_old gamma_k (= pi0_k N_old at
convergence). EM is then iterated on the new data X alone, each M-step merging the old
statistics in closed form:

    E_k     = sum_n gamma_nk                       (responsibilities under the current model)
    pi_k    = (E0_k + E_k) / sum_j (E0_j + E_j)
    mu_k    = (mu0_k E0_k + sum_n gamma_nk x_n) / (E0_k + E_k)
    Sigma_k = ((Sigma0_k + (mu0_k - mu_k)(mu0_k - mu_k)^T) E0_k
               + sum_n gamma_nk (x_n - mu_k)(x_n - mu_k)^T) / (E0_k + E_k)  (+ reg_covar I)

and the new summed responsibilities are E0 + E. For a single Gaussian this is exactly
the pooled mean and covariance of old and new data. Component order is kept, so the
sums stay attached to their components.
"""

from __future__ import annotations

import numpy as np

from tutelage.learning.gmm import MIN_RESPONSIBILITY, GaussianMixture, responsibilities, scatter
from tutelage.learning.validation import at_least, finite_array


def direct_update(
    model: GaussianMixture,
    responsibility_sums: np.ndarray,
    data: np.ndarray,
    max_iter: int = 200,
    tol: float = 1e-6,
    reg_covar: float = 1e-6,
) -> tuple[GaussianMixture, np.ndarray]:
    """Update `model` with new data (N, D) given the old summed responsibilities (K,).

    Returns the updated mixture and its summed responsibilities (K,) over old + new data.
    """
    old_sums = finite_array("responsibility_sums", responsibility_sums, (model.n_components,))
    if (old_sums < 0).any():
        raise ValueError("responsibility_sums must be >= 0")
    data = finite_array("data", data, (None, model.n_features))
    old_means, old_covariances = model.means, model.covariances
    current, previous = model, -np.inf
    for _ in range(at_least("max_iter", max_iter, 1)):
        gamma, log_likelihood = responsibilities(current, data)
        if log_likelihood - previous < tol:
            break
        previous = log_likelihood
        total = old_sums + gamma.sum(axis=0) + MIN_RESPONSIBILITY
        means = (old_means * old_sums[:, None] + gamma.T @ data) / total[:, None]
        shift = old_means - means
        merged = (old_covariances + shift[:, :, None] * shift[:, None, :]) * old_sums[:, None, None]
        covariances = (merged + scatter(data, gamma, means)) / total[:, None, None]
        current = GaussianMixture(total / total.sum(), means, covariances + reg_covar * np.eye(data.shape[1]))
    else:
        gamma, _ = responsibilities(current, data)
    return current, old_sums + gamma.sum(axis=0)
