"""Meshes: parts at their size and place, Gaussian ellipsoids and tubes at the stated Mahalanobis distance."""

import numpy as np
import pytest

from tutelage.description.objects import Part, glass
from tutelage.description.shapes import Box, Capsule, Cylinder, Sphere
from tutelage.viewer.meshes import ellipsoid_mesh, part_mesh, parts_mesh, shape_mesh, tube_mesh


@pytest.mark.parametrize(
    "part, low, high",
    [
        (Part(Box((0.1, 0.2, 0.3)), (1.0, 0.0, 0.0)), (0.9, -0.2, -0.3), (1.1, 0.2, 0.3)),
        (Part(Cylinder(0.05, 0.1), (0.0, 0.0, 0.1)), (-0.05, -0.05, 0.0), (0.05, 0.05, 0.2)),
        (Part(Capsule(0.05, 0.1)), (-0.05, -0.05, -0.15), (0.05, 0.05, 0.15)),
        (Part(Sphere(0.2), (0.0, 1.0, 0.0)), (-0.2, 0.8, -0.2), (0.2, 1.2, 0.2)),
        # a cylinder lying along x: 90 degrees about y
        (Part(Cylinder(0.05, 0.1), quat=(np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0)), (-0.1, -0.05, -0.05),
         (0.1, 0.05, 0.05)),
    ],
)
def test_part_mesh_bounds(part, low, high):
    bounds = part_mesh(part).bounds
    np.testing.assert_allclose(bounds, [low, high], atol=2e-3)


def test_parts_mesh_of_a_glass_spans_it():
    g = glass()
    bounds = parts_mesh(list(g.parts)).bounds
    assert bounds[0][2] == pytest.approx(0.0, abs=1e-9) and bounds[1][2] == pytest.approx(0.10, abs=1e-3)
    assert bounds[1][0] == pytest.approx(0.035, abs=2e-3)
    with pytest.raises(ValueError, match="no parts"):
        parts_mesh([])


def test_an_unknown_shape_is_not_meshed():
    with pytest.raises(TypeError, match="cannot mesh a str"):
        shape_mesh("cone")


def _mahalanobis(points, mean, covariance):
    d = points - mean
    return np.sqrt(np.einsum("ni,ij,nj->n", d, np.linalg.inv(covariance), d))


def test_ellipsoid_vertices_at_the_mahalanobis_distance():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(3, 3))
    covariance = a @ a.T * 1e-3 + np.eye(3) * 1e-5
    mean = np.array([0.1, 0.2, 0.3])
    mesh = ellipsoid_mesh(mean, covariance, scale=2.0)
    np.testing.assert_allclose(_mahalanobis(mesh.vertices, mean, covariance), 2.0, rtol=1e-9)


def test_tube_rings_lie_in_the_normal_plane_at_the_stated_distance():
    t = np.linspace(0.0, 1.0, 30)
    means = np.stack([t, np.sin(t), 0.2 * t], axis=1)
    covariances = np.array([np.diag([1e-4, 4e-4, 9e-4]) * (1 + s) for s in t])
    sections = 12
    mesh = tube_mesh(means, covariances, scale=1.5, sections=sections)
    assert mesh.vertices.shape == (30 * sections, 3) and mesh.faces.shape == (29 * sections * 2, 3)
    tangents = np.gradient(means, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    for k in (0, 13, 29):
        ring = mesh.vertices[k * sections : (k + 1) * sections] - means[k]
        np.testing.assert_allclose(ring @ tangents[k], 0.0, atol=1e-12)
        # in the plane, the distance under the plane-restricted covariance is the scale
        u, _, _ = np.linalg.svd(np.eye(3) - np.outer(tangents[k], tangents[k]))
        plane = u[:, :2]
        inner = np.linalg.inv(plane.T @ covariances[k] @ plane)
        local = ring @ plane
        np.testing.assert_allclose(np.sqrt(np.einsum("ni,ij,nj->n", local, inner, local)), 1.5, rtol=1e-9)
    with pytest.raises(ValueError, match="T >= 2"):
        tube_mesh(means[:1], covariances[:1])
