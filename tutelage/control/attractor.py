"""Linear attractor dynamics on task coordinates (paper Sect. 5.2).

Each active task gets a reference x_r that follows the critically damped linear system

    x_r'' = w^2 (x* - x_r) - 2 w x_r'

towards the task's target x*, with its speed bounded and, where asked, its acceleration
(a far target otherwise starts the reference at w^2 |x* - x_r|, 4 m/s^2 for 25 cm at
w = 4: enough to tip what stands loose on a carried object). The reference starts at the
task's current value with zero speed, so every movement starts and ends smoothly; the
IK tracks the reference. Errors and steps are the task's own (`Task.difference`,
`Task.integrate`), so an orientation's reference moves along the rotation group. A new target simply re-aims the same attractor, which is what
makes consecutive targets blend into one movement.
"""

from __future__ import annotations

import math

import numpy as np

from tutelage.kinematics.tasks import Task


class Attractor:
    """A critically damped attractor driving a task's reference towards its target.

    Args:
        task: the task whose coordinates it moves in (for its differences and steps).
        start: the reference's initial value, shape (task.dim,).
        target: x*, shape (task.dim,).
        omega: natural frequency w [1/s]; the reference settles in about 5 / w seconds.
        max_speed: bound on |x_r'| (Euclidean, in task units per second).
        max_acceleration: bound on |x_r''| (task units per second squared).
    """

    def __init__(
        self,
        task: Task,
        start: np.ndarray,
        target: np.ndarray,
        omega: float = 4.0,
        max_speed: float = 0.25,
        max_acceleration: float = math.inf,
    ) -> None:
        self.task = task
        self.reference = np.array(start, dtype=float)
        self.velocity = np.zeros(task.dim)
        self.target = np.array(target, dtype=float)
        self.omega = omega
        self.max_speed = max_speed
        self.max_acceleration = max_acceleration

    def step(self, dt: float) -> np.ndarray:
        """Advance the reference by `dt` [s] and return it, shape (dim,)."""
        error = self.task.difference(self.target, self.reference)
        acceleration = self.omega**2 * error - 2.0 * self.omega * self.velocity
        if self.max_acceleration < math.inf:  # the common case needs no norm, every control period
            size = np.linalg.norm(acceleration)
            if size > self.max_acceleration:
                acceleration *= self.max_acceleration / size
        self.velocity = self.velocity + dt * acceleration
        speed = np.linalg.norm(self.velocity)
        if speed > self.max_speed:
            self.velocity *= self.max_speed / speed
        self.reference = self.task.integrate(self.reference, dt * self.velocity)
        return self.reference

    def remaining(self) -> float:
        """|x* - x_r|: how far the reference still has to go."""
        return float(np.linalg.norm(self.task.difference(self.target, self.reference)))

    def settled(self, tolerance: float) -> bool:
        """Whether the reference has reached the target and come to rest."""
        return self.remaining() < tolerance and float(np.linalg.norm(self.velocity)) < 2.0 * self.omega * tolerance
