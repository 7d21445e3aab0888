"""The task-space pool of section 4.2: names, projections, the orientation angle."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage.learning.demonstration import Demonstration, ObjectTrack
from tutelage.learning.task_space_pool import TaskSpace, project, project_pool, task_space_pool


def _features(height):
    return {"top": [0, 0, height / 2], "center": [0, 0, 0], "bottom": [0, 0, -height / 2]}


def _random_demonstration(rng, count=20):
    def track(height):
        return ObjectTrack(rng.normal(size=(count, 3)), Rotation.random(count, rng=rng).as_matrix(), _features(height))

    return Demonstration(np.arange(count) * 0.01, track(0.1), track(0.2), "random")


def test_the_pool_holds_the_18_positional_relations_in_both_directions():
    names = [s.name for s in task_space_pool()]
    assert len(names) == len(set(names)) == 18
    assert {"L1.bottom@L2.top", "L2.top@L1.bottom", "L1.center@L2.center", "L2.center@L1.center"} <= set(names)
    assert all(TaskSpace.parse(n).name == n for n in names)
    with_angle = [s.name for s in task_space_pool(include_angle=True)]
    assert with_angle[18:] == ["L1.angle@L2", "L2.angle@L1"]
    assert TaskSpace.parse("L2.angle@L1").dimension == 1


@pytest.mark.parametrize(
    "name", ["L1.bottom", "L1.bottom@L1.top", "L1.side@L2.top", "L3.top@L2.top", "L1.angle@L2.top"]
)
def test_malformed_task_space_names_are_refused(name):
    with pytest.raises(ValueError, match=r"task space|feature points"):
        TaskSpace.parse(name)


def test_projection_matches_the_frame_at_the_reference_feature_point():
    times = np.array([0.0, 1.0])
    l2_rotation = Rotation.from_euler("z", 90, degrees=True).as_matrix()
    l1 = ObjectTrack(np.array([[1.0, 2.0, 3.0]] * 2), np.tile(np.eye(3), (2, 1, 1)), _features(0.2))
    l2 = ObjectTrack(np.array([[1.0, 1.0, 2.0]] * 2), np.tile(l2_rotation, (2, 1, 1)), _features(0.4))
    demonstration = Demonstration(times, l1, l2)
    # L1's bottom is at (1, 2, 2.9); L2's top at (1, 1, 2.2); the offset (0, 1, 0.7) in
    # L2's frame, turned 90 degrees about z, is (1, 0, 0.7).
    assert project(demonstration, TaskSpace.parse("L1.bottom@L2.top")) == pytest.approx(np.array([[1.0, 0.0, 0.7]] * 2))
    assert project(demonstration, TaskSpace.parse("L2.top@L1.bottom")) == pytest.approx(
        np.array([[0.0, -1.0, -0.7]] * 2)
    )


def test_mirror_spaces_are_related_by_the_relative_rotation():
    demonstration = _random_demonstration(np.random.default_rng(0))
    forward = project(demonstration, TaskSpace.parse("L1.top@L2.bottom"))
    backward = project(demonstration, TaskSpace.parse("L2.bottom@L1.top"))
    relative = np.einsum("nji,njk->nik", demonstration.l1.rotations, demonstration.l2.rotations)  # R1^T R2
    assert backward == pytest.approx(-np.einsum("nij,nj->ni", relative, forward))


def test_the_angle_is_the_tilt_seen_along_the_camera_axis_and_is_unwrapped():
    count = 50
    tilt = np.linspace(0.0, np.deg2rad(250), count)
    bottle = Rotation.from_euler("x", tilt[:, None]) * Rotation.from_euler("z", [[0.7]])
    l1 = ObjectTrack(np.zeros((count, 3)), bottle.as_matrix(), _features(0.3))
    l2 = ObjectTrack(np.ones((count, 3)), np.tile(np.eye(3), (count, 1, 1)), _features(0.1))
    demonstration = Demonstration(np.arange(count) * 0.1, l1, l2)
    assert project(demonstration, TaskSpace.parse("L1.angle@L2"))[:, 0] == pytest.approx(tilt)
    assert project(demonstration, TaskSpace.parse("L2.angle@L1"))[:, 0] == pytest.approx(-tilt)
    with pytest.raises(ValueError, match="camera_axis"):
        project(demonstration, TaskSpace.parse("L1.angle@L2"), camera_axis=(0, 0, 0))


def test_project_pool_gives_every_demonstration_in_every_space():
    rng = np.random.default_rng(1)
    demonstrations = [_random_demonstration(rng, count) for count in (10, 15)]
    pool = project_pool(demonstrations, task_space_pool(include_angle=True))
    assert len(pool) == 20
    assert [x.shape for x in pool["L1.center@L2.top"]] == [(10, 3), (15, 3)]
    assert [x.shape for x in pool["L2.angle@L1"]] == [(10, 1), (15, 1)]


def test_feature_points_must_all_be_given():
    track = ObjectTrack(np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), {"top": [0, 0, 1], "center": [0, 0, 0]})
    with pytest.raises(ValueError, match=r"demo-4: L1.feature_points lacks \['bottom'\]"):
        Demonstration(np.array([0.0, 1.0]), track, track, "demo-4")


def test_a_window_cuts_one_demonstration_out_of_a_stream():
    stream = _random_demonstration(np.random.default_rng(2), count=100)  # times 0.00 .. 0.99 s
    cut = stream.window(0.2, 0.5, label="segment-1")
    assert cut.label == "segment-1" and cut.times[0] == pytest.approx(0.2) and cut.times.size == 31
    assert np.array_equal(cut.l2.rotations, stream.l2.rotations[20:51])
    with pytest.raises(ValueError, match=r"random: window \[0.5, 0.505\] s holds fewer than 2 samples"):
        stream.window(0.5, 0.505)
