"""R-Prop against scipy's L-BFGS-B on the pouring movement's optimisation (Sect. 5.2), without physics.

The built-in humanoid on perfect servos (`KinematicRobot`) has lifted the pouring
lesson's bottle with its left hand; its tall glass stands on the table. A pouring skill
learned from five synthetic pours (the angle space modelled too) is prepared from
there, and its attractor vectors (position and angle, 8 x 4) are optimised on the
kinematic rollout with every cost term, the bottle kept off the glass. Prints:

- evaluation_ms: one rollout with every cost and the adjoint gradient;
- optimise_s: 50 of our R-Prop iterations, and the cost before and after by term,
  with the joint-limit violations (Fig. 15);
- peer_optimise_s: `scipy.optimize.minimize(method="L-BFGS-B")` on the same cost,
  parameters and start, with the same gradient, run until it reaches our final cost
  (or 500 iterations), and its evaluations;
- ratio: optimise_s / peer_optimise_s (below 1: R-Prop is faster to that cost).

Prints, asserts nothing. Run: python benchmarks/optimise.py [--iterations 50] [--repeat 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import minimize
from timing import best_of

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.movement_optimisation import optimise
from tutelage.description.objects import bottle, glass
from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.configuration import Configuration
from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import pouring_demonstrations
from tutelage.scenarios.scene import Table
from tutelage.sequencing.kinematic import KinematicRobot
from tutelage.sequencing.learned import LearnedMovement
from tutelage.sequencing.movement_planning import MovementOptimisation
from tutelage.sequencing.primitive import Sequence, Status
from tutelage.sequencing.scripted import Grasp, Lift, ReachPreGrasp

PLACES = {"bottle": (0.43, 0.14), "tall": (0.45, -0.12)}
"""[m] where the pouring lesson's bottle and tall glass stand (tutelage/scripts/pouring.toml)."""


def lifted_bottle() -> KinematicRobot:
    """The bottle grasped and lifted by the left hand, the glass on the table; L1 = bottle, L2 = tall."""
    table = Table().height
    objects = {"bottle": bottle("bottle"), "tall": glass("tall", radius=0.035, height=0.12)}
    poses = {name: np.eye(4) for name in objects}
    for name, (x, y) in PLACES.items():
        poses[name][:3, 3] = [x, y, table]
    robot = KinematicRobot(builtin_humanoid(), objects, poses)
    robot.pom.bind({"L1": "bottle", "L2": "tall"})
    pick = Sequence("pick up the bottle", [ReachPreGrasp("left", "bottle"), Grasp("left", "bottle"), Lift("bottle")])
    assert robot.run(pick, max_time=20.0) is Status.DONE, pick.failure
    return robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    skill = learn_skill(pouring_demonstrations(5, np.random.default_rng(0)), name="pouring", include_angle=True)
    optimisation = MovementOptimisation()
    robot = lifted_bottle()
    movement = LearnedMovement(skill, optimisation=optimisation, touch=False)
    assert movement.prepare(robot.ctx), movement.failure
    cost, initial, knots = optimisation.problem(movement, Configuration.mirroring(robot.pom.tree, robot.controller.q),
                                                CollisionAvoidance(robot.pom))
    print(f"movement_s: {movement.duration:.2f}  rollout_steps: {cost.rollout.steps}  rollout_dt_s: {optimisation.dt}  "
          f"parameters: {initial.size} ({initial.shape[0]} attractors x {initial.shape[1]})")
    evaluation, _ = best_of(args.repeat, lambda: cost.evaluate(initial))
    print(f"evaluation_ms: {evaluation * 1e3:.1f}")
    optimise_s, result = best_of(args.repeat, lambda: optimise(cost, initial, knots, args.iterations))
    print(f"optimise_s: {optimise_s:.3f} ({args.iterations} R-Prop iterations, best of {args.repeat})")
    for term in result.before:
        print(f"  {term:22s} {result.before[term]:10.4g} -> {result.after[term]:10.4g}")

    target = result.after["total"]

    def stop_at_our_cost(intermediate_result) -> None:
        if intermediate_result.fun <= target:
            raise StopIteration

    peer_s, found = best_of(args.repeat, lambda: minimize(
        cost.objective, initial.ravel(), jac=True, method="L-BFGS-B", callback=stop_at_our_cost,
        options={"maxiter": 500}))
    print(f"peer_optimise_s: {peer_s:.3f} (scipy L-BFGS-B, {found.nfev} evaluations, cost {found.fun:.4g}; "
          f"{'reached' if found.fun <= target else 'did NOT reach'} our final cost {target:.4g}; best of {args.repeat})")
    print(f"ratio: {optimise_s / peer_s:.2f}")


if __name__ == "__main__":
    main()
