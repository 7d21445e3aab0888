"""Gaussian mixture models (eq. 9) and their batch EM with k-means initialisation.

p(x) = sum_k pi_k N(x; mu_k, Sigma_k) over D-dimensional samples x (for a movement,
x = (t, task-space position) with t in seconds). EM alternates responsibilities
gamma_nk = pi_k N(x_n; mu_k, Sigma_k) / p(x_n) with the weighted maximum-likelihood
update of pi, mu, Sigma; every covariance gets `reg_covar` * I added after its update
(the regularisation of scikit-learn's GaussianMixture, so the two compare like for like)
to keep it positive definite when a component collapses onto a line of samples. The
initial partition is k-means++ / Lloyd on the standardised data (each axis scaled to
unit variance, so seconds and metres weigh alike). Fitted components are ordered by
their mean along axis 0 (time), so saved models read chronologically.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tutelage.learning.kmeans import kmeans
from tutelage.learning.validation import at_least, finite_array, positive

_LOG_2PI = np.log(2.0 * np.pi)
MIN_RESPONSIBILITY = 10.0 * np.finfo(float).eps  # floor on a component's summed responsibility


def log_sum_exp(values: np.ndarray) -> np.ndarray:
    """log(sum_k exp(values[n, k])) (N, K) -> (N,), stable; a row of -inf gives -inf."""
    peak = values.max(axis=1)
    finite_peak = np.where(np.isfinite(peak), peak, 0.0)
    with np.errstate(divide="ignore"):
        return finite_peak + np.log(np.exp(values - finite_peak[:, None]).sum(axis=1))


@dataclass(frozen=True, eq=False)
class GaussianMixture:
    """weights (K,) summing to 1, means (K, D), covariances (K, D, D) symmetric positive definite."""

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray

    def __post_init__(self) -> None:
        weights = finite_array("weights", self.weights, (None,))
        count = weights.size
        means = finite_array("means", self.means, (count, None))
        dimension = means.shape[1]
        covariances = finite_array("covariances", self.covariances, (count, dimension, dimension))
        if (weights < 0).any() or abs(weights.sum() - 1.0) > 1e-6:
            raise ValueError(f"weights must be >= 0 and sum to 1, got sum {weights.sum()}")
        if not np.allclose(covariances, covariances.transpose(0, 2, 1), rtol=1e-8, atol=1e-12):
            raise ValueError("covariances must be symmetric")
        try:
            cholesky = np.linalg.cholesky(covariances)
        except np.linalg.LinAlgError:
            raise ValueError("covariances must be positive definite") from None
        object.__setattr__(self, "weights", weights)
        object.__setattr__(self, "means", means)
        object.__setattr__(self, "covariances", covariances)
        # L^-1 with Sigma = L L^T: the Mahalanobis distance is |L^-1 (x - mu)|^2.
        object.__setattr__(self, "_whitening", np.linalg.inv(cholesky))
        object.__setattr__(self, "_log_det", 2.0 * np.log(np.diagonal(cholesky, axis1=1, axis2=2)).sum(axis=1))

    @property
    def n_components(self) -> int:
        return self.weights.size

    @property
    def n_features(self) -> int:
        return self.means.shape[1]

    def weighted_log_densities(self, data: np.ndarray) -> np.ndarray:
        """log(pi_k N(x_n; mu_k, Sigma_k)) for data (N, D) -> (N, K)."""
        data = finite_array("data", data, (None, self.n_features))
        whitened = (data[None] - self.means[:, None]) @ self._whitening.transpose(0, 2, 1)  # (K, N, D)
        log_pdf = -0.5 * (self.n_features * _LOG_2PI + self._log_det[:, None] + (whitened**2).sum(axis=2))
        with np.errstate(divide="ignore"):
            return (np.log(self.weights)[:, None] + log_pdf).T

    def log_pdf(self, data: np.ndarray) -> np.ndarray:
        """log p(x_n) for data (N, D) -> (N,)."""
        return log_sum_exp(self.weighted_log_densities(data))

    def marginal(self, dims: list[int]) -> GaussianMixture:
        """The mixture of the marginals over the axes `dims`."""
        dims = list(dims)
        return GaussianMixture(self.weights, self.means[:, dims], self.covariances[:, dims][:, :, dims])


@dataclass(frozen=True, eq=False)
class EmResult:
    """A fitted mixture with its mean per-sample log-likelihood on the training data."""

    model: GaussianMixture
    log_likelihood: float
    iterations: int
    converged: bool


def responsibilities(model: GaussianMixture, data: np.ndarray) -> tuple[np.ndarray, float]:
    """E-step: gamma (N, K) and the mean log-likelihood of data (N, D)."""
    weighted = model.weighted_log_densities(data)
    log_p = log_sum_exp(weighted)
    return np.exp(weighted - log_p[:, None]), float(log_p.mean())


def scatter(data: np.ndarray, gamma: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """sum_n gamma_nk (x_n - c_k)(x_n - c_k)^T for data (N, D), gamma (N, K), centres (K, D) -> (K, D, D)."""
    diff = data[None] - centres[:, None]
    sums = (diff * gamma.T[:, :, None]).transpose(0, 2, 1) @ diff
    return 0.5 * (sums + sums.transpose(0, 2, 1))  # exactly symmetric despite rounding


def _maximise(data: np.ndarray, gamma: np.ndarray, reg_covar: float) -> GaussianMixture:
    """M-step: the maximum-likelihood mixture for responsibilities gamma (N, K)."""
    mass = gamma.sum(axis=0) + MIN_RESPONSIBILITY
    means = gamma.T @ data / mass[:, None]
    covariances = scatter(data, gamma, means) / mass[:, None, None] + reg_covar * np.eye(data.shape[1])
    return GaussianMixture(mass / mass.sum(), means, covariances)


def chronological(model: GaussianMixture) -> GaussianMixture:
    """The same mixture with its components sorted by their mean along axis 0."""
    order = np.argsort(model.means[:, 0], kind="stable")
    return GaussianMixture(model.weights[order], model.means[order], model.covariances[order])


def initial_mixture(
    data: np.ndarray, n_components: int, rng: np.random.Generator, reg_covar: float = 1e-6
) -> GaussianMixture:
    """The mixture of the k-means partition of data (N, D) (hard responsibilities)."""
    data = finite_array("data", data, (None, None))
    count = at_least("n_components", n_components, 1)
    if count > data.shape[0]:
        raise ValueError(f"n_components ({count}) exceeds the number of samples ({data.shape[0]})")
    spread = data.std(axis=0)
    standardised = (data - data.mean(axis=0)) / np.where(spread > 0, spread, 1.0)
    labels = kmeans(standardised, count, rng)
    return _maximise(data, np.eye(count)[labels], positive("reg_covar", reg_covar))


def run_em(
    data: np.ndarray,
    model: GaussianMixture,
    max_iter: int = 500,
    tol: float = 1e-6,
    reg_covar: float = 1e-6,
) -> EmResult:
    """Iterate EM from `model` on data (N, D) until the mean log-likelihood gains less than `tol`."""
    data = finite_array("data", data, (None, model.n_features))
    previous = -np.inf
    for iteration in range(1, at_least("max_iter", max_iter, 1) + 1):
        gamma, log_likelihood = responsibilities(model, data)
        if log_likelihood - previous < tol:
            return EmResult(model, log_likelihood, iteration - 1, True)
        previous = log_likelihood
        model = _maximise(data, gamma, reg_covar)
    return EmResult(model, float(model.log_pdf(data).mean()), max_iter, False)


def fit_gmm(
    data: np.ndarray,
    n_components: int,
    rng: np.random.Generator,
    max_iter: int = 500,
    tol: float = 1e-6,
    reg_covar: float = 1e-6,
) -> EmResult:
    """Batch EM with k-means initialisation on data (N, D); components in chronological order."""
    result = run_em(data, initial_mixture(data, n_components, rng, reg_covar), max_iter, tol, reg_covar)
    return EmResult(chronological(result.model), result.log_likelihood, result.iterations, result.converged)
