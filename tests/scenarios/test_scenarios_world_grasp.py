"""A hand takes hold of an object physically, and only from its grasp pose."""

import numpy as np
import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.scenarios.scene import stacking_scene
from tutelage.scenarios.world import World


@pytest.fixture()
def world() -> World:
    return World(builtin_humanoid(), stacking_scene(0))


def _put_hand_at_grasp(world: World, side: str, name: str, offset: np.ndarray) -> None:
    """Teleport the object so that the hand's grasp frame is in grasp pose (plus `offset` in the grasp frame)."""
    hand = world.robot.hand(side)
    grasp = world.site_pose(hand.grasp_frame)
    obj = world.scene.object(name)
    axis_up = hand.grasp_axis_up * grasp.rotation[:, 1]
    centre = grasp.position + grasp.rotation[:, 2] * (obj.grasp.radius + hand.palm_clearance) + grasp.rotation @ offset
    bottom = centre - axis_up * obj.grasp.height
    z = axis_up
    x = np.cross(grasp.rotation[:, 0], z)
    x = np.cross(z, np.cross(x, z)) if np.linalg.norm(x) > 1e-9 else grasp.rotation[:, 2]
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])
    joint = world.model.joint(f"{name}:free")
    quat = np.zeros(4)
    import mujoco

    mujoco.mju_mat2Quat(quat, rotation.ravel())
    world.data.qpos[joint.qposadr[0] : joint.qposadr[0] + 7] = np.concatenate([bottom, quat])
    mujoco.mj_forward(world.model, world.data)


def test_closing_an_empty_hand_holds_nothing(world: World):
    assert world.close_hand("left") is None
    assert world.held_object("left") is None


def test_a_hand_in_grasp_pose_holds_and_carries_the_object(world: World):
    _put_hand_at_grasp(world, "left", "red", np.zeros(3))
    assert world.close_hand("left") == "red"

    def in_hand() -> np.ndarray:
        site = world.site_pose("l_grasp")
        return site.rotation.T @ (world.object_pose("red").position - site.position)

    before = in_hand()
    q = world.joint_positions()
    q[world.joint_names.index("l_shoulder_pitch")] -= 0.3
    for _ in range(100):
        world.step(q)
    np.testing.assert_allclose(in_hand(), before, atol=2e-3)
    assert world.open_hand("left") == "red"
    for _ in range(100):
        world.step(q)
    assert world.object_pose("red").position[2] < world.site_pose("l_grasp").position[2] - 0.1


@pytest.mark.parametrize("offset", [[0.0, 0.0, -0.03], [0.0, 0.04, 0.0]])
def test_a_hand_out_of_tolerance_does_not_hold(world: World, offset):
    _put_hand_at_grasp(world, "left", "red", np.asarray(offset))
    assert world.close_hand("left") is None


def test_the_other_hand_cannot_take_a_held_object(world: World):
    _put_hand_at_grasp(world, "left", "red", np.zeros(3))
    assert world.close_hand("left") == "red"
    assert world.held_object("right") is None


def test_the_world_sets_an_object_down_and_measures_how_near_the_robot_comes(world: World):
    """`set_down` (an obstacle put in the robot's way) and `clearance` (how near the robot and others come)."""
    world.set_down("red", (0.45, 0.0))
    pose = world.object_pose("red")
    np.testing.assert_allclose(pose.position, [0.45, 0.0, world.scene.table.height], atol=1e-9)
    np.testing.assert_allclose(pose.rotation, np.eye(3), atol=1e-9)
    green = world.object_pose("green").position
    apart = world.clearance("red", ["green"])
    assert 0.0 < apart < np.hypot(*(green - pose.position)[:2])  # the gap between them, at most the centres' distance
    world.set_down("red", tuple(green[:2] + [0.03, 0.0]))  # overlapping green
    assert world.clearance("red", ["green"]) < 0.0
