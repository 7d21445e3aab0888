"""The IK's own configuration: its q apart from the memory's, the memory's nodes mirrored."""

import numpy as np
import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.tree import WORLD, KinematicTree, RobotKinematics


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    t = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    t[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    t[:3, 3] = [x, y, z]
    return t


@pytest.fixture()
def source() -> KinematicTree:
    tree = KinematicTree(RobotKinematics(builtin_humanoid()))
    tree.add("box", WORLD, _pose(0.5, 0.1, 0.7, 0.4))
    tree.add("cup", "l_grasp", _pose(0.01, 0.02, 0.05, 0.3))
    tree.add("cup.top", "cup", _pose(0.0, 0.0, 0.09))
    return tree


def _assert_same_nodes(mirror: KinematicTree, source: KinematicTree) -> None:
    assert set(mirror.nodes) == set(source.nodes)
    for name, node in source.nodes.items():
        assert mirror.parent(name) == node.parent, name
        np.testing.assert_allclose(mirror.nodes[name].local, node.local, atol=1e-12, err_msg=name)


def test_a_mirror_carries_the_sources_nodes_at_its_own_joint_angles(source: KinematicTree) -> None:
    q = source.q.copy()
    q[source.robot.joint_index("l_elbow")] += 0.4
    configuration = Configuration.mirroring(source, q)
    tree = configuration.tree
    _assert_same_nodes(tree, source)
    np.testing.assert_allclose(tree.pose("box"), source.pose("box"), atol=1e-12)
    np.testing.assert_allclose(tree.pose("cup.top"), tree.pose("l_grasp") @ source.nodes["cup"].local @ source.nodes["cup.top"].local, atol=1e-12)
    assert np.linalg.norm(tree.position("cup") - source.position("cup")) > 0.01, "the hand holds the cup where its own q puts it"


def test_mirroring_leaves_the_source_alone(source: KinematicTree) -> None:
    q, cup = source.q.copy(), source.pose("cup").copy()
    configuration = Configuration.mirroring(source)
    configuration.update(configuration.q + 0.1)
    configuration.mirror(source)
    np.testing.assert_array_equal(source.q, q)
    np.testing.assert_allclose(source.pose("cup"), cup, atol=1e-12)


def test_a_mirror_follows_every_change_of_the_source() -> None:
    """Random adds, removals, moves and re-parentings (also under nodes added later, and swaps)."""
    source = KinematicTree(RobotKinematics(builtin_humanoid()))
    configuration = Configuration.mirroring(source)
    rng = np.random.default_rng(5)
    robot_frames = [WORLD, "l_grasp", "r_grasp", "torso"]
    for step in range(300):
        nodes = list(source.nodes)
        op = rng.integers(4) if nodes else 0
        if op == 0:
            parent = rng.choice(robot_frames + nodes)
            source.add(f"n{step}", str(parent), _pose(*rng.normal(0, 0.2, 3), yaw=rng.normal()))
        elif op == 1:
            source.remove(str(rng.choice(nodes)))
        elif op == 2:
            name = str(rng.choice(nodes))
            source.set_world_pose(name, _pose(*rng.normal(0, 0.5, 3), yaw=rng.normal()))
        else:
            name, parent = str(rng.choice(nodes)), str(rng.choice(robot_frames + nodes))
            try:
                source.reparent(name, parent)
            except ValueError:  # under itself: the source refuses, nothing changed
                pass
        if step % 3 == 0:
            configuration.mirror(source)
            _assert_same_nodes(configuration.tree, source)
            for name in source.nodes:
                np.testing.assert_allclose(configuration.tree.pose(name), source.pose(name), atol=1e-9, err_msg=name)


def test_mirroring_an_unchanged_source_changes_nothing(source: KinematicTree) -> None:
    configuration = Configuration.mirroring(source)
    revision = configuration.tree.revision
    configuration.mirror(source)
    assert configuration.tree.revision == revision
    source.set_world_pose("box", _pose(0.4, 0.0, 0.7))
    configuration.mirror(source)
    assert configuration.tree.revision == revision + 1, "only the moved node is placed again"


def test_the_configurations_q_changes_only_through_update(source: KinematicTree) -> None:
    configuration = Configuration(source)
    with pytest.raises(ValueError, match="read-only"):
        configuration.q[0] = 1.0
    with pytest.raises(ValueError, match=r"needs q of shape \(16,\), got \(3,\)"):
        configuration.update(np.zeros(3))
