"""The robot's one model file, read by MuJoCo (the world) and Pinocchio (the mind), agrees."""

import mujoco
import numpy as np
import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.tree import RobotKinematics
from tutelage.scenarios.scene import stacking_scene
from tutelage.scenarios.world import World


@pytest.fixture(scope="module")
def models():
    description = builtin_humanoid()
    return description, World(description, stacking_scene(0)), RobotKinematics(description)


def test_same_joints_in_the_same_order_with_the_same_limits(models):
    _, world, robot = models
    assert world.joint_names == robot.joint_names
    assert len(robot.joint_names) == 16
    m = world.model
    ranges = np.array([m.joint(n).range for n in world.joint_names])
    np.testing.assert_allclose(ranges[:, 0], robot.lower)
    np.testing.assert_allclose(ranges[:, 1], robot.upper)


def test_frame_placements_agree_at_random_poses(models):
    description, world, robot = models
    import pinocchio as pin

    sites = [h.grasp_frame for h in description.hands.values()] + [description.head.optical_frame]
    bodies = [b for b in (world.model.body(i).name for i in range(1, world.model.nbody)) if robot.has_frame(b)]
    assert len(bodies) >= 17, "every robot body is a Pinocchio frame"
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(robot.lower, robot.upper)
        world.data.qpos[world.robot_servos.qpos] = q
        mujoco.mj_kinematics(world.model, world.data)
        pin.framesForwardKinematics(robot.model, robot.data, q)
        for site in sites:
            mj = world.site_pose(site)
            placement = robot.data.oMf[robot.frame_id(site)]
            np.testing.assert_allclose(placement.translation, mj.position, atol=1e-9, err_msg=site)
            np.testing.assert_allclose(placement.rotation, mj.rotation, atol=1e-9, err_msg=site)
        for body in bodies:
            b = world.model.body(body).id
            placement = robot.data.oMf[robot.frame_id(body)]
            np.testing.assert_allclose(placement.translation, world.data.xpos[b], atol=1e-9, err_msg=body)
            np.testing.assert_allclose(placement.rotation, world.data.xmat[b].reshape(3, 3), atol=1e-9, err_msg=body)


def test_optical_frame_matches_the_rendering_camera(models):
    """The optical frame (z forward, x right, y down) is MuJoCo's camera (-z forward, y up) turned."""
    description, world, _ = models
    mujoco.mj_forward(world.model, world.data)
    cam = world.model.camera(description.head.camera).id
    optical = world.site_pose(description.head.optical_frame)
    camera_rotation = world.data.cam_xmat[cam].reshape(3, 3)
    np.testing.assert_allclose(optical.position, world.data.cam_xpos[cam], atol=1e-12)
    np.testing.assert_allclose(optical.rotation, camera_rotation @ np.diag([1.0, -1.0, -1.0]), atol=1e-9)
    assert world.model.cam_fovy[cam] == description.head.fovy_deg


def test_collision_geometry_agrees(models):
    description, world, robot = models
    collision_geoms = {g.name for g in robot.geometry.geometryObjects}
    mj_geoms = {
        world.model.geom(i).name
        for i in range(world.model.ngeom)
        if world.model.geom_bodyid[i] != 0
        and world.model.body(world.model.geom_bodyid[i]).name in {robot.model.frames[f].name for f in range(len(robot.model.frames))}
        and (world.model.geom_contype[i] or world.model.geom_conaffinity[i])
    }
    assert collision_geoms == mj_geoms


def test_no_robot_link_touches_another_at_rest(models):
    """Contacts inside the robot would fight its servos: none at the rest posture."""
    _, world, _ = models
    m, d = world.model, world.data
    mujoco.mj_forward(m, d)
    torso = m.body("torso").id
    robot_geom = lambda g: m.body_rootid[m.geom_bodyid[g]] == torso  # noqa: E731
    touching = [
        (m.geom(c.geom1).name, m.geom(c.geom2).name)
        for c in d.contact[: d.ncon]
        if robot_geom(c.geom1) and robot_geom(c.geom2)
    ]
    assert touching == []
