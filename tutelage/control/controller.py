"""The task controller: attractors on the active tasks, tracked by null-space IK.

It owns the robot's *commanded* configuration, a `Configuration` of its own, apart
from the Persistent Object Memory, which holds only what the sensors report. Before
every evaluation the configuration mirrors the memory's nodes (objects, feature
points, grasp targets, the tutor): what the robot knows of the world, with the robot
at its commanded joint angles. Each control step advances every attractor, stacks the
tasks with their references into the IK of eq. (13), and leaves the joint targets for
the robot's position servos in `q`.

Active tasks are keyed by their `TaskKey`: pursuing a task with the key of an active
one re-aims it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tutelage.control.attractor import Attractor
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal, NullSpaceIK, StepReport
from tutelage.kinematics.tasks import Task, TaskKey
from tutelage.kinematics.tree import KinematicTree


@dataclass
class ActiveTask:
    """A task the controller pursues: its attractor, weight and convergence tolerance."""

    attractor: Attractor
    weight: float | np.ndarray
    tolerance: float


class TaskController:
    """Moves the commanded configuration so that the active tasks follow their attractors.

    Args:
        ik: the solver.
        configuration: the commanded configuration the solver works on (owned by the
            controller from now on).
        memory: the tree whose nodes the configuration mirrors (the POM's), or None if
            the configuration's own nodes are all there is.
    """

    def __init__(self, ik: NullSpaceIK, configuration: Configuration, memory: KinematicTree | None = None) -> None:
        self.ik = ik
        self.configuration = configuration
        self.memory = memory
        self.active: dict[TaskKey, ActiveTask] = {}
        self.last: StepReport | None = None

    @property
    def q(self) -> np.ndarray:
        """The commanded joint angles [rad], shape (nv,), read-only."""
        return self.configuration.q

    @q.setter
    def q(self, q: np.ndarray) -> None:
        self.configuration.update(q)

    def pursue(
        self,
        task: Task,
        target: np.ndarray,
        weight: float | np.ndarray = 1.0,
        tolerance: float = 0.005,
        omega: float = 4.0,
        max_speed: float = 0.25,
        max_acceleration: float = math.inf,
    ) -> None:
        """Drive `task` to `target`, shape (task.dim,); re-aims the attractor if a task of its key is active.

        `weight` scales the task's rows in the IK: one factor or one per row, shape (task.dim,).
        """
        target = np.asarray(target, dtype=float)
        if target.shape != (task.dim,):
            raise ValueError(f"task {task.name!r} has {task.dim} coordinates, target has shape {target.shape}")
        active = self.active.get(task.key)
        if active is not None:
            active.attractor.target = target
            active.attractor.omega, active.attractor.max_speed = omega, max_speed
            active.attractor.max_acceleration = max_acceleration
            active.weight, active.tolerance = weight, tolerance
            return
        attractor = Attractor(task, task.value(self._tree()), target, omega, max_speed, max_acceleration)
        self.active[task.key] = ActiveTask(attractor, weight, tolerance)

    def hold(self, task: Task, weight: float = 1.0, tolerance: float = 0.005, max_speed: float = 0.25) -> None:
        """Keep `task` where the commanded configuration has it now."""
        self.pursue(task, task.value(self._tree()), weight=weight, tolerance=tolerance, max_speed=max_speed)

    def drop(self, *keys: TaskKey) -> None:
        """Stop pursuing the tasks of these keys (keys not active are ignored)."""
        for key in keys:
            self.active.pop(key, None)

    def clear(self) -> None:
        """Stop pursuing every task; the robot then holds its commanded posture."""
        self.active.clear()

    def names(self) -> list[str]:
        """The display names of the active tasks."""
        return [active.attractor.task.name for active in self.active.values()]

    def step(self) -> StepReport:
        """One control period: advance the attractors and solve the IK; returns the report."""
        self._tree()
        dt = self.ik.dt
        goals = [Goal(a.attractor.task, a.attractor.step(dt), a.weight) for a in self.active.values()]
        self.last = self.ik.step(self.configuration, goals)
        return self.last

    def error(self, key: TaskKey) -> float:
        """|target - value| of an active task at the commanded configuration."""
        active = self._active(key)
        task = active.attractor.task
        return float(np.linalg.norm(task.difference(active.attractor.target, task.value(self._tree()))))

    def converged(self, key: TaskKey) -> bool:
        """Whether an active task's attractor has settled and the task is within its tolerance."""
        active = self._active(key)
        return active.attractor.settled(active.tolerance) and self.error(key) < active.tolerance

    def _tree(self) -> KinematicTree:
        """The configuration's tree, with the memory's latest nodes."""
        if self.memory is not None:
            self.configuration.mirror(self.memory)
        return self.configuration.tree

    def _active(self, key: TaskKey) -> ActiveTask:
        try:
            return self.active[key]
        except KeyError:
            raise KeyError(f"no active task {key}; active: {self.names()}") from None
