"""The learned movement optimised before it runs (Sect. 5.2): its problem, from the robot's state.

A prepared `LearnedMovement` knows its task (the skill's space on the linked objects),
the goals it keeps (objects upright), its per-axis weights and its planned target
x*(t). From these and a configuration of the robot (the commanded one now, or one
predicted for the movement's start) this builds the movement cost of
`tutelage.control.movement_optimisation` on a kinematic rollout over the movement's
duration and a settling time after it, with

- K attractor vectors at evenly spaced knots over the duration, starting at x*(t_k);
- the GMR of the skill at each step of the rollout (on the movement's clock);
- the collision avoidance of the scene, with the linked objects free to touch;

and optimises it with R-Prop.

Planning ahead (the paper's last paragraph of Sect. 5.2): when a sequence begins, the
chart knows which steps come before its skill (reach, grasp, lift). A `MovementPlanner`
sends what the robot knows now (a `PlanRequest`) to a worker process, which runs those
steps on a kinematic robot (`KinematicRobot`: perfect servos, the objects where the
memory has them) to predict the state in which the skill will start, and optimises the
movement from there while the real robot makes the preparatory movements. When the
skill starts, `PlannedAhead` takes the plan if the movement starts where it was
predicted to (within `PREDICTION_TOLERANCE`), and optimises again from the actual state
if not, saying so (starting from the plan, moved to the actual start). The simulated
world waits for a plan that is late and for an optimisation again, so that a run does
not depend on the machine's speed; how long it waited is measured (`paused_s`).
"""

from __future__ import annotations

import time
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from typing import Any

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.movement_optimisation import CostWeights, MovementCost, OptimisedMovement, optimise
from tutelage.control.rollout import AttractorRollout
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal
from tutelage.description.objects import ObjectDescription
from tutelage.description.robot import RobotDescription
from tutelage.kinematics.limits import JointLimit
from tutelage.learning.skill import LearnedSkill
from tutelage.memory.pom import PersistentObjectMemory, StaticElement
from tutelage.memory.procedural import Step
from tutelage.sequencing.kinematic import KinematicRobot
from tutelage.sequencing.learned import OMEGA, LearnedMovement
from tutelage.sequencing.primitive import RobotContext, Status
from tutelage.sequencing.steps import scripted_primitive

PREDICTION_TOLERANCE = 0.01
"""[m] a plan is taken if the movement starts this near where the planner predicted."""


@dataclass(frozen=True)
class MovementOptimisation:
    """How a learned movement is optimised; called with a started movement and its context.

    Attributes:
        weights: the cost terms' weights.
        attractors: K, the number of attractor vectors.
        iterations: R-Prop's iterations.
        dt: [s] the rollout's step: four control periods, for speed (R-Prop needs only the
            gradient's signs; at 0.04 s the movements and their costs are those of 0.02 s).
        settle: [s] of the horizon after the movement's duration, for it to come to rest.
    """

    weights: CostWeights = field(default_factory=CostWeights)
    attractors: int = 8
    iterations: int = 12
    dt: float = 0.04
    settle: float = 1.0

    def __call__(self, movement: LearnedMovement, ctx: RobotContext) -> OptimisedMovement:
        """Optimise from the commanded configuration, with the objects where the memory has them."""
        configuration = Configuration.mirroring(ctx.pom.tree, ctx.controller.q)
        cost, initial, knots = self.problem(movement, configuration, ctx.collision)
        return optimise(cost, initial, knots, self.iterations)

    def again(self, movement: LearnedMovement, ctx: RobotContext, plan: Plan) -> OptimisedMovement:
        """Optimise from the actual state, starting from a plan made for another start, in half the iterations.

        The plan's vectors are moved by the offset of the actual start from the
        predicted one, fully at the first knot and not at all at the last.
        """
        configuration = Configuration.mirroring(ctx.pom.tree, ctx.controller.q)
        cost, _, knots = self.problem(movement, configuration, ctx.collision)
        fade = np.linspace(1.0, 0.0, len(knots))[:, None]
        initial = plan.optimised.attractors + fade * (movement.driven.value(ctx.pom.tree) - plan.start)
        return optimise(cost, initial, knots, max(1, self.iterations // 2))

    def problem(
        self, movement: LearnedMovement, configuration: Configuration, collision: CollisionAvoidance | None
    ) -> tuple[MovementCost, np.ndarray, np.ndarray]:
        """The cost, the initial attractor vectors (K, 3) and their knots (K,) [s] of a prepared movement."""
        if movement.task is None:
            raise ValueError(f"{movement.name} is not prepared: {movement.failure}")
        steps = int(round((movement.duration + self.settle) / self.dt))
        knots = np.linspace(0.0, movement.duration, self.attractors)
        initial = np.array([movement.drive_at(t)[0] for t in knots])
        weights = np.array([movement.drive_at(t)[1] for t in self.dt * np.arange(steps)])
        keep = [Goal(task, value, weight) for task, value, weight in movement.keep]
        joint_limit = JointLimit.of(configuration.tree.robot)
        rollout = AttractorRollout(configuration, movement.driven, knots, steps, self.dt, OMEGA, weights, keep,
                                   joint_limit)
        skill_times = movement.skill_time(self.dt * np.arange(1, steps + 1))
        means, covariances = _imitated(movement.skill, skill_times)
        max_speed = configuration.tree.robot.description.max_joint_speed
        cost = MovementCost(rollout, means, covariances, joint_limit, collision, max_speed, self.weights)
        return cost, initial, knots


def _imitated(skill: LearnedSkill, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The GMR the movement imitates at `times` (T,): means (T, d) and covariances (T, d, d).

    With an angle model, d = 4: the position's Gaussians and the angle's, independent.
    """
    position = skill.reproduce(times)
    if skill.orientation is None:
        return position.means, position.covariances
    angle = skill.reproduce_angle(times)
    covariances = np.zeros((len(times), 4, 4))
    covariances[:, :3, :3], covariances[:, 3:, 3:] = position.covariances, angle.covariances
    return np.concatenate([position.means, angle.means], axis=1), covariances


class PlanningFailed(RuntimeError):
    """The preparatory steps could not be predicted (a step failed on the kinematic robot)."""


@dataclass(frozen=True)
class PlanRequest:
    """What the robot knows when a sequence begins, for a worker to plan its skill (all picklable).

    Attributes:
        robot: the robot's description.
        objects: the descriptions of the objects in memory, by name.
        poses: their world poses (4, 4) as the memory holds them.
        held: object -> the side of the hand that holds it now.
        static: the memory's fixed elements (the table).
        q: the commanded joint angles [rad], shape (nv,).
        linked: role (L1, L2) -> object.
        steps: the scripted steps before the skill.
        touch: whether the skill's two objects may touch (its slot's `touch`).
        homes: object -> where it stood when the sequence began, world position (3,).
        table_height: [m] of the table top.
        skill: the skill the sequence's slot holds.
        optimisation: how to optimise it.
        dt: the control period [s].
    """

    robot: RobotDescription
    objects: dict[str, ObjectDescription]
    poses: dict[str, np.ndarray]
    held: dict[str, str]
    static: tuple[StaticElement, ...]
    q: np.ndarray
    linked: dict[str, str]
    steps: tuple[Step, ...]
    touch: bool
    homes: dict[str, np.ndarray]
    table_height: float
    skill: LearnedSkill
    optimisation: MovementOptimisation
    dt: float


def plan_request(
    pom: PersistentObjectMemory,
    q: np.ndarray,
    linked: dict[str, str],
    steps: tuple[Step, ...],
    homes: dict[str, np.ndarray],
    table_height: float,
    skill: LearnedSkill,
    optimisation: MovementOptimisation,
    dt: float,
) -> PlanRequest:
    """A request from what the memory holds now (objects, holders, the table) and the commanded q (nv,).

    `steps` are the sequence's steps; the request keeps those before its skill.
    """
    skill_at = next(i for i, step in enumerate(steps) if step.slot is not None)
    before, slot = steps[:skill_at], steps[skill_at].slot
    objects = list(pom.objects)
    return PlanRequest(
        robot=pom.robot.description, objects={name: pom.description(name) for name in objects},
        poses={name: pom.pose(name).copy() for name in objects},
        held={name: pom.holder(name) for name in objects if pom.holder(name) is not None},
        static=tuple(pom.static.values()), q=np.array(q, dtype=float), linked=dict(linked), steps=tuple(before),
        touch=slot.touch, homes=dict(homes), table_height=table_height, skill=skill, optimisation=optimisation, dt=dt,
    )


@dataclass(frozen=True)
class Plan:
    """An optimised movement for a predicted start.

    Attributes:
        optimised: the attractor vectors.
        start: (d,) the driven task's value where the movement was predicted to start (`LearnedMovement.driven`).
        seconds: wall-clock time of the prediction and the optimisation.
    """

    optimised: OptimisedMovement
    start: np.ndarray
    seconds: float


def plan_ahead(request: PlanRequest) -> Plan:
    """Predict the skill's start by running the steps before it kinematically, and optimise from there.

    Raises:
        PlanningFailed: if a step fails on the kinematic robot.
    """
    began = time.perf_counter()
    robot = KinematicRobot(request.robot, request.objects, request.poses, dt=request.dt, static=request.static)
    robot.controller.q = request.q
    robot.pom.set_joint_positions(request.q, 0.0)
    for obj, side in request.held.items():
        robot.hold(obj, side)
    robot.pom.bind(dict(request.linked))
    for step in request.steps:
        primitive = scripted_primitive(step, request.linked, request.homes, request.table_height)
        if robot.run(primitive, max_time=30.0) is not Status.DONE:
            raise PlanningFailed(f"step {step.name!r} failed on the kinematic robot: {primitive.failure}")
        if step.kind == "grasp":
            for side, role in step.hands.items():
                if robot.pom.holder(request.linked[role]) != side:
                    raise PlanningFailed(f"on the kinematic robot the {side} hand did not take hold of "
                                         f"{request.linked[role]}")
    # Started as the session starts it: the roles bound, the linked objects free to touch if they may, optimised.
    robot.ctx.collision = CollisionAvoidance(robot.pom)
    movement = LearnedMovement(request.skill, optimisation=request.optimisation, touch=request.touch)
    movement.start(robot.ctx)
    if movement.optimised is None:
        raise PlanningFailed(movement.failure)
    return Plan(movement.optimised, movement.driven.value(robot.pom.tree), time.perf_counter() - began)


def _warm_up() -> None:
    """Nothing: run once in a new worker so that its imports are done before the first plan."""


class MovementPlanner:
    """A worker process that plans learned movements ahead; `close` it when done."""

    def __init__(self) -> None:
        self._pool = ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn"))
        self._pool.submit(_warm_up)

    def submit(self, request: PlanRequest) -> PlannedAhead:
        """Start planning; the returned optimiser takes the plan when the movement starts."""
        return PlannedAhead(self._pool.submit(plan_ahead, request), request.optimisation)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class PlannedAhead:
    """The optimiser of a learned movement whose plan a worker is making (see the module docstring).

    Attributes:
        report: after the movement started: the plan's time, how long the world waited
            for it, whether it optimised again, how long the movement's start was held up
            in all (in seconds and in control periods: the pause a robot in real time
            would have made), and how far off the predicted start was.
    """

    def __init__(self, future: Future[Plan], optimisation: MovementOptimisation) -> None:
        self.future, self.optimisation = future, optimisation
        self.report: dict[str, Any] = {}

    def __call__(self, movement: LearnedMovement, ctx: RobotContext) -> OptimisedMovement:
        waited = time.perf_counter()
        try:
            plan: Plan | None = self.future.result()
            failure = None
        except PlanningFailed as error:
            plan, failure = None, str(error)
        stall = time.perf_counter() - waited
        start = movement.driven.value(ctx.pom.tree)
        positional = movement.task.dim  # the tolerance is on the position (an angle beside it is not metres)
        off = None if plan is None else float(np.linalg.norm(start[:positional] - plan.start[:positional]))
        taken = plan is not None and off <= PREDICTION_TOLERANCE
        if taken:
            ctx.say(f"{movement.name}: planned ahead; it starts {off * 100:.1f} cm from the predicted start")
            optimised = plan.optimised
        else:
            reason = failure or f"it starts {off * 100:.1f} cm from the predicted start"
            ctx.say(f"{movement.name}: {reason}; optimising again from where it is")
            optimised = self.optimisation(movement, ctx) if plan is None else self.optimisation.again(movement, ctx, plan)
        paused = time.perf_counter() - waited
        self.report = {
            "plan_s": None if plan is None else round(plan.seconds, 3),
            "waited_for_plan_s": round(stall, 3),
            "reoptimised": not taken,
            "paused_s": round(paused, 3),
            "paused_control_periods": int(np.ceil(paused / ctx.controller.ik.dt - 1e-9)),
            "start": np.round(start, 4).tolist(),
            "predicted_start": None if plan is None else np.round(plan.start, 4).tolist(),
            "predicted_start_off_m": None if off is None else round(off, 4),
        }
        return optimised
