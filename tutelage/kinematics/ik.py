"""Null-space inverse kinematics on the augmented task Jacobian, eq. (13) of the paper.

    dq = J# de - (I - J# J) W^-1 sum_k alpha_k (dH_k/dq)^T,   J# = W^-1 J^T (J W^-1 J^T + lambda I)^-1

J stacks the Jacobians of all active tasks, de their errors (target - value), W is a
diagonal joint weighting, lambda a damping that keeps J# finite near singularities and
for unreachable targets. The H_k are the secondary costs among the solver's limits
(`tutelage.kinematics.limits`: the joint-limit cost, collision avoidance); the step is
then bounded by the others (joint speeds, joint limits), so that no limit is exceeded.
The solver evaluates the tasks on a `Configuration` of its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dposv

from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.limits import Limit, split
from tutelage.kinematics.tasks import Task, TaskKey


@dataclass
class Goal:
    """A task with the target value it should take this step.

    Attributes:
        task: the task descriptor.
        target: target coordinates, shape (task.dim,).
        weight: scales the task's rows (relative importance among tasks): one factor,
            or one per row, shape (task.dim,).
    """

    task: Task
    target: np.ndarray
    weight: float | np.ndarray = 1.0


@dataclass(frozen=True)
class StepReport:
    """What one IK step did.

    Attributes:
        q: the new configuration [rad], shape (nv,).
        errors: remaining |target - value| per goal before the step, by task key.
    """

    q: np.ndarray
    errors: dict[TaskKey, float]


class NullSpaceIK:
    """One resolved-rate step of eq. (13) for a set of goals.

    Args:
        dt: control period [s]; step bounds such as `VelocityLimit` use it.
        limits: the null-space costs and step bounds, e.g. `standard_limits(...)` plus
            collision avoidance; step bounds apply in their order.
        joint_weights: the diagonal of W, shape (nv,); larger weights move a joint less.
        damping: lambda of the damped pseudo-inverse.
    """

    def __init__(
        self,
        dt: float,
        limits: Sequence[Limit] = (),
        joint_weights: np.ndarray | None = None,
        damping: float = 1e-3,
    ) -> None:
        self.dt = dt
        self.limits = list(limits)
        self.costs, self.bounds = split(self.limits)
        self.w_inv = 1.0 if joint_weights is None else 1.0 / np.asarray(joint_weights, dtype=float)
        self.damping = damping

    def solve(self, configuration: Configuration, goals: list[Goal]) -> StepReport:
        """The next configuration from `configuration` (left unchanged) towards the goals.

        Uses J# de + (I - J# J) n = W^-1 J^T (J W^-1 J^T + lambda I)^-1 (de - J n) + n,
        with n the null-space step, so a single small symmetric solve does it all.
        """
        tree = configuration.tree
        q = configuration.q
        errors: dict[TaskKey, float] = {}
        rows, deltas = [], []
        for goal in goals:
            value, jacobian = goal.task.evaluate(tree)
            delta = goal.task.difference(goal.target, value)
            errors[goal.task.key] = math.sqrt(float(delta @ delta))
            weight = goal.weight
            if isinstance(weight, np.ndarray):
                jacobian, delta = weight[:, None] * jacobian, weight * delta
            elif weight != 1.0:
                jacobian, delta = weight * jacobian, weight * delta
            rows.append(jacobian)
            deltas.append(delta)
        grad = np.zeros(configuration.nv)
        for cost in self.costs:
            if cost.gain:
                grad += cost.gain * cost.gradient(configuration)
        null_step = -self.w_inv * grad
        if rows:
            jac = np.concatenate(rows)
            w_jt = (self.w_inv * jac).T
            gram = jac @ w_jt
            gram.flat[:: len(gram) + 1] += self.damping
            _, y, info = dposv(gram, np.concatenate(deltas) - jac @ null_step, lower=1, overwrite_a=1, overwrite_b=1)
            if info != 0:
                raise np.linalg.LinAlgError(f"damped task Gram matrix is not positive definite (LAPACK info {info})")
            dq = w_jt @ y + null_step
        else:
            dq = null_step
        for bound in self.bounds:
            dq = bound.bound(q, dq, self.dt)
        return StepReport(q + dq, errors)

    def step(self, configuration: Configuration, goals: list[Goal]) -> StepReport:
        """`solve`, then move `configuration` to the new q."""
        report = self.solve(configuration, goals)
        configuration.update(report.q)
        return report
