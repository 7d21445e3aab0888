"""Gaussian Mixture Regression and the product of Gaussians over two frames.

GMR conditions a joint mixture p(x_in, x_out) on inputs x_in (for a movement, the
time t) and returns p(x_out | x_in), itself a mixture with weights
h_k(x_in) ~ pi_k N(x_in; mu_k,in, Sigma_k,in), means
m_k = mu_k,out + Sigma_k,out-in Sigma_k,in^-1 (x_in - mu_k,in) and covariances
C_k = Sigma_k,out - Sigma_k,out-in Sigma_k,in^-1 Sigma_k,in-out. It is summarised by
its exact first two moments (the law of total covariance):

    mean = sum_k h_k m_k,   covariance = sum_k h_k (C_k + m_k m_k^T) - mean mean^T.

Calinon & Billard combine the constraints of several frames (e.g. a movement learned
relative to two objects) by the product p(x|t) = p1(x|t) p2(x|t): once both GMR
outputs are expressed in a common frame (`transform_gaussians`), the product of two
Gaussians is the Gaussian with precision Sigma^-1 = Sigma1^-1 + Sigma2^-1 and mean
Sigma (Sigma1^-1 mu1 + Sigma2^-1 mu2), computed at every time step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.learning.gmm import GaussianMixture, log_sum_exp
from tutelage.learning.validation import finite_array


@dataclass(frozen=True, eq=False)
class GaussianSeries:
    """Gaussians along Q query points: means (Q, D), covariances (Q, D, D)."""

    means: np.ndarray
    covariances: np.ndarray


def regress(model: GaussianMixture, inputs: np.ndarray, input_dims: Sequence[int] = (0,)) -> GaussianSeries:
    """GMR: p(x_out | x_in) of a mixture at inputs (Q, |input_dims|) (or (Q,) for one input).

    The output axes are all axes not in `input_dims`, in increasing order.
    """
    input_dims = list(input_dims)
    output_dims = [d for d in range(model.n_features) if d not in input_dims]
    if not input_dims or not output_dims or len(set(input_dims)) != len(input_dims):
        raise ValueError(f"input_dims must name distinct axes leaving at least one output, got {input_dims}")
    inputs = np.asarray(inputs, dtype=float)
    inputs = finite_array("inputs", inputs[:, None] if inputs.ndim == 1 else inputs, (None, len(input_dims)))
    cov = model.covariances
    cov_in = cov[:, input_dims][:, :, input_dims]
    cov_out_in = cov[:, output_dims][:, :, input_dims]
    gain = np.linalg.solve(cov_in, cov_out_in.transpose(0, 2, 1)).transpose(0, 2, 1)  # (K, O, I)
    conditional_cov = cov[:, output_dims][:, :, output_dims] - gain @ cov_out_in.transpose(0, 2, 1)
    offsets = inputs[:, None] - model.means[None, :, input_dims]  # (Q, K, I)
    component_means = model.means[None, :, output_dims] + np.einsum("koi,qki->qko", gain, offsets)
    weighted = model.marginal(input_dims).weighted_log_densities(inputs)
    h = np.exp(weighted - log_sum_exp(weighted)[:, None])  # (Q, K)
    means = np.einsum("qk,qko->qo", h, component_means)
    second_moment = np.einsum("qk,koe->qoe", h, conditional_cov) + np.einsum(
        "qk,qko,qke->qoe", h, component_means, component_means
    )
    covariances = second_moment - means[:, :, None] * means[:, None, :]
    return GaussianSeries(means, 0.5 * (covariances + covariances.transpose(0, 2, 1)))


def transform_gaussians(series: GaussianSeries, rotation: np.ndarray, translation: np.ndarray) -> GaussianSeries:
    """Express Gaussians given in a frame in its parent: mu' = R mu + p, Sigma' = R Sigma R^T.

    rotation: (D, D) or (Q, D, D) parent-from-frame; translation: (D,) or (Q, D) frame origin.
    """
    rotation = np.asarray(rotation, dtype=float)
    means = np.einsum("...ij,...j->...i", rotation, series.means) + np.asarray(translation, dtype=float)
    covariances = rotation @ series.covariances @ np.swapaxes(rotation, -1, -2)
    return GaussianSeries(means, covariances)


def product_of_gaussians(first: GaussianSeries, second: GaussianSeries) -> GaussianSeries:
    """The normalised product of two Gaussians at each of Q points: (Q, D) and (Q, D, D) each."""
    if first.means.shape != second.means.shape or first.covariances.shape != second.covariances.shape:
        raise ValueError(f"both series must have the same shapes, got {first.means.shape} and {second.means.shape}")
    precision_1 = np.linalg.inv(first.covariances)
    precision_2 = np.linalg.inv(second.covariances)
    covariances = np.linalg.inv(precision_1 + precision_2)
    information = np.einsum("qij,qj->qi", precision_1, first.means) + np.einsum("qij,qj->qi", precision_2, second.means)
    means = np.einsum("qij,qj->qi", covariances, information)
    return GaussianSeries(means, 0.5 * (covariances + covariances.transpose(0, 2, 1)))
