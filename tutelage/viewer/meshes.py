"""Triangle meshes for the viewer: primitive parts, Gaussian ellipsoids and regression tubes.

All meshes are `trimesh.Trimesh` in the frame their inputs are given in (a link's or
object's frame for parts, the task frame for Gaussians); lengths in metres.
"""

from __future__ import annotations

import numpy as np
import trimesh

from tutelage.description.objects import Part
from tutelage.description.shapes import Box, Capsule, Cylinder, Shape, Sphere


def shape_mesh(shape: Shape, sections: int = 24) -> trimesh.Trimesh:
    """The surface of a shape in its own frame (centred, long axis along z)."""
    if isinstance(shape, Box):
        return trimesh.creation.box(extents=2.0 * np.asarray(shape.half_extents))
    if isinstance(shape, Cylinder):
        return trimesh.creation.cylinder(radius=shape.radius, height=2.0 * shape.half_length, sections=sections)
    if isinstance(shape, Capsule):
        return trimesh.creation.capsule(height=2.0 * shape.half_length, radius=shape.radius,
                                        count=[sections, sections // 2])
    if isinstance(shape, Sphere):
        return trimesh.creation.icosphere(subdivisions=2, radius=shape.radius)
    raise TypeError(f"cannot mesh a {type(shape).__name__}: expected a Sphere, Capsule, Cylinder or Box")


def part_mesh(part: Part, sections: int = 24) -> trimesh.Trimesh:
    """The surface of one part, placed at its `pos` and `quat` in its parent frame."""
    return shape_mesh(part.shape, sections).apply_transform(part.pose())


def parts_mesh(parts: list[Part]) -> trimesh.Trimesh:
    """One mesh of several parts (e.g. the walls and floor of a glass)."""
    if not parts:
        raise ValueError("no parts to mesh")
    meshes = [part_mesh(p) for p in parts]
    return meshes[0] if len(meshes) == 1 else trimesh.util.concatenate(meshes)


def ellipsoid_mesh(mean: np.ndarray, covariance: np.ndarray, scale: float = 1.0) -> trimesh.Trimesh:
    """The surface of Mahalanobis distance `scale` of a Gaussian: mean (3,), covariance (3, 3)."""
    values, vectors = np.linalg.eigh(np.asarray(covariance, dtype=float))
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    axes = vectors * (scale * np.sqrt(np.maximum(values, 0.0)))
    return trimesh.Trimesh(sphere.vertices @ axes.T + np.asarray(mean, dtype=float), sphere.faces, process=False)


def tube_mesh(means: np.ndarray, covariances: np.ndarray, scale: float = 1.0, sections: int = 16) -> trimesh.Trimesh:
    """The envelope of a Gaussian path: means (T, 3), covariances (T, 3, 3), T >= 2.

    At every step the ring is the ellipse of Mahalanobis distance `scale` of the
    covariance restricted to the plane normal to the path there; the plane's axes are
    carried along the path by parallel transport, so consecutive rings do not twist.
    """
    means = np.asarray(means, dtype=float)
    covariances = np.asarray(covariances, dtype=float)
    if means.ndim != 2 or means.shape[1] != 3 or means.shape[0] < 2 or covariances.shape != (len(means), 3, 3):
        raise ValueError(f"need means (T, 3) with T >= 2 and covariances (T, 3, 3), got {means.shape}, {covariances.shape}")
    tangents = np.gradient(means, axis=0)
    tangents /= np.maximum(np.linalg.norm(tangents, axis=1, keepdims=True), 1e-12)
    normal = np.cross(tangents[0], [0.0, 0.0, 1.0] if abs(tangents[0][2]) < 0.9 else [1.0, 0.0, 0.0])
    angles = np.linspace(0.0, 2.0 * np.pi, sections, endpoint=False)
    circle = np.stack([np.cos(angles), np.sin(angles)])
    rings = []
    for mean, covariance, tangent in zip(means, covariances, tangents, strict=True):
        normal = normal - (normal @ tangent) * tangent
        normal /= np.linalg.norm(normal)
        plane = np.stack([normal, np.cross(tangent, normal)], axis=1)
        values, vectors = np.linalg.eigh(plane.T @ covariance @ plane)
        root = vectors @ np.diag(np.sqrt(np.maximum(values, 0.0))) @ vectors.T
        rings.append(mean + (plane @ root @ circle).T * scale)
    vertices = np.concatenate(rings)
    faces = []
    for t in range(len(means) - 1):
        for s in range(sections):
            a, b = t * sections + s, t * sections + (s + 1) % sections
            faces += [[a, b, b + sections], [a, b + sections, a + sections]]
    return trimesh.Trimesh(vertices, np.array(faces), process=False)
