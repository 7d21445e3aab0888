"""One IK step for the bimanual stacking task set: ours (eq. 13) against mink, same run.

The state is taken from the scripted bimanual stacking run at the moment both objects
are held and red is being lowered onto green. Both solvers get the same tasks:

    red.bottom relative to green.top (3-D position)   ours: Position    mink: RelativeFrameTask
    red upright, green upright (axis to world z)        ours: Inclination mink: AxisAlignTask
    green.bottom in the world (3-D, weight 0.3)         ours: Position    mink: FrameTask
    head camera looking at green                        ours: Gaze        mink: LookAtTask

with joint limits, joint speed limits and collision avoidance on the same pairs (ours a
null-space cost, mink its CollisionAvoidanceLimit inequality, solved by daqp). Both
steps include the forward kinematics at q (ours `Configuration.update`, mink's
`Configuration.update`) and the solve. mink
needs the grasped objects as bodies of its MuJoCo model, so its model is the robot file
with red and green welded into the hands at their grasped poses.

Prints `ik_step_ms`, `peer_ik_step_ms` and `ratio`, then the same without collision
avoidance. Run: python benchmarks/ik_step.py [--steps N]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mink  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from tutelage.architecture.session import Session  # noqa: E402
from tutelage.architecture.stacking_run import prepare_scripted_stacking  # noqa: E402
from tutelage.kinematics.ik import Goal, NullSpaceIK  # noqa: E402
from tutelage.kinematics.tasks import PositionKey  # noqa: E402
from tutelage.kinematics.tree import inverse  # noqa: E402
from tutelage.sequencing.scripted import MoveFeature  # noqa: E402


def bimanual_state() -> tuple[Session, list[Goal]]:
    """Run the scripted bimanual stacking until red is lowered onto green; return the session and goals."""
    session, sequence, _ = prepare_scripted_stacking("both", seed=0, echo=None)
    sequence.start(session.ctx)
    while not (isinstance(sequence.steps[sequence.index], MoveFeature) and sequence.steps[sequence.index].index == 1):
        sequence.tick(session.ctx)
        session.tick()
    goals = [Goal(a.attractor.task, a.attractor.reference.copy(), a.weight) for a in session.controller.active.values()]
    return session, goals


def median_ms(steps: int, *solvers) -> list[float]:
    """Median wall time [ms] of one call of each solver, measured in interleaved rounds.

    Alternating short rounds of every solver keeps a change in machine load from
    favouring one of them.
    """
    times: list[list[float]] = [[] for _ in solvers]
    rounds = 20
    for _ in range(rounds):
        for step, bucket in zip(solvers, times):
            for _ in range(max(1, steps // rounds)):
                start = time.perf_counter()
                step()
                bucket.append(time.perf_counter() - start)
    return [1e3 * float(np.median(bucket)) for bucket in times]


def mink_model(session: Session) -> mujoco.MjModel:
    """The robot file with red in the left hand and green in the right, plus table and feature sites."""
    spec = mujoco.MjSpec.from_file(str(session.pom.robot.description.mjcf_path))
    tree = session.controller.configuration.tree
    for obj, hand in (("red", "l_hand"), ("green", "r_hand")):
        local = inverse(tree.pose(hand)) @ tree.pose(obj)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, local[:3, :3].ravel())
        body = spec.body(hand).add_body(name=obj, pos=local[:3, 3], quat=quat)
        proxy = session.pom.description(obj).proxy
        body.add_geom(name=obj, type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[*proxy.shape.size, 0], pos=proxy.pos)
        for feature in ("top", "bottom"):
            body.add_site(name=f"{obj}_{feature}", pos=session.pom.description(obj).feature_point(feature))
    table = session.pom.static["table"]
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=table.part.shape.size, pos=table.pose[:3, 3])
    return spec.compile()


def mink_problem(session: Session, goals: list[Goal], with_collisions: bool):
    model = mink_model(session)
    configuration = mink.Configuration(model)
    q = session.controller.q.copy()
    configuration.update(q)
    tree = session.controller.configuration.tree
    target = {g.task.key: g.target for g in goals}
    relative = mink.RelativeFrameTask("red_bottom", "site", "green_top", "site", position_cost=1.0, orientation_cost=0.0)
    relative.set_target(mink.SE3.from_translation(target[PositionKey("red.bottom", "green.top", "xyz")]))
    red_up = mink.AxisAlignTask("red", "body", axis=(0, 0, 1))
    red_up.set_target(np.array([0.0, 0.0, 1.0]))
    green_up = mink.AxisAlignTask("green", "body", axis=(0, 0, 1))
    green_up.set_target(np.array([0.0, 0.0, 1.0]))
    green_place = mink.FrameTask("green_bottom", "site", position_cost=0.3, orientation_cost=0.0)
    green_place.set_target(mink.SE3.from_translation(target[PositionKey("green.bottom", "world", "xyz")]))
    look = mink.LookAtTask("head_camera_optical", "site", axis=(0, 0, 1))
    look.set_target(tree.position("green"))
    tasks = [relative, red_up, green_up, green_place, look]
    limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, {n: 1.5 for n in session.pom.robot.joint_names})]
    pairs = []
    if with_collisions:
        names = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, s.name) >= 0 for s in session.collision.shapes}
        assert all(names), "every one of our shapes is a geom of the mink model"
        pairs = [([a.name], [b.name]) for a, b, _ in session.collision._pairs]
        limits.append(
            mink.CollisionAvoidanceLimit(
                model, pairs, minimum_distance_from_collisions=0.005, collision_detection_distance=session.collision.activation
            )
        )
    dt = session.controller.ik.dt

    def step() -> None:
        configuration.update(q)
        velocity = mink.solve_ik(configuration, tasks, dt, solver="daqp", damping=1e-3, limits=limits)
        configuration.integrate(velocity, dt)

    return step, len(pairs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    session, goals = bimanual_state()
    ik = session.controller.ik
    configuration = session.controller.configuration
    q = configuration.q.copy()
    print(f"task set: {', '.join(g.task.name for g in goals)}  ({sum(g.task.dim for g in goals)} rows, nv={len(q)})")
    collision = session.collision

    def ours_step(solver: NullSpaceIK) -> None:
        """Forward kinematics at q and one solve, as mink's step does (update, solve, integrate)."""
        configuration.update(q)
        solver.solve(configuration, goals)

    peer_step, pairs = mink_problem(session, goals, with_collisions=True)
    ours, peer = median_ms(args.steps, lambda: ours_step(ik), peer_step)
    near = len(collision.proximities(configuration.tree))
    print(f"collision pairs: {pairs} (ours checks the same pairs; {near} within {collision.activation} m now)")
    print(f"ik_step_ms: {ours:.4f}")
    print(f"peer_ik_step_ms: {peer:.4f}")
    print(f"ratio: {ours / peer:.3f}")

    peer_free_step, _ = mink_problem(session, goals, with_collisions=False)

    free_ik = NullSpaceIK(ik.dt, [limit for limit in ik.limits if limit is not collision], damping=ik.damping)
    free, peer_free = median_ms(args.steps, lambda: ours_step(free_ik), peer_free_step)
    print(f"without collision avoidance: ik_step_ms: {free:.4f}  peer_ik_step_ms: {peer_free:.4f}  ratio: {free / peer_free:.3f}")


if __name__ == "__main__":
    main()
