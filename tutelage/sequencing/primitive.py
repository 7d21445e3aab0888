"""Movement primitives: the building blocks the sequencing layer chains (paper Sect. 2.2, 5.1).

A primitive starts, is ticked once per control period until it reports DONE or
FAILED, and acts only through the `RobotContext`: it reads the Persistent Object
Memory, sets task goals on the controller, commands the hands and changes the body
schema. `AttractorPrimitive` is the common kind: a task set and a sequence of attractor
targets (waypoints) that it steps through as each is reached.
"""

from __future__ import annotations

import enum
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.controller import TaskController
from tutelage.kinematics.tasks import Task
from tutelage.memory.pom import PersistentObjectMemory


class Status(enum.Enum):
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


class Hands(Protocol):
    """The robot's hand commands and touch sensing."""

    def close(self, side: str) -> None: ...

    def open(self, side: str) -> None: ...

    def holding(self, side: str) -> str | None: ...


@dataclass
class RobotContext:
    """What primitives act through: memory, controller, collision avoidance, hands, clock."""

    pom: PersistentObjectMemory
    controller: TaskController
    collision: CollisionAvoidance | None
    hands: Hands
    time: float = 0.0
    log: list[str] = field(default_factory=list)

    def say(self, message: str) -> None:
        """Record a progress line (the session prints and stores them)."""
        self.log.append(f"[{self.time:6.2f} s] {message}")


class Primitive(ABC):
    """A movement primitive. Subclasses implement `start` and `tick`."""

    name: str = "primitive"
    failure: str = ""

    @abstractmethod
    def start(self, ctx: RobotContext) -> None:
        """Called once when the primitive becomes active."""

    @abstractmethod
    def tick(self, ctx: RobotContext) -> Status:
        """Called every control period while active."""

    def stop(self, ctx: RobotContext) -> None:
        """Called when the primitive is preempted (its chart state is left): drop the tasks it set.

        Held objects stay held: stopping a movement is not letting go.
        """

    def fail(self, ctx: RobotContext, reason: str) -> Status:
        self.failure = f"{self.name}: {reason}"
        ctx.say(f"FAILED {self.failure}")
        return Status.FAILED


@dataclass
class TaskGoal:
    """One task of a waypoint: drive `task` to `target` (dim,) within `tolerance`."""

    task: Task
    target: np.ndarray
    weight: float = 1.0
    tolerance: float = 0.005
    max_speed: float = 0.25
    max_acceleration: float = math.inf


class AttractorPrimitive(Primitive):
    """A sequence of waypoints, each a task set with its targets, reached one after the other.

    Moving on to the next waypoint drops the tasks of the last that it does not have.

    Subclasses compute the waypoints from memory in `plan`. A waypoint is reached when
    every goal in it has converged; if its attractors have settled but a task stays
    outside its tolerance for `stall_time` seconds, the target is reported unreachable
    (the robot then rests at the nearest pose it could reach); `timeout` bounds a
    waypoint's duration.
    """

    timeout: float = 8.0
    stall_time: float = 0.6

    def __init__(self) -> None:
        self.waypoints: list[list[TaskGoal]] = []
        self.index = 0
        self._since = 0.0
        self._stalled_since: float | None = None

    @abstractmethod
    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        """The waypoints, computed when the primitive starts."""

    def start(self, ctx: RobotContext) -> None:
        self.waypoints = self.plan(ctx)
        self.index = 0
        self._enter(ctx)

    def tick(self, ctx: RobotContext) -> Status:
        if self.index >= len(self.waypoints):
            return Status.DONE
        goals = self.waypoints[self.index]
        controller = ctx.controller
        if all(controller.converged(g.task.key) for g in goals):
            self.index += 1
            if self.index == len(self.waypoints):
                return self.finish(ctx)
            following = {g.task.key for g in self.waypoints[self.index]}
            controller.drop(*({g.task.key for g in goals} - following))
            self._enter(ctx)
            return Status.RUNNING
        if all(controller.active[g.task.key].attractor.settled(g.tolerance) for g in goals):
            self._stalled_since = ctx.time if self._stalled_since is None else self._stalled_since
            if ctx.time - self._stalled_since > self.stall_time:
                return self.fail(ctx, "unreachable: " + self._errors(controller, goals))
        if ctx.time - self._since > self.timeout:
            return self.fail(ctx, f"timed out after {self.timeout:.1f} s: " + self._errors(controller, goals))
        return Status.RUNNING

    def finish(self, ctx: RobotContext) -> Status:
        """Called when the last waypoint is reached; the default drops this primitive's tasks."""
        self.stop(ctx)
        return Status.DONE

    def stop(self, ctx: RobotContext) -> None:
        ctx.controller.drop(*{g.task.key for wp in self.waypoints for g in wp})

    def _enter(self, ctx: RobotContext) -> None:
        self._since = ctx.time
        self._stalled_since = None
        for goal in self.waypoints[self.index]:
            ctx.controller.pursue(
                goal.task,
                goal.target,
                weight=goal.weight,
                tolerance=goal.tolerance,
                max_speed=goal.max_speed,
                max_acceleration=goal.max_acceleration,
            )

    @staticmethod
    def _errors(controller: TaskController, goals: list[TaskGoal]) -> str:
        return ", ".join(f"{g.task.name} off by {controller.error(g.task.key):.3f}" for g in goals)


class Sequence(Primitive):
    """Runs primitives one after the other; fails as soon as one fails."""

    def __init__(self, name: str, steps: list[Primitive]) -> None:
        self.name = name
        self.steps = steps
        self.index = 0

    def start(self, ctx: RobotContext) -> None:
        self.index = 0
        self._start_current(ctx)

    def tick(self, ctx: RobotContext) -> Status:
        while self.index < len(self.steps):
            step = self.steps[self.index]
            status = step.tick(ctx)
            if status is Status.FAILED:
                self.failure = step.failure
                return Status.FAILED
            if status is Status.RUNNING:
                return Status.RUNNING
            ctx.say(f"done {step.name}")
            self.index += 1
            self._start_current(ctx)
        return Status.DONE

    def stop(self, ctx: RobotContext) -> None:
        if self.index < len(self.steps):
            self.steps[self.index].stop(ctx)

    def _start_current(self, ctx: RobotContext) -> None:
        if self.index < len(self.steps):
            ctx.say(f"start {self.steps[self.index].name}")
            self.steps[self.index].start(ctx)


class Parallel(Primitive):
    """Runs primitives side by side (e.g. both arms reaching); done when all are done."""

    def __init__(self, name: str, branches: list[Primitive]) -> None:
        self.name = name
        self.branches = branches
        self._done: set[int] = set()

    def start(self, ctx: RobotContext) -> None:
        self._done = set()
        for branch in self.branches:
            branch.start(ctx)

    def stop(self, ctx: RobotContext) -> None:
        for i, branch in enumerate(self.branches):
            if i not in self._done:
                branch.stop(ctx)

    def tick(self, ctx: RobotContext) -> Status:
        for i, branch in enumerate(self.branches):
            if i in self._done:
                continue
            status = branch.tick(ctx)
            if status is Status.FAILED:
                self.failure = branch.failure
                self._done.add(i)
                self.stop(ctx)  # the other branches' tasks go with the failure
                return Status.FAILED
            if status is Status.DONE:
                self._done.add(i)
        return Status.DONE if len(self._done) == len(self.branches) else Status.RUNNING
