"""Limits the IK of eq. (13) respects, each a small object the solver takes.

Two kinds, by what they act on:

- a `NullSpaceCost` H(q): the solver follows -gain W^-1 (dH/dq)^T in the null space of
  the tasks (the paper's way, eq. 13), so it shapes the motion without disturbing the
  tasks. Collision avoidance (`tutelage.control.collision.CollisionAvoidance`) is one.
- a `StepBound`: bounds the step dq after the solve, so that a limit is never exceeded.

`JointLimit` is both: the paper's joint-limit gradient and hard clipping at the limits.
`VelocityLimit` scales the whole step down uniformly (keeping its direction) to respect
the joint speed limits.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.tree import RobotKinematics


@runtime_checkable
class NullSpaceCost(Protocol):
    """A secondary cost H(q) whose gradient the IK follows in the task null space.

    Attributes:
        gain: alpha of eq. (13), the weight of this cost's gradient.
    """

    gain: float

    def gradient(self, configuration: Configuration) -> np.ndarray:
        """dH/dq at the configuration, shape (nv,)."""


@runtime_checkable
class StepBound(Protocol):
    """A hard limit on the IK step."""

    def bound(self, q: np.ndarray, dq: np.ndarray, dt: float) -> np.ndarray:
        """The step, shape (nv,), from q (nv,) made to respect the limit; `dt` [s] is the control period."""


Limit = NullSpaceCost | StepBound


class JointLimit:
    """Joint position limits: a null-space cost near them and clipping at them.

    H = 1/2 sum ((q - q_b) / range)^2 over the joints inside the border zone, the outer
    `border` fraction of each joint's range (q_b is the zone's inner edge); it and its
    gradient vanish in the middle of the range. The step is clipped so that q + dq stays
    in [lower, upper].

    Args:
        lower, upper: the joint limits [rad], shape (nv,) each.
        border: fraction of each range, at either end, where the cost acts.
        gain: alpha of the cost in eq. (13).
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, border: float = 0.1, gain: float = 0.5) -> None:
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        if self.lower.shape != self.upper.shape or np.any(self.upper < self.lower):
            raise ValueError(f"joint limits need lower <= upper of one shape, got {self.lower} and {self.upper}")
        span = self.upper - self.lower
        self.lower_border = self.lower + border * span
        self.upper_border = self.upper - border * span
        self.span = np.where(span > 0.0, span, 1.0)
        self.gain = gain

    @classmethod
    def of(cls, robot: RobotKinematics, border: float = 0.1, gain: float = 0.5) -> JointLimit:
        """The limits of the robot's model file."""
        return cls(robot.lower, robot.upper, border, gain)

    def gradient(self, configuration: Configuration) -> np.ndarray:
        """dH/dq, shape (nv,), at the configuration."""
        return self.slope(configuration.q)

    def value(self, q: np.ndarray) -> float:
        """H at joint angles q, shape (nv,); summed over every row for q of shape (T, nv)."""
        return 0.5 * float(np.sum((self._past_border(q) / self.span) ** 2))

    def slope(self, q: np.ndarray) -> np.ndarray:
        """dH/dq at joint angles q, shape (nv,) or (T, nv) (row by row)."""
        return self._past_border(q) / self.span**2

    def violations(self, q: np.ndarray) -> int:
        """How many joint angles of q, shape (nv,) or (T, nv), are outside [lower, upper] (Fig. 15's count)."""
        return int(np.count_nonzero((q < self.lower) | (q > self.upper)))

    def curvature(self, q: np.ndarray) -> np.ndarray:
        """The diagonal of d2H/dq2 at joint angles q, shape (nv,) (H has no cross terms)."""
        inside = (q > self.lower_border) & (q < self.upper_border)
        return np.where(inside, 0.0, 1.0 / self.span**2)

    def _past_border(self, q: np.ndarray) -> np.ndarray:
        """How far each joint is into its border zone [rad], signed (negative at the lower end), shape (nv,)."""
        return np.minimum(q - self.lower_border, 0.0) + np.maximum(q - self.upper_border, 0.0)

    def bound(self, q: np.ndarray, dq: np.ndarray, dt: float) -> np.ndarray:
        """dq clipped so that q + dq lies within the limits."""
        return np.minimum(np.maximum(q + dq, self.lower), self.upper) - q


class VelocityLimit:
    """Joint speed limits: the step is scaled down uniformly so that |dq_i| <= max_speed_i dt.

    Args:
        max_speed: the limit [rad/s], scalar or shape (nv,).
    """

    def __init__(self, max_speed: float | np.ndarray) -> None:
        self.max_speed = np.asarray(max_speed, dtype=float)
        if np.any(self.max_speed <= 0.0):
            raise ValueError(f"joint speed limits must be positive, got {max_speed}")
        self._inverse_step: tuple[float, np.ndarray] | None = None

    def bound(self, q: np.ndarray, dq: np.ndarray, dt: float) -> np.ndarray:
        """dq, scaled by the largest factor <= 1 that keeps every joint within its speed."""
        if self._inverse_step is None or self._inverse_step[0] != dt:
            self._inverse_step = (dt, 1.0 / (self.max_speed * dt))
        ratio = float((np.abs(dq) * self._inverse_step[1]).max())
        return dq if ratio <= 1.0 else dq / ratio


def standard_limits(robot: RobotKinematics, max_speed: float | np.ndarray, gain: float = 0.5) -> list[Limit]:
    """Speed limits and the joint limits of the robot's model file (with the null-space cost of `gain`)."""
    return [VelocityLimit(max_speed), JointLimit.of(robot, gain=gain)]


def split(limits: Sequence[Limit]) -> tuple[list[NullSpaceCost], list[StepBound]]:
    """The limits that are null-space costs and those that bound the step, in their order.

    Raises:
        TypeError: for an object that is neither.
    """
    costs, bounds = [], []
    for limit in limits:
        is_cost, is_bound = isinstance(limit, NullSpaceCost), isinstance(limit, StepBound)
        if not (is_cost or is_bound):
            raise TypeError(f"{type(limit).__name__} is no IK limit: it needs gradient() and gain, or bound()")
        if is_cost:
            costs.append(limit)
        if is_bound:
            bounds.append(limit)
    return costs, bounds
