"""The learned movement optimised before it runs (Sect. 5.2): its problem, from the robot's state.

A prepared `LearnedMovement` knows its task (the skill's space on the linked objects),
the goals it keeps (objects upright), its per-axis weights and its planned target
x*(t). From these and a configuration of the robot (the commanded one now, or one
predicted for the movement's start) this builds the movement cost of
`tutelage.control.movement_optimisation` on a kinematic rollout over the movement's
duration and a settling time after it, with

- K attractor vectors at evenly spaced knots over the duration, starting at x*(t_k);
- the GMR of the skill at each step of the rollout (on the stretched time base);
- the collision avoidance of the scene, with the linked objects free to touch;

and optimises it with R-Prop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.movement_optimisation import CostWeights, MovementCost, OptimisedMovement, optimise
from tutelage.control.rollout import AttractorRollout
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal
from tutelage.kinematics.limits import JointLimit
from tutelage.sequencing.learned import OMEGA, LearnedMovement
from tutelage.sequencing.primitive import RobotContext


@dataclass(frozen=True)
class MovementOptimisation:
    """How a learned movement is optimised; called with a started movement and its context.

    Attributes:
        weights: the cost terms' weights.
        attractors: K, the number of attractor vectors.
        iterations: R-Prop's iterations.
        dt: [s] the rollout's step (coarser than the control period, for speed).
        settle: [s] of the horizon after the movement's duration, for it to come to rest.
    """

    weights: CostWeights = field(default_factory=CostWeights)
    attractors: int = 8
    iterations: int = 20
    dt: float = 0.02
    settle: float = 1.0

    def __call__(self, movement: LearnedMovement, ctx: RobotContext) -> OptimisedMovement:
        """Optimise from the commanded configuration, with the objects where the memory has them."""
        configuration = Configuration.mirroring(ctx.pom.tree, ctx.controller.q)
        cost, initial, knots = self.problem(movement, configuration, ctx.collision)
        return optimise(cost, initial, knots, self.iterations)

    def problem(
        self, movement: LearnedMovement, configuration: Configuration, collision: CollisionAvoidance | None
    ) -> tuple[MovementCost, np.ndarray, np.ndarray]:
        """The cost, the initial attractor vectors (K, 3) and their knots (K,) [s] of a prepared movement."""
        if movement.task is None:
            raise ValueError(f"{movement.name} is not prepared: {movement.failure}")
        steps = int(round((movement.duration + self.settle) / self.dt))
        knots = np.linspace(0.0, movement.duration, self.attractors)
        initial = np.array([movement.target_at(t)[0] for t in knots])
        weights = np.array([movement.target_at(t)[1] for t in self.dt * np.arange(steps)])
        keep = [Goal(task, value, weight) for task, value, weight in movement.keep]
        joint_limit = JointLimit.of(configuration.tree.robot)
        rollout = AttractorRollout(configuration, movement.task, knots, steps, self.dt, OMEGA, weights, keep, joint_limit)
        skill_times = np.minimum(self.dt * np.arange(1, steps + 1) / movement.stretch, movement.skill.duration)
        series = movement.skill.reproduce(skill_times)
        max_speed = configuration.tree.robot.description.max_joint_speed
        cost = MovementCost(rollout, series.means, series.covariances, joint_limit, collision, max_speed, self.weights)
        return cost, initial, knots
