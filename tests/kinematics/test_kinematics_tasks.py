"""Every task descriptor's Jacobian against central finite differences.

The relative tasks are checked on frames carried by *both* arms (an object node in each
hand), so that both bodies move and the w x r term of eq. (12) matters.
"""

import numpy as np
import pytest

from tutelage.kinematics.tasks import Gaze, Inclination, Orientation, Polar, Position, Posture
from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.tree import WORLD, KinematicTree, RobotKinematics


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
    "polar both moving": lambda t: Polar("cup", (1, 0, 0), relative_to="saucer"),
    "orientation 3d both moving": lambda t: Orientation("cup", relative_to="saucer"),
    "orientation component z": lambda t: Orientation("l_hand", components="z"),
    "posture": lambda t: Posture([2, 5, 11], t.robot.nv),
    "gaze": lambda t: Gaze("head_camera_optical", "marker"),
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


def test_relative_jacobian_needs_the_rotation_term(tree: KinematicTree) -> None:
    """Dropping the w1 x r12 term of eq. (12) would be visibly wrong when frame 1 rotates."""
    task = Position("cup.top", relative_to="saucer.top")
    q = _configurations(tree)[0]
    tree.update(q)
    r12 = tree.position("cup.top") - tree.position("saucer.top")
    a10 = tree.pose("saucer.top")[:3, :3].T
    naive = a10 @ (tree.jacobian("cup.top")[:3] - tree.jacobian("saucer.top")[:3])
    assert np.abs(naive - task.jacobian(tree)).max() > 10 * np.abs(r12).max() * 1e-3
