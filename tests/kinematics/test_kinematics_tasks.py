"""Task descriptors: every Jacobian against central finite differences, orientations on the
rotation group (also at the pitch of +-90 degrees where XYZ Euler angles break), and
task identity by typed keys.

The relative tasks are checked on frames carried by *both* arms (an object node in each
hand), so that both bodies move and the w x r term of eq. (12) matters.
"""

import numpy as np
import pinocchio as pin
import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal, NullSpaceIK
from tutelage.kinematics.tasks import (
    Gaze,
    GazeKey,
    Inclination,
    Orientation,
    Polar,
    Position,
    Posture,
    Stacked,
    Tilt,
    ViewedAngle,
)
from tutelage.kinematics.tree import WORLD, KinematicTree, RobotKinematics
from tutelage.learning.demonstration import FEATURE_POINTS, Demonstration, ObjectTrack
from tutelage.learning.task_space_pool import TaskSpace, project


def _offset(x: float, y: float, z: float, yaw: float = 0.3) -> np.ndarray:
    t = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    t[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    t[:3, 3] = [x, y, z]
    return t


@pytest.fixture(scope="module")
def tree() -> KinematicTree:
    tree = KinematicTree(RobotKinematics(builtin_humanoid()))
    tree.add("cup", "l_grasp", _offset(0.01, 0.02, 0.05))
    tree.add("cup.top", "cup", _offset(0.0, 0.0, 0.09, yaw=0.0))
    tree.add("saucer", "r_grasp", _offset(-0.02, 0.01, 0.04, yaw=-0.7))
    tree.add("saucer.top", "saucer", _offset(0.01, 0.0, 0.03, yaw=0.0))
    tree.add("marker", WORLD, _offset(0.6, 0.1, 0.8))
    return tree


def _configurations(tree: KinematicTree, count: int = 4) -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    lo, hi = tree.robot.lower, tree.robot.upper
    margin = 0.15 * (hi - lo)
    return [rng.uniform(lo + margin, hi - margin) for _ in range(count)]


def _numeric_jacobian(task, tree: KinematicTree, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    columns = []
    for i in range(len(q)):
        step = np.zeros_like(q)
        step[i] = eps
        tree.update(q + step)
        plus = task.value(tree)
        tree.update(q - step)
        minus = task.value(tree)
        columns.append(task.difference(plus, minus) / (2 * eps))
    tree.update(q)
    return np.column_stack(columns)


TASKS = {
    "position relative, both moving": lambda t: Position("cup.top", relative_to="saucer.top"),
    "position in world": lambda t: Position("l_grasp"),
    "position of world point in moving frame": lambda t: Position("marker", relative_to="r_grasp"),
    "position components xz": lambda t: Position("cup", relative_to="saucer", components="xz"),
    "inclination both moving": lambda t: Inclination("cup", (0, 0, 1), "saucer", (0, 1, 0)),
    "inclination against world z": lambda t: Inclination("saucer", (0, 0, 1)),
    "tilt both moving": lambda t: Tilt("cup", (0, 0, 1), relative_to="saucer"),
    "tilt against world z": lambda t: Tilt("saucer", (1, 0, 0)),
    "polar both moving": lambda t: Polar("cup", (1, 0, 0), relative_to="saucer"),
    "viewed angle both moving": lambda t: ViewedAngle("cup", relative_to="saucer"),
    "viewed angle against the world, along another axis": lambda t: ViewedAngle("saucer", view_axis=(0.6, 0.8, 0.0)),
    "orientation 3d both moving": lambda t: Orientation("cup", relative_to="saucer"),
    "orientation in world": lambda t: Orientation("l_hand"),
    "posture": lambda t: Posture([2, 5, 11], t.robot.nv),
    "gaze": lambda t: Gaze("head_camera_optical", "marker"),
    "stacked position and viewed angle": lambda t: Stacked(Position("cup.top", relative_to="saucer.top"),
                                                           ViewedAngle("cup", relative_to="saucer")),
}


@pytest.mark.parametrize("name", sorted(TASKS))
def test_jacobian_matches_finite_differences(tree: KinematicTree, name: str) -> None:
    task = TASKS[name](tree)
    for q in _configurations(tree):
        tree.update(q)
        analytic = task.jacobian(tree)
        numeric = _numeric_jacobian(task, tree, q)
        assert analytic.shape == (task.dim, tree.robot.nv)
        np.testing.assert_allclose(analytic, numeric, atol=2e-6, rtol=1e-5, err_msg=name)


def test_the_viewed_angle_is_the_angle_space_the_pool_learns_in(tree: KinematicTree) -> None:
    """The robot reproduces in the coordinates it learned in: `L1.angle@L2` of the task-space pool."""
    space = TaskSpace.parse("L1.angle@L2")
    task = ViewedAngle("cup", relative_to="saucer")
    values, poses = [], {"cup": [], "saucer": []}
    for q in _configurations(tree, count=6):
        tree.update(q)
        values.append(task.value(tree)[0])
        for name in poses:
            poses[name].append(tree.pose(name))
    tracks = [ObjectTrack(np.array(p)[:, :3, 3], np.array(p)[:, :3, :3], {f: np.zeros(3) for f in FEATURE_POINTS})
              for p in poses.values()]
    learned = project(Demonstration(np.arange(6.0), tracks[0], tracks[1], "pose by pose"), space)[:, 0]
    np.testing.assert_allclose(np.angle(np.exp(1j * (learned - values))), 0.0, atol=1e-9)
    assert np.ptp(values) > 0.5, "the configurations tilt the cup differently (else the check is empty)"


def test_relative_jacobian_needs_the_rotation_term(tree: KinematicTree) -> None:
    """Dropping the w1 x r12 term of eq. (12) would be visibly wrong when frame 1 rotates."""
    task = Position("cup.top", relative_to="saucer.top")
    q = _configurations(tree)[0]
    tree.update(q)
    r12 = tree.position("cup.top") - tree.position("saucer.top")
    a10 = tree.pose("saucer.top")[:3, :3].T
    naive = a10 @ (tree.jacobian("cup.top")[:3] - tree.jacobian("saucer.top")[:3])
    assert np.abs(naive - task.jacobian(tree)).max() > 10 * np.abs(r12).max() * 1e-3


def _pitch(angle: float) -> np.ndarray:
    return pin.exp3(np.array([0.0, angle, 0.0]))


def _tree_with_reference(relative: np.ndarray) -> tuple[KinematicTree, np.ndarray]:
    """A tree with a world node "reference" placed so that l_hand sits at rotation `relative` (3, 3) in it."""
    tree = KinematicTree(RobotKinematics(builtin_humanoid()))
    q = _configurations(tree, 1)[0]
    tree.update(q)
    reference = tree.pose("l_hand").copy()
    reference[:3, :3] = reference[:3, :3] @ relative.T
    tree.add("reference", WORLD, reference)
    return tree, q


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2, np.pi / 2 - 1e-4, -np.pi / 2 + 1e-4])
def test_orientation_jacobian_matches_finite_differences_at_a_pitch_of_90_degrees(pitch: float) -> None:
    """XYZ Euler rates are singular at b = +-pi/2; the rotation-group task is not."""
    relative = _pitch(pitch) @ pin.exp3(np.array([0.3, 0.0, 0.0]))
    tree, q = _tree_with_reference(pin.exp3(np.array([0.0, 0.0, 0.2])) @ relative)
    task = Orientation("l_hand", relative_to="reference")
    analytic = task.jacobian(tree)
    np.testing.assert_allclose(analytic, _numeric_jacobian(task, tree, q), atol=2e-6, rtol=1e-5)


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_ik_reaches_an_orientation_target_at_a_pitch_of_90_degrees(pitch: float) -> None:
    tree, _ = _tree_with_reference(_pitch(pitch - np.sign(pitch) * 0.25))
    task = Orientation("l_hand", relative_to="reference")
    target = pin.log3(_pitch(pitch))
    configuration = Configuration(tree)
    ik = NullSpaceIK(0.01)
    for _ in range(200):
        ik.step(configuration, [Goal(task, target)])
    assert np.linalg.norm(task.difference(target, task.value(tree))) < 1e-6


def test_orientation_difference_is_the_angle_between_the_rotations() -> None:
    rng = np.random.default_rng(2)
    task = Orientation("l_hand")
    for _ in range(20):
        a, b = (pin.exp3(rng.normal(0.0, 1.5, 3)) for _ in range(2))
        angle = np.arccos(np.clip((np.trace(a.T @ b) - 1.0) / 2.0, -1.0, 1.0))
        assert np.linalg.norm(task.difference(pin.log3(a), pin.log3(b))) == pytest.approx(angle, abs=1e-9)


def test_orientation_integrate_undoes_difference() -> None:
    rng = np.random.default_rng(4)
    task = Orientation("l_hand")
    for _ in range(20):
        a, b = pin.log3(pin.exp3(rng.normal(0.0, 1.5, 3))), pin.log3(pin.exp3(rng.normal(0.0, 1.5, 3)))
        np.testing.assert_allclose(pin.exp3(task.integrate(b, task.difference(a, b))), pin.exp3(a), atol=1e-9)


def test_tasks_that_select_other_coordinates_have_other_keys() -> None:
    assert Position("red", components="xy").key != Position("red").key
    assert Position("red", relative_to="green").key != Position("red").key
    assert Inclination("red", (0, 0, 1)).key != Inclination("red", (1, 0, 0)).key
    assert Polar("red", (0, 0, 1)).key != Inclination("red", (0, 0, 1)).key


def test_tasks_on_the_same_coordinates_share_their_key() -> None:
    assert Position("red", "green", components="xz").key == Position("red", "green", components="xz").key
    assert Inclination("red", (0, 0, 2)).key == Inclination("red", (0, 0, 1)).key, "axes are directions"
    assert Posture([1, 4], 16, name="a").key == Posture([1, 4], 16, name="b").key, "names only display"
    assert Gaze("cam", "red").key == GazeKey("cam", "red")


def test_a_stacked_task_is_its_parts_one_after_another(tree: KinematicTree) -> None:
    position, angle = Position("cup.top", relative_to="saucer.top"), ViewedAngle("cup", relative_to="saucer")
    stacked = Stacked(position, angle)
    assert stacked.dim == 4 and list(stacked.periodic) == [False, False, False, True]
    value = stacked.value(tree)
    np.testing.assert_allclose(value, np.concatenate([position.value(tree), angle.value(tree)]))
    target = value + [0.01, 0.0, 0.0, 2.0 * np.pi + 0.1]  # the angle a full turn and 0.1 rad on
    np.testing.assert_allclose(stacked.difference(target, value), [0.01, 0.0, 0.0, 0.1], atol=1e-12)
    assert stacked.key == Stacked(position, angle).key != Stacked(angle, position).key
