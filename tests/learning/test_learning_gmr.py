"""GMR against the gmr package, and the product of Gaussians over two frames."""

import gmr as peer
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import multivariate_normal

from tutelage.learning.gmm import GaussianMixture, fit_gmm
from tutelage.learning.gmr import GaussianSeries, product_of_gaussians, regress, transform_gaussians


def _random_mixture(rng, components, dimension):
    factors = rng.normal(size=(components, dimension, dimension))
    covariances = factors @ factors.transpose(0, 2, 1) + 0.1 * np.eye(dimension)
    return GaussianMixture(rng.dirichlet(np.ones(components)), rng.normal(size=(components, dimension)), covariances)


def _peer_of(model):
    return peer.GMM(model.n_components, priors=model.weights, means=model.means, covariances=model.covariances)


@pytest.mark.parametrize("input_dims", [[0], [0, 2]])
def test_regression_equals_the_gmr_package(input_dims):
    rng = np.random.default_rng(0)
    model = _random_mixture(rng, 5, 4)
    inputs = rng.normal(size=(40, len(input_dims)))
    ours = regress(model, inputs, input_dims)
    theirs = _peer_of(model)
    assert ours.means == pytest.approx(theirs.predict(input_dims, inputs), rel=1e-8, abs=1e-8)
    covariances = np.array([theirs.condition(input_dims, x).to_mvn().covariance for x in inputs])
    assert ours.covariances == pytest.approx(covariances, rel=1e-8, abs=1e-8)


def test_regression_of_a_fitted_movement_equals_the_gmr_package():
    rng = np.random.default_rng(1)
    t = np.tile(np.linspace(0.0, 2.0, 100), 5)
    data = np.column_stack(
        [t, np.sin(3 * t) + rng.normal(0, 0.05, t.size), np.cos(2 * t) + rng.normal(0, 0.05, t.size)]
    )
    model = fit_gmm(data, 6, rng).model
    query = np.linspace(0.0, 2.0, 100)
    ours = regress(model, query)
    assert ours.means == pytest.approx(_peer_of(model).predict([0], query[:, None]), rel=1e-8, abs=1e-8)
    assert np.abs(ours.means[:, 0] - np.sin(3 * query)).max() < 0.1


def test_one_gaussian_conditions_in_closed_form():
    covariance = np.array([[2.0, 0.6], [0.6, 1.0]])
    model = GaussianMixture(np.ones(1), np.array([[1.0, -1.0]]), covariance[None])
    result = regress(model, np.array([3.0]))
    assert result.means[0, 0] == pytest.approx(-1.0 + 0.6 / 2.0 * (3.0 - 1.0))
    assert result.covariances[0, 0, 0] == pytest.approx(1.0 - 0.6**2 / 2.0)


def test_far_from_the_data_the_weights_stay_normalised():
    model = _random_mixture(np.random.default_rng(2), 3, 3)
    result = regress(model, np.array([1e3, -1e3]))
    assert np.all(np.isfinite(result.means)) and np.all(np.isfinite(result.covariances))


def test_regression_needs_an_output_axis():
    model = _random_mixture(np.random.default_rng(3), 2, 2)
    with pytest.raises(ValueError, match="input_dims"):
        regress(model, np.zeros((3, 2)), [0, 1])
    with pytest.raises(ValueError, match=r"inputs must have shape \(N, 1\)"):
        regress(model, np.zeros((3, 2)), [0])


def test_product_of_one_dimensional_gaussians_in_closed_form():
    first = GaussianSeries(np.array([[0.0]]), np.array([[[1.0]]]))
    second = GaussianSeries(np.array([[3.0]]), np.array([[[2.0]]]))
    product = product_of_gaussians(first, second)
    assert product.covariances[0, 0, 0] == pytest.approx(1.0 / (1.0 + 0.5))
    assert product.means[0, 0] == pytest.approx((0.0 / 1.0 + 3.0 / 2.0) * (2.0 / 3.0))


def test_product_density_is_proportional_to_the_product_of_densities():
    rng = np.random.default_rng(4)
    a, b = (_random_mixture(rng, 1, 3) for _ in range(2))
    first = GaussianSeries(a.means, a.covariances)
    second = GaussianSeries(b.means, b.covariances)
    product = product_of_gaussians(first, second)
    points = rng.normal(size=(20, 3))
    ratio = (
        multivariate_normal(a.means[0], a.covariances[0]).logpdf(points)
        + multivariate_normal(b.means[0], b.covariances[0]).logpdf(points)
        - multivariate_normal(product.means[0], product.covariances[0]).logpdf(points)
    )
    assert np.ptp(ratio) == pytest.approx(0.0, abs=1e-9)


def test_two_frames_combine_into_the_better_constrained_estimate():
    """Calinon & Billard's two-object constraint: each frame's GMR, expressed in the world, multiplied."""
    steps = 50
    target = np.array([0.4, 0.1, 0.9])
    tight, loose = 0.005**2 * np.eye(3), 0.05**2 * np.eye(3)
    frame_rotation = Rotation.from_euler("z", 30, degrees=True).as_matrix()
    frame_origin = np.array([0.5, 0.0, 0.8])
    in_frame = GaussianSeries(
        np.tile(frame_rotation.T @ (target - frame_origin), (steps, 1)), np.tile(tight, (steps, 1, 1))
    )
    world_1 = transform_gaussians(in_frame, frame_rotation, frame_origin)
    world_2 = GaussianSeries(np.tile(target + 0.03, (steps, 1)), np.tile(loose, (steps, 1, 1)))
    combined = product_of_gaussians(world_1, world_2)
    assert world_1.means == pytest.approx(np.tile(target, (steps, 1)))
    assert np.linalg.norm(combined.means - target, axis=1).max() < 0.001
    assert np.all(np.linalg.eigvalsh(combined.covariances) < 0.005**2)


def test_product_needs_matching_shapes():
    with pytest.raises(ValueError, match="same shapes"):
        product_of_gaussians(
            GaussianSeries(np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1))),
            GaussianSeries(np.zeros((3, 3)), np.tile(np.eye(3), (3, 1, 1))),
        )
