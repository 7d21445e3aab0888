"""The task controller: attractors on the active tasks, tracked by null-space IK.

It owns the robot's *commanded* configuration. Each control step advances every
attractor, stacks the tasks with their references into the IK of eq. (13), and returns
the joint targets for the robot's position servos.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tutelage.control.attractor import Attractor
from tutelage.kinematics.ik import Goal, NullSpaceIK, StepReport
from tutelage.kinematics.tasks import Task


@dataclass
class ActiveTask:
    """A task the controller pursues: its attractor, weight and convergence tolerance."""

    attractor: Attractor
    weight: float
    tolerance: float


class TaskController:
    """Moves the commanded configuration so that the active tasks follow their attractors.

    Args:
        ik: the solver (and through it the kinematic tree).
        q: the initial commanded configuration [rad], shape (nv,).
    """

    def __init__(self, ik: NullSpaceIK, q: np.ndarray) -> None:
        self.ik = ik
        self.tree = ik.tree
        self.q = np.array(q, dtype=float)
        self.active: dict[str, ActiveTask] = {}
        self.last: StepReport | None = None

    def pursue(
        self,
        task: Task,
        target: np.ndarray,
        weight: float = 1.0,
        tolerance: float = 0.005,
        omega: float = 4.0,
        max_speed: float = 0.25,
    ) -> None:
        """Drive `task` to `target`, shape (task.dim,); re-aims the attractor if already active."""
        target = np.asarray(target, dtype=float)
        if target.shape != (task.dim,):
            raise ValueError(f"task {task.name!r} has {task.dim} coordinates, target has shape {target.shape}")
        active = self.active.get(task.name)
        if active is not None and active.attractor.task is task:
            active.attractor.target = target
            active.attractor.omega, active.attractor.max_speed = omega, max_speed
            active.weight, active.tolerance = weight, tolerance
            return
        self.tree.update(self.q)
        attractor = Attractor(task, task.value(self.tree), target, omega, max_speed)
        self.active[task.name] = ActiveTask(attractor, weight, tolerance)

    def drop(self, *names: str) -> None:
        """Stop pursuing the named tasks (unknown names are ignored)."""
        for name in names:
            self.active.pop(name, None)

    def clear(self) -> None:
        """Stop pursuing every task; the robot then holds its commanded posture."""
        self.active.clear()

    def step(self) -> StepReport:
        """One control period: advance the attractors and solve the IK; returns the report."""
        dt = self.ik.dt
        goals = [Goal(a.attractor.task, a.attractor.step(dt), a.weight) for a in self.active.values()]
        self.last = self.ik.step(self.q, goals)
        self.q = self.last.q
        return self.last

    def error(self, name: str) -> float:
        """|target - value| of an active task at the commanded configuration."""
        active = self.active[name]
        self.tree.update(self.q)
        task = active.attractor.task
        return float(np.linalg.norm(task.difference(active.attractor.target, task.value(self.tree))))

    def converged(self, name: str) -> bool:
        """Whether an active task's attractor has settled and the task is within its tolerance."""
        active = self.active[name]
        return active.attractor.settled(active.tolerance) and self.error(name) < active.tolerance
