"""The tutor's kinematics shared by the world's tutor body and the robot's tutor model."""

import numpy as np
import pytest

from tutelage.description.tutor import builtin_tutor
from tutelage.kinematics.tutor import TutorKinematics

DT = 0.02
TUTOR = builtin_tutor()


def _reachable_pose(kinematics: TutorKinematics, seed: int) -> dict[str, np.ndarray]:
    """World positions of head and hands at a random posture within the middle half of the joint ranges."""
    model = kinematics.kinematics
    rng = np.random.default_rng(seed)
    lower, upper = model.lower, model.upper
    q = rng.uniform(lower + 0.25 * (upper - lower), upper - 0.25 * (upper - lower))
    other = TutorKinematics(TUTOR, DT, q, kinematics.base)
    return {part: other.world_position(other.frame(part)) for part in ("head", "left_hand", "right_hand")}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fitting_head_and_hands_reaches_a_reachable_pose(seed):
    kinematics = TutorKinematics(TUTOR, DT)
    targets = _reachable_pose(kinematics, seed)
    start = max(np.linalg.norm(kinematics.world_position(kinematics.frame(p)) - x) for p, x in targets.items())
    assert start > 0.1  # the fit has somewhere to go
    for _ in range(300):
        kinematics.step([kinematics.part_goal(part, position) for part, position in targets.items()])
    for part, position in targets.items():
        assert np.linalg.norm(kinematics.world_position(kinematics.frame(part)) - position) < 0.01, part


def test_a_step_keeps_the_human_joint_speed_limit():
    kinematics = TutorKinematics(TUTOR, DT)
    start = kinematics.q.copy()
    far = kinematics.world_position(kinematics.frame("left_hand")) + np.array([-0.5, 0.3, 0.6])
    q = kinematics.step([kinematics.part_goal("left_hand", far)])
    assert np.max(np.abs(q - start)) <= TUTOR.max_joint_speed * DT + 1e-12
    assert np.max(np.abs(q - start)) > 0.5 * TUTOR.max_joint_speed * DT  # it does move, as fast as allowed


def test_an_unreachable_target_keeps_the_joints_within_their_limits():
    kinematics = TutorKinematics(TUTOR, DT)
    model = kinematics.kinematics
    away = kinematics.world_position(kinematics.frame("right_hand")) + np.array([0.0, -3.0, 2.0])
    for _ in range(200):
        q = kinematics.step([kinematics.part_goal("right_hand", away)])
    assert np.all(q >= model.lower - 1e-12) and np.all(q <= model.upper + 1e-12)


def test_the_stance_under_a_seen_head_faces_the_robot_and_puts_the_head_there():
    kinematics = TutorKinematics(TUTOR, DT)
    head = np.array([0.9, 0.3, 1.4])
    kinematics.place(kinematics.stance_under(head))
    seen = kinematics.world_position(kinematics.frame("head"))
    np.testing.assert_allclose(seen[:2], head[:2], atol=1e-9)
    facing = kinematics.base[:3, 0]
    np.testing.assert_allclose(facing, -head * [1, 1, 0] / np.hypot(head[0], head[1]), atol=1e-9)


def test_the_builtin_stance_is_the_descriptions_base_pose():
    kinematics = TutorKinematics(TUTOR, DT)
    np.testing.assert_array_equal(kinematics.base, TUTOR.base_pose())
    with pytest.raises(KeyError, match="no part 'left_foot'"):
        kinematics.frame("left_foot")
