"""The head camera's geometry without a world: pinhole model, tilt convention, shapes, colours, moments."""

import math

import cv2
import numpy as np
import pytest

from tutelage.description.objects import box, candle_holder, cylinder, glass
from tutelage.perception.camera_geometry import PinholeIntrinsics, inverse_transform_points, transform_points
from tutelage.perception.color_segmentation import ColorModel, ColorSegmenter, principal_axis
from tutelage.perception.object_pose import axis_rotation, object_rotation, tilt_from_image_angle, yaw_of
from tutelage.perception.object_shape import ObjectShape

INTRINSICS = PinholeIntrinsics.from_fovy(320, 240, 70.0)


def test_intrinsics_follow_mujoco_from_the_field_of_view():
    assert INTRINSICS.focal == pytest.approx(120.0 / math.tan(math.radians(35.0)))
    assert (INTRINSICS.cu, INTRINSICS.cv) == (159.5, 119.5)
    with pytest.raises(ValueError, match="field of view"):
        PinholeIntrinsics.from_fovy(320, 240, 180.0)


def test_back_projection_inverts_projection():
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-0.3, 0.3, 50), rng.uniform(-0.2, 0.2, 50), rng.uniform(0.3, 2.0, 50)])
    pixels = INTRINSICS.project(points)
    np.testing.assert_allclose(INTRINSICS.back_project(pixels[:, 0], pixels[:, 1], points[:, 2]), points, atol=1e-12)


def test_rigid_transforms_invert_each_other():
    pose = np.eye(4)
    pose[:3, :3] = axis_rotation(np.array([0.0, 0.6, 0.8]), 0.7)
    pose[:3, 3] = [0.1, -0.2, 1.2]
    points = np.random.default_rng(1).normal(size=(10, 3))
    np.testing.assert_allclose(inverse_transform_points(pose, transform_points(pose, points)), points, atol=1e-12)


def test_tilt_is_recovered_from_the_direction_the_axis_projects_in():
    """For tilts up to 45 deg about the optical axis, the closed form returns the tilt exactly."""
    rng = np.random.default_rng(2)
    looking_down = np.array([0.0, -math.cos(0.75), -math.sin(0.75)])  # world z in a camera tilted down 43 deg
    for _ in range(300):
        point = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), rng.uniform(0.4, 1.2)])
        tilt = rng.uniform(-math.pi / 4, math.pi / 4)
        du, dv = INTRINSICS.image_direction(point, axis_rotation(np.array([0.0, 0.0, 1.0]), tilt) @ looking_down)
        assert tilt_from_image_angle(INTRINSICS, point, looking_down, math.atan2(dv, du)) == pytest.approx(
            tilt, abs=1e-9
        )


def test_positive_tilt_turns_the_top_to_the_image_right():
    up = np.array([0.0, -1.0, 0.0])  # the world's z seen by a level camera: image up
    tilted = axis_rotation(np.array([0.0, 0.0, 1.0]), math.radians(20.0)) @ up
    du, _ = INTRINSICS.image_direction(np.array([0.0, 0.0, 1.0]), tilted)
    assert du > 0.0


def test_yaw_survives_a_tilt_about_any_optical_axis():
    axis = np.array([0.73, 0.0, -0.68])
    axis /= np.linalg.norm(axis)
    for yaw in (-2.5, 0.0, 0.4, 3.0):
        assert yaw_of(object_rotation(axis, 0.5, yaw), axis) == pytest.approx(yaw, abs=1e-9)


def test_signed_distance_of_a_cylinder():
    shape = ObjectShape(cylinder("c", radius=0.03, height=0.1, rgba=(1, 0, 0, 1)))
    points = np.array([[0.0, 0.0, 0.05], [0.03, 0.0, 0.05], [0.05, 0.0, 0.05], [0.0, 0.0, 0.12], [0.0, 0.04, 0.11]])
    np.testing.assert_allclose(shape.sdf(points), [-0.03, 0.0, 0.02, 0.02, math.hypot(0.01, 0.01)], atol=1e-12)


def test_sampled_distances_and_gradients_match_the_exact_ones_near_the_surface():
    shape = ObjectShape(glass())
    rng = np.random.default_rng(3)
    points = rng.uniform([-0.05, -0.05, -0.01], [0.05, 0.05, 0.11], size=(2000, 3))
    exact = shape.sdf(points)
    near = np.abs(exact) < 0.015
    value, gradient = shape.distance(points[near])
    assert np.max(np.abs(value - exact[near])) < 0.002
    step = 1e-5
    numeric = np.column_stack(
        [(shape.sdf(points[near] + step * e) - shape.sdf(points[near] - step * e)) / (2 * step) for e in np.eye(3)]
    )
    assert np.median(np.linalg.norm(gradient - numeric, axis=1)) < 0.2


@pytest.mark.parametrize(
    ("description", "period"),
    [
        (cylinder("c", 0.03, 0.1, (1, 0, 0, 1)), 0.0),
        (glass(), 0.0),
        (box("b", (0.05, 0.07, 0.06), (0, 0, 1, 1)), math.pi),
        (box("s", (0.05, 0.05, 0.06), (0, 0, 1, 1)), math.pi / 2),
        (candle_holder(), 2 * math.pi),
    ],
)
def test_symmetry_about_the_axis_is_found_from_the_shape(description, period):
    assert ObjectShape(description).yaw_period == pytest.approx(period)


def test_colour_models_derive_the_clipped_hue_range_and_refuse_grey():
    skin = ColorModel.from_rgba("skin", (0.87, 0.68, 0.55, 1.0))
    assert skin.hue == pytest.approx(24.4, abs=0.1)
    assert skin.hue + skin.clipped_span == pytest.approx(60.0, abs=0.1)  # bright skin clips towards yellow
    assert ColorModel.from_rgba("red", (0.85, 0.1, 0.1, 1.0)).clipped_span == 0.0
    with pytest.raises(ValueError, match="too grey"):
        ColorModel.from_rgba("grey", (0.5, 0.5, 0.52, 1.0))


def test_shaded_and_highlighted_pixels_match_their_colour_but_not_the_table():
    """Skin in shade, in light and under a clipped highlight is one blob; the wooden table beside it is not skin."""
    skin, table = np.array([0.87, 0.68, 0.55]), np.array([0.62, 0.48, 0.34])
    image = np.zeros((40, 80, 3))
    image[:, 40:] = table * 1.2
    image[5:35, 5:15] = skin * 0.4  # shade
    image[5:35, 15:25] = skin * 1.0
    image[5:35, 25:30] = np.minimum(1.0, skin * 1.4 + 0.05)  # clipped highlight
    rgb = np.round(image * 255).astype(np.uint8)
    segmenter = ColorSegmenter([ColorModel.from_rgba("skin", (0.87, 0.68, 0.55, 1.0))])
    blobs = segmenter.blobs(rgb)["skin"]
    assert len(blobs) == 1
    assert blobs[0].bbox == (5, 5, 25, 30)
    assert blobs[0].clipped == 5 * 30


def test_a_clipped_highlight_alone_makes_no_blob():
    rgb = np.full((20, 20, 3), 255, dtype=np.uint8)
    rgb[5:15, 5:15] = np.round(np.minimum(1.0, np.array([0.87, 0.68, 0.55]) * 1.4) * 255).astype(np.uint8)
    assert ColorSegmenter([ColorModel.from_rgba("skin", (0.87, 0.68, 0.55, 1.0))]).blobs(rgb)["skin"] == []


def test_principal_axis_of_a_turned_ellipse():
    mask = np.zeros((100, 100), dtype=np.uint8)
    cv2.ellipse(mask, (50, 50), (30, 10), 25.0, 0.0, 360.0, 1, -1)  # 25 deg clockwise as displayed
    angle, elongation = principal_axis(mask)
    assert math.degrees(angle) == pytest.approx(25.0, abs=1.0)
    assert elongation == pytest.approx(3.0, rel=0.1)
