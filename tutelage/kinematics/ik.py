"""Null-space inverse kinematics on the augmented task Jacobian, eq. (13) of the paper.

    dq = J# de - alpha (I - J# J) W^-1 (dH/dq)^T,   J# = W^-1 J^T (J W^-1 J^T + lambda I)^-1

J stacks the Jacobians of all active tasks, de their errors (target - value), W is a
diagonal joint weighting, lambda a damping that keeps J# finite near singularities and
for unreachable targets. H is the secondary cost: a joint-limit penalty plus the
collision-avoidance cost of `CollisionAvoidance`. Afterwards the step is scaled down
uniformly to respect the joint speed limits and clipped to the joint limits, so that
limits are never exceeded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.linalg.lapack import dposv

from tutelage.kinematics.tasks import Task
from tutelage.kinematics.tree import KinematicTree


@dataclass
class Goal:
    """A task with the target value it should take this step.

    Attributes:
        task: the task descriptor.
        target: target coordinates, shape (task.dim,).
        weight: scales the task's rows (relative importance among tasks).
    """

    task: Task
    target: np.ndarray
    weight: float = 1.0


@dataclass(frozen=True)
class StepReport:
    """What one IK step did.

    Attributes:
        q: the new configuration [rad], shape (nv,).
        errors: remaining |target - value| per goal before the step, by task name.
        speed_scale: factor (<= 1) applied to respect the joint speed limits.
        closest: smallest distance [m] among the collision pairs near contact (inf if none).
    """

    q: np.ndarray
    errors: dict[str, float]
    speed_scale: float
    closest: float


class NullSpaceCost(Protocol):
    """A secondary cost H(q) whose gradient the IK follows in the task null space."""

    def gradient(self) -> tuple[np.ndarray, float]:
        """dH/dq at the tree's current configuration, shape (nv,), and the closest distance [m]."""


class JointLimitPenalty:
    """H = 1/2 sum ((q - q_b) / range)^2 for joints inside the border zone near a limit, else 0.

    The border zone is the outer `border` fraction of each joint's range, so the cost
    and its gradient vanish in the middle of the range.
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, border: float = 0.1) -> None:
        span = upper - lower
        self.lower_border = lower + border * span
        self.upper_border = upper - border * span
        self.span = span

    def gradient(self, q: np.ndarray) -> np.ndarray:
        """dH/dq, shape (nv,)."""
        below = np.minimum(q - self.lower_border, 0.0)
        above = np.maximum(q - self.upper_border, 0.0)
        return (below + above) / self.span**2


class NullSpaceIK:
    """One resolved-rate step of eq. (13) for a set of goals.

    Args:
        tree: the kinematic tree the tasks are evaluated on (updated in place).
        dt: control period [s]; with `max_speed` it bounds each step.
        max_speed: joint speed limit [rad/s], scalar or shape (nv,).
        joint_weights: the diagonal of W, shape (nv,); larger weights move a joint less.
        damping: lambda of the damped pseudo-inverse.
        joint_limit_gain, collision_gain: alpha of the joint-limit and collision terms.
        collision: the collision-avoidance cost, or None to ignore collisions.
    """

    def __init__(
        self,
        tree: KinematicTree,
        dt: float,
        max_speed: float | np.ndarray = 1.5,
        joint_weights: np.ndarray | None = None,
        damping: float = 1e-3,
        joint_limit_gain: float = 0.5,
        collision_gain: float = 0.2,
        collision: NullSpaceCost | None = None,
    ) -> None:
        nv = tree.robot.nv
        self.tree = tree
        self.dt = dt
        self.max_step = np.broadcast_to(np.asarray(max_speed, dtype=float) * dt, (nv,)).copy()
        self.w_inv = 1.0 / (np.ones(nv) if joint_weights is None else np.asarray(joint_weights, dtype=float))
        self.damping = damping
        self.joint_limit_gain = joint_limit_gain
        self.collision_gain = collision_gain
        self.collision = collision
        self.limits = JointLimitPenalty(tree.robot.lower, tree.robot.upper)
        self.lower, self.upper = tree.robot.lower, tree.robot.upper

    def step(self, q: np.ndarray, goals: list[Goal]) -> StepReport:
        """Evaluate the goals at `q`, shape (nv,), and return the next configuration.

        Uses J# de + (I - J# J) n = W^-1 J^T (J W^-1 J^T + lambda I)^-1 (de - J n) + n,
        with n the null-space step, so a single small symmetric solve does it all.
        """
        tree = self.tree
        tree.update(q)
        errors: dict[str, float] = {}
        rows, deltas = [], []
        for goal in goals:
            value, jacobian = goal.task.evaluate(tree)
            delta = goal.task.difference(goal.target, value)
            errors[goal.task.name] = math.sqrt(float(delta @ delta))
            if goal.weight != 1.0:
                jacobian, delta = goal.weight * jacobian, goal.weight * delta
            rows.append(jacobian)
            deltas.append(delta)
        grad = self.limits.gradient(q)
        grad *= self.joint_limit_gain
        closest = math.inf
        if self.collision is not None:
            collision_grad, closest = self.collision.gradient()
            grad += self.collision_gain * collision_grad
        null_step = -self.w_inv * grad
        if rows:
            jac = np.concatenate(rows)
            w_jt = self.w_inv[:, None] * jac.T
            gram = jac @ w_jt
            gram.flat[:: len(gram) + 1] += self.damping
            _, y, info = dposv(gram, np.concatenate(deltas) - jac @ null_step, lower=1, overwrite_a=1, overwrite_b=1)
            if info != 0:
                raise np.linalg.LinAlgError(f"damped task Gram matrix is not positive definite (LAPACK info {info})")
            dq = w_jt @ y + null_step
        else:
            dq = null_step
        ratio = float(np.max(np.abs(dq) / self.max_step))
        scale = 1.0 if ratio <= 1.0 else 1.0 / ratio
        q_next = np.minimum(np.maximum(q + scale * dq, self.lower), self.upper)
        return StepReport(q_next, errors, scale, closest)
