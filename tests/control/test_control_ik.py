"""Null-space IK (eq. 13): convergence, null-space independence, limits, unreachable targets."""

import numpy as np
import pytest

from tutelage.architecture.session import table_element
from tutelage.control.attractor import Attractor
from tutelage.control.collision import CollisionAvoidance
from tutelage.control.controller import TaskController
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal, NullSpaceIK
from tutelage.kinematics.limits import JointLimit, VelocityLimit, standard_limits
from tutelage.kinematics.tasks import Orientation, Position, Posture
from tutelage.description.robot import builtin_humanoid
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.scenarios.scene import stacking_scene

DT = 0.01


def _pom() -> PersistentObjectMemory:
    scene = stacking_scene(0)
    return PersistentObjectMemory(builtin_humanoid(), scene.objects, static=[table_element(scene.table)])


def _ik(pom: PersistentObjectMemory, max_speed: float = 1.5, joint_limit_gain: float = 0.5, damping: float = 1e-3, *extra):
    return NullSpaceIK(DT, [*standard_limits(pom.robot, max_speed, joint_limit_gain), *extra], damping=damping)


def _run(ik: NullSpaceIK, configuration: Configuration, goals: list[Goal], steps: int):
    return [ik.step(configuration, goals) for _ in range(steps)]


def test_reaches_a_reachable_hand_target():
    pom = _pom()
    configuration = Configuration(pom.tree)
    target = np.array([0.45, 0.15, 0.95])
    _run(_ik(pom), configuration, [Goal(Position("l_grasp"), target)], 400)
    assert np.linalg.norm(configuration.tree.position("l_grasp") - target) < 1e-4


def test_null_space_term_does_not_disturb_the_task():
    """With and without the secondary cost the task moves identically to first order: J dq_null = 0."""
    pom = _pom()
    rng = np.random.default_rng(0)
    lo, hi = pom.robot.lower, pom.robot.upper
    task = Position("l_grasp")
    for _ in range(5):
        q = rng.uniform(lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo))
        q[[0, 1]] = 0.0
        configuration = Configuration(pom.tree, q)
        goal = Goal(task, task.value(pom.tree) + rng.normal(0, 0.005, 3))
        plain = _ik(pom, 100.0, 0.0, 1e-9)
        with_null = _ik(pom, 100.0, 5.0, 1e-9)
        dq_plain = plain.solve(configuration, [goal]).q - q
        dq_null = with_null.solve(configuration, [goal]).q - q
        jac = task.jacobian(pom.tree)
        assert np.abs(dq_null - dq_plain).max() > 1e-4, "the null-space term is active"
        np.testing.assert_allclose(jac @ dq_null, jac @ dq_plain, atol=1e-7)


def test_joint_limits_and_speed_limits_are_never_exceeded():
    pom = _pom()
    ik = _ik(pom, max_speed=1.5)
    names = pom.robot.joint_names
    posture = Posture(list(range(len(names))), len(names))
    beyond = pom.robot.upper + 1.0
    configuration = Configuration(pom.tree)
    q = configuration.q
    for report in _run(ik, configuration, [Goal(posture, beyond)], 300):
        assert np.all(report.q <= pom.robot.upper) and np.all(report.q >= pom.robot.lower)
        assert np.all(np.abs(report.q - q) <= 1.5 * DT + 1e-12)
        q = report.q
    np.testing.assert_allclose(q, pom.robot.upper, atol=1e-9)


@pytest.mark.parametrize("order", ["speed first", "joints first"])
def test_the_step_bounds_hold_in_either_order(order: str):
    """Clipping to the joint limits and scaling to the speed limits each keep the other's guarantee."""
    pom = _pom()
    bounds = [VelocityLimit(0.5), JointLimit.of(pom.robot, gain=0.0)]
    ik = NullSpaceIK(DT, bounds if order == "speed first" else bounds[::-1])
    names = pom.robot.joint_names
    configuration = Configuration(pom.tree)
    rng = np.random.default_rng(3)
    for _ in range(100):
        q = configuration.q
        report = ik.step(configuration, [Goal(Posture(list(range(len(names))), len(names)), q + rng.normal(0, 1.0, len(q)))])
        assert np.all(report.q <= pom.robot.upper) and np.all(report.q >= pom.robot.lower)
        assert np.all(np.abs(report.q - q) <= 0.5 * DT + 1e-12)


def test_unreachable_target_converges_to_nearest_pose_without_nan():
    pom = _pom()
    shoulder = pom.tree.position("l_shoulder_pitch_link")
    far = shoulder + np.array([2.0, 0.0, 0.0])
    configuration = Configuration(pom.tree)
    task = Position("l_grasp")
    history = _run(_ik(pom), configuration, [Goal(task, far)], 600)
    assert np.all(np.isfinite(configuration.q))
    hand = configuration.tree.position("l_grasp")
    reach = np.linalg.norm(hand - shoulder)
    assert hand[0] > shoulder[0] + 0.9 * reach, "the arm stretches towards the target"
    errors = [r.errors[task.key] for r in history]
    assert errors[-1] == pytest.approx(errors[-50], abs=1e-3), "the error has stopped shrinking"


def test_attractor_converges_smoothly_within_its_speed_bound():
    task = Posture([0], 1)
    attractor = Attractor(task, np.zeros(1), np.ones(1), omega=4.0, max_speed=0.5)
    values, speeds = [], []
    for _ in range(400):
        values.append(attractor.step(DT)[0])
        speeds.append(attractor.velocity[0])
    assert np.all(np.diff(values) >= -1e-12), "monotone: a critically damped attractor does not overshoot"
    assert max(speeds) <= 0.5 + 1e-12
    assert speeds[0] < 0.4 * max(speeds), "starts from rest and speeds up gradually"
    assert attractor.settled(1e-3)


def test_an_attractor_with_an_acceleration_bound_speeds_up_no_harder_and_still_arrives():
    """25 cm at w = 4 starts at 4 m/s^2 unbounded; bounded to 1 m/s^2 it takes longer but gets there."""
    task = Position("l_grasp")
    free = Attractor(task, np.zeros(3), np.array([0.0, -0.25, 0.0]), omega=4.0, max_speed=0.25)
    gentle = Attractor(task, np.zeros(3), np.array([0.0, -0.25, 0.0]), omega=4.0, max_speed=0.25, max_acceleration=1.0)
    accelerations = {}
    for name, attractor in (("free", free), ("gentle", gentle)):
        velocities = []
        for _ in range(600):
            attractor.step(DT)
            velocities.append(attractor.velocity.copy())
        accelerations[name] = np.linalg.norm(np.diff(velocities, axis=0), axis=1).max() / DT
        assert attractor.settled(1e-3)
    assert accelerations["gentle"] <= 1.0 + 1e-9
    assert accelerations["free"] > 3.0, "without the bound the start is hard (so the bound is what keeps it gentle)"


def test_an_orientation_attractor_moves_its_reference_along_the_geodesic():
    """The reference turns about one fixed axis from start to target (steps taken on the rotation group)."""
    task = Orientation("l_hand")
    start, target = np.array([0.0, 1.4, 0.0]), np.array([1.2, 0.0, 0.9])
    attractor = Attractor(task, start, target, omega=4.0, max_speed=1.0)
    axis = task.difference(target, start)
    axis /= np.linalg.norm(axis)
    for _ in range(800):
        turned = task.difference(attractor.step(DT), start)
        np.testing.assert_allclose(turned - (turned @ axis) * axis, 0.0, atol=1e-9)
    assert attractor.settled(1e-3)


def test_controller_reports_convergence_of_a_reachable_target():
    pom = _pom()
    controller = TaskController(_ik(pom), Configuration.mirroring(pom.tree), memory=pom.tree)
    task = Position("r_grasp")
    target = np.array([0.42, -0.12, 0.92])
    controller.pursue(task, target, tolerance=0.002)
    for _ in range(500):
        controller.step()
        if controller.converged(task.key):
            break
    assert controller.converged(task.key)


def test_collision_avoidance_pushes_an_elbow_away_from_the_torso():
    pom = _pom()
    collision = CollisionAvoidance(pom, activation=0.05, gain=1.0)
    ik = _ik(pom, 1.5, 0.0, 1e-3, collision)
    q = pom.tree.q.copy()
    q[pom.robot.joint_index("l_shoulder_pitch")] = -0.4
    q[pom.robot.joint_index("l_shoulder_roll")] = -0.45
    q[pom.robot.joint_index("l_elbow")] = -1.7
    configuration = Configuration.mirroring(pom.tree, q)
    task = Position("l_grasp")
    goal = Goal(task, task.value(configuration.tree))

    def torso_gap() -> float:
        near = collision.proximities(configuration.tree)
        gaps = [p.distance for p in near if {p.a.name, p.b.name} & {"torso"} and p.a.owner != p.b.owner]
        return min(gaps) if gaps else np.inf

    start = torso_gap()
    assert start < 0.0, "the elbow starts inside the torso's activation zone"
    for _ in range(200):
        ik.step(configuration, [goal])
    assert torso_gap() > start + 0.01
    np.testing.assert_allclose(task.value(configuration.tree), goal.target, atol=1e-3)


def test_broad_phase_never_misses_a_near_pair():
    pom = _pom()
    on_table = np.eye(4)
    on_table[:3, 3] = [0.45, 0.2, 0.72]
    pom.observe("red", on_table, 0.0)
    pom.attach("red", to="left")
    collision = CollisionAvoidance(pom, activation=0.05)
    rng = np.random.default_rng(1)
    for _ in range(40):
        q = rng.uniform(pom.robot.lower, pom.robot.upper)
        pom.tree.update(q)
        candidates = set(collision.candidates(pom.tree).tolist())
        world = collision.world_poses
        for k, (a, b, compute) in enumerate(collision._pairs):
            ia, ib = collision._pair_a[k], collision._pair_b[k]
            for shape, pose in ((a, world[ia]), (b, world[ib])):
                shape.transform.setRotation(pose[:3, :3])
                shape.transform.setTranslation(pose[:3, 3])
            collision._result.clear()
            distance = compute(a.transform, b.transform, collision._request, collision._result)
            if distance < collision.activation:
                assert k in candidates, f"{a.name}-{b.name} at {distance:.3f} m was culled"


def test_a_weight_per_row_scales_the_rows_as_one_weight_does():
    pom = _pom()
    configuration = Configuration(pom.tree)
    task = Position("l_grasp")
    target = task.value(pom.tree) + np.array([0.02, -0.01, 0.03])
    ik = _ik(pom)
    one = ik.solve(configuration, [Goal(task, target, 0.3), Goal(Posture([3], 16), np.zeros(1))]).q
    rows = ik.solve(configuration, [Goal(task, target, np.full(3, 0.3)), Goal(Posture([3], 16), np.zeros(1))]).q
    np.testing.assert_allclose(rows, one, atol=1e-12)
    skewed = ik.solve(configuration, [Goal(task, target, np.array([0.3, 0.3, 3.0])), Goal(Posture([3], 16), np.zeros(1))]).q
    assert np.abs(skewed - one).max() > 1e-4, "the rows' weights matter"
