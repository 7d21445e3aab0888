"""How fast the learned movement is optimised (Sect. 5.2), without physics.

The built-in humanoid on perfect servos (`KinematicRobot`) lifts a cylinder with its
left hand beside another; a stacking skill learned from five synthetic demonstrations
(`L1.bottom@L2.top`) is prepared from there, and its attractor vectors are optimised
by R-Prop on the kinematic rollout as a session does (`MovementOptimisation`, its
defaults). Prints:

- rollout_steps, evaluation_ms (one rollout with every cost and the adjoint gradient)
  and ms_per_step;
- optimisation_s: the whole R-Prop run, and the cost before and after, by term;
- the same through the planner's worker process (`MovementPlanner`), which also
  predicts the start by running reach, grasp and lift kinematically: plan_s, and
  the wall time from the request to the plan in this process (spawning the worker
  included, as at a session's start).

A session plans while the robot reaches, grasps and lifts (about 4 s simulated); the
learned movement starts without a pause when the plan is ready by then. Prints,
asserts nothing. Run: python benchmarks/movement_optimisation.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from timing import best_of

from tutelage.description.objects import cylinder
from tutelage.description.robot import builtin_humanoid
from tutelage.control.collision import CollisionAvoidance
from tutelage.control.movement_optimisation import optimise
from tutelage.kinematics.configuration import Configuration
from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import stacking_demonstrations
from tutelage.memory.procedural import ProceduralMemory
from tutelage.scenarios.scene import GREEN, RED, Table
from tutelage.sequencing.kinematic import KinematicRobot
from tutelage.sequencing.learned import LearnedMovement
from tutelage.sequencing.movement_planning import MovementOptimisation, MovementPlanner, plan_request
from tutelage.sequencing.primitive import Sequence, Status
from tutelage.sequencing.scripted import Grasp, Lift, ReachPreGrasp

SPACE = "L1.bottom@L2.top"


def standing_robot() -> KinematicRobot:
    """Red and green upright on the table, in the regions the left and the right hand reach."""
    table = Table().height
    objects = {"red": cylinder("red", 0.028, 0.08, rgba=RED), "green": cylinder("green", 0.032, 0.10, rgba=GREEN)}
    poses = {name: np.eye(4) for name in objects}
    poses["red"][:3, 3], poses["green"][:3, 3] = [0.42, 0.20, table], [0.44, -0.14, table]
    robot = KinematicRobot(builtin_humanoid(), objects, poses)
    robot.pom.bind({"L1": "red", "L2": "green"})
    return robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    skill = learn_skill(stacking_demonstrations(5, np.random.default_rng(0)), name="stacking", task_space=SPACE)
    optimisation = MovementOptimisation()

    robot = standing_robot()
    request = plan_request(robot.pom, robot.controller.q, {"L1": "red", "L2": "green"},
                           ProceduralMemory.shipped("stacking")["one_handed"].steps,
                           {n: robot.pom.pose(n)[:3, 3].copy() for n in ("red", "green")}, Table().height, skill,
                           optimisation, robot.dt)
    pick = Sequence("pick up red", [ReachPreGrasp("left", "red"), Grasp("left", "red"), Lift("red")])
    assert robot.run(pick, max_time=20.0) is Status.DONE, pick.failure
    movement = LearnedMovement(skill, optimisation=optimisation)
    assert movement.prepare(robot.ctx)
    collision = CollisionAvoidance(robot.pom)
    collision.ignore("red", "green")
    cost, initial, knots = optimisation.problem(movement, Configuration.mirroring(robot.pom.tree, robot.controller.q),
                                                collision)
    steps = cost.rollout.steps
    evaluation, _ = best_of(args.repeat, lambda: cost.evaluate(initial))
    print(f"movement_s: {movement.duration:.2f}  rollout_steps: {steps}  rollout_dt_s: {optimisation.dt}")
    print(f"evaluation_ms: {evaluation * 1e3:.1f}  ms_per_step: {evaluation * 1e3 / steps:.3f}")
    optimisation_s, result = best_of(args.repeat, lambda: optimise(cost, initial, knots, optimisation.iterations))
    print(f"optimisation_s: {optimisation_s:.2f} ({optimisation.iterations} iterations, best of {args.repeat})")
    for term in result.before:
        print(f"  {term:13s} {result.before[term]:10.4g} -> {result.after[term]:10.4g}")

    began = time.perf_counter()
    planner = MovementPlanner()
    try:
        plan = planner.submit(request).future.result()
        first = time.perf_counter() - began
        again = time.perf_counter()
        planner.submit(request).future.result()
        second = time.perf_counter() - again
    finally:
        planner.close()
    print(f"worker plan_s: {plan.seconds:.2f}  request_to_plan_s: {first:.2f} (new worker), {second:.2f} (warm)")


if __name__ == "__main__":
    main()
