"""The one shape vocabulary: sizes as MuJoCo and coal read them, bounds that contain, errors for the unknown."""

import coal
import numpy as np
import pytest

from tutelage.description.objects import Part
from tutelage.description.shapes import Box, Capsule, Cylinder, Sphere, from_coal, shape_from_size, to_coal

SHAPES = [Sphere(0.05), Capsule(0.03, 0.1), Cylinder(0.04, 0.07), Box((0.02, 0.05, 0.09))]


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.kind)
def test_coal_round_trip_keeps_the_shape(shape):
    assert from_coal(to_coal(shape)) == shape


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.kind)
def test_volume_matches_coal(shape):
    assert shape.volume() == pytest.approx(to_coal(shape).computeVolume(), rel=1e-9)


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.kind)
def test_mujoco_size_builds_the_same_shape(shape):
    padded = list(shape.size) + [0.0] * (3 - len(shape.size))
    assert shape_from_size(shape.kind, padded) == shape


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.kind)
def test_bounding_capsule_contains_the_shape(shape):
    axis, half_length, radius = shape.bounding_capsule()
    geometry = to_coal(shape)
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(200, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    # The shape's support points in 200 directions: its extreme surface points.
    support = np.array([_support(geometry, d) for d in directions])
    along = np.clip(support @ axis, -half_length, half_length)
    gap = np.linalg.norm(support - along[:, None] * axis, axis=1)
    assert gap.max() <= radius + 1e-9


def _support(geometry, direction):
    """The point of `geometry` farthest along `direction`, by a distance query from far away."""
    far = coal.Sphere(1e-3)
    result = coal.DistanceResult()
    coal.distance(geometry, coal.Transform3s(), far, coal.Transform3s(np.eye(3), 10.0 * direction),
                  coal.DistanceRequest(), result)
    return result.getNearestPoint1()


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.kind)
def test_hull_points_bound_the_shape(shape):
    points = Part(shape).corners()
    low, high = points.min(axis=0), points.max(axis=0)
    aabb = to_coal(shape)
    aabb.computeLocalAABB()
    box = aabb.aabb_local
    assert np.all(low <= np.asarray(box.min_) + 1e-12) and np.all(high >= np.asarray(box.max_) - 1e-12)


def test_an_unknown_kind_is_an_error_naming_where():
    with pytest.raises(ValueError, match=r"scene.toml: unknown shape 'cone'; expected one of \['box', 'capsule'"):
        shape_from_size("cone", [0.1, 0.2], "scene.toml")


def test_a_size_of_the_wrong_length_is_an_error():
    with pytest.raises(ValueError, match=r"a box takes 3 half size\(s\)"):
        shape_from_size("box", [0.1, 0.2])


def test_a_part_of_a_shape_name_is_an_error_not_a_sphere():
    with pytest.raises(TypeError, match="Part.shape must be a Sphere, Capsule, Cylinder or Box, got str"):
        Part("sphere")


def test_coal_shapes_outside_the_vocabulary_are_errors():
    with pytest.raises(TypeError, match="no shape for a coal Cone"):
        from_coal(coal.Cone(0.1, 0.2))
    with pytest.raises(TypeError, match="to_coal: expected"):
        to_coal("box")


@pytest.mark.parametrize("make", [lambda: Sphere(0.0), lambda: Capsule(0.1, -1.0), lambda: Box((0.1, 0.1, np.nan))])
def test_sizes_must_be_positive_lengths(make):
    with pytest.raises(ValueError, match="must be a positive length"):
        make()
