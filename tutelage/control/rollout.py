"""A kinematic rollout: a sequence of attractor vectors driving the null-space IK, and its gradient.

This is the movement that the optimisation of Sect. 5.2 shapes (after Toussaint et al.
2007). Its parameters are K attractor vectors A_k (K, d) of one task, at knot times
over the movement; between knots the attractor a(t) is interpolated linearly, after
the last it stays. The task's reference follows a(t) with the controller's critically
damped dynamics (`tutelage.control.attractor`, without its speed bound):

    v_{t+1} = v_t + dt (w^2 (a_t - r_t) - 2 w v_t),   r_{t+1} = r_t + dt v_{t+1},

which is affine in the A_k: r_{t+1} = r0 c_t + sum_k M_tk A_k. The IK of eq. (13)
tracks r_{t+1} while holding the other goals (keep the objects upright, ...) at fixed
targets, with the joint-limit cost in the null space and no hard clipping, so that a
movement outside the joint limits shows as one:

    q_{t+1} = q_t + J#_t (de_t - J_t n_t) + n_t,   n_t = -W^-1 alpha dH/dq(q_t).

The rollout works on the joint angles alone (perfect servos), with the objects where
the memory holds them and the held ones moving with their hands.

Its tangent-linear model, the derivative of q_{t+1} by q_t and by r_{t+1},

    A_t = (I - J#_t J_t)(I - W^-1 alpha d2H/dq2),   B_t = J#_t S_t,

with S_t the task's (weighted) rows, gives the gradient of any cost on the states by
one backward (adjoint) pass. It leaves out the derivative of J#_t itself, which
multiplies the step's remaining error de_t - J_t n_t: one control period's motion of
the reference, a few millimetres against the arm's lever of decimetres, so the
gradient is that of the rollout within about a percent (the tests compare it with
finite differences).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dposv

from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal
from tutelage.kinematics.limits import JointLimit
from tutelage.kinematics.tasks import Task


def interpolation_basis(knots: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Weights (len(times), K) of linear interpolation between K knot times (s), held past either end."""
    knots = np.asarray(knots, dtype=float)
    basis = np.zeros((len(times), len(knots)))
    for k in range(len(knots)):
        unit = np.zeros(len(knots))
        unit[k] = 1.0
        basis[:, k] = np.interp(times, knots, unit)
    return basis


def attractor_response(omega: float, dt: float, drive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """How the reference after each of T steps depends on its start and on K attractor vectors.

    Args:
        omega: w of the attractor [1/s].
        dt: the step [s].
        drive: (T, K) the attractor at step t as weights of the K attractor vectors.

    Returns:
        c (T,), the weight of the start r0, and M (T, K), those of the attractor
        vectors: r_{t+1} = c_t r0 + M_t A, starting at rest.
    """
    steps, knots = drive.shape
    # Coefficients of (r0, A_1..A_K) in the reference and its velocity.
    r = np.zeros(knots + 1)
    r[0] = 1.0
    v = np.zeros(knots + 1)
    out = np.empty((steps, knots + 1))
    for t in range(steps):
        a = np.concatenate([[0.0], drive[t]])
        v = v + dt * (omega**2 * (a - r) - 2.0 * omega * v)
        r = r + dt * v
        out[t] = r
    return out[:, 0], out[:, 1:]


@dataclass(frozen=True)
class Trajectory:
    """One rollout.

    Attributes:
        q: joint angles [rad] at steps 0..T, shape (T + 1, nv).
        x: the task's value at steps 0..T, shape (T + 1, d).
        jacobian: the task's Jacobian at steps 0..T, shape (T + 1, d, nv).
        reference: the reference r_1..r_T the IK tracked, shape (T, d).
        transition: A_t, shape (T, nv, nv); input: B_t, shape (T, nv, d).
    """

    q: np.ndarray
    x: np.ndarray
    jacobian: np.ndarray
    reference: np.ndarray
    transition: np.ndarray
    input: np.ndarray


class AttractorRollout:
    """The movement of `task` under K attractor vectors, rolled out kinematically on `configuration`.

    Args:
        configuration: where the rollout starts; its tree carries the objects (held ones
            hanging from the hands). It is moved by every `run`.
        task: the task the attractors drive, with plain differences (e.g. a `Position`).
        knots: (K,) times [s] of the attractor vectors.
        steps: T, the number of steps of the horizon.
        dt: the step [s].
        omega: w of the attractor dynamics [1/s], as the executing controller's.
        weights: the IK's row weights of the task at each step, shape (T, d).
        keep: goals held at their fixed targets throughout.
        joint_limit: the null-space joint-limit cost (its hard clipping is not applied).
        joint_weights: the diagonal of W, shape (nv,), or None for I.
        damping: lambda of the damped pseudo-inverse, as the IK's.
    """

    def __init__(
        self,
        configuration: Configuration,
        task: Task,
        knots: np.ndarray,
        steps: int,
        dt: float,
        omega: float,
        weights: np.ndarray,
        keep: Sequence[Goal] = (),
        joint_limit: JointLimit | None = None,
        joint_weights: np.ndarray | None = None,
        damping: float = 1e-3,
    ) -> None:
        self.configuration, self.task, self.keep = configuration, task, list(keep)
        self.keep_weights = [np.broadcast_to(np.asarray(g.weight, dtype=float), (g.task.dim,)) for g in self.keep]
        self.q0 = configuration.q.copy()
        self.x0 = task.value(configuration.tree)
        self.dt, self.steps = dt, steps
        self.times = dt * np.arange(steps)
        self.basis = interpolation_basis(knots, self.times)  # (T, K)
        self.start_weight, self.response = attractor_response(omega, dt, self.basis)
        self.weights = np.broadcast_to(np.asarray(weights, dtype=float), (steps, task.dim))
        self.joint_limit = joint_limit
        nv = configuration.nv
        self.w_inv = np.ones(nv) if joint_weights is None else 1.0 / np.asarray(joint_weights, dtype=float)
        self.damping = damping

    def references(self, attractors: np.ndarray) -> np.ndarray:
        """r_1..r_T, shape (T, d), for attractor vectors (K, d)."""
        return self.start_weight[:, None] * self.x0 + self.response @ attractors

    def run(self, attractors: np.ndarray, observe: Callable[[int, Configuration], None] | None = None) -> Trajectory:
        """Roll the movement out for attractor vectors (K, d).

        `observe(t, configuration)` is called at every state t = 1..T, with the
        configuration at q_t (for costs that measure on the tree, such as distances).
        """
        config, task, steps, nv = self.configuration, self.task, self.steps, self.configuration.nv
        reference = self.references(attractors)
        rows = task.dim + sum(goal.task.dim for goal in self.keep)
        q = np.empty((steps + 1, nv))
        x = np.empty((steps + 1, task.dim))
        jac_task = np.empty((steps + 1, task.dim, nv))
        transition = np.empty((steps, nv, nv))
        inputs = np.empty((steps, nv, task.dim))
        config.update(self.q0)
        q[0] = self.q0
        identity = np.eye(nv)
        jac = np.empty((rows, nv))
        delta = np.empty(rows)
        for t in range(steps + 1):
            x[t], jac_task[t] = task.evaluate(config.tree)
            if t > 0 and observe is not None:
                observe(t, config)
            if t == steps:
                break
            w = self.weights[t]
            jac[: task.dim] = w[:, None] * jac_task[t]
            delta[: task.dim] = w * task.difference(reference[t], x[t])
            row = task.dim
            for goal, goal_weight in zip(self.keep, self.keep_weights):
                value, jacobian = goal.task.evaluate(config.tree)
                end = row + goal.task.dim
                jac[row:end] = goal_weight[:, None] * jacobian
                delta[row:end] = goal_weight * goal.task.difference(goal.target, value)
                row = end
            if self.joint_limit is not None:
                null_step = -self.w_inv * self.joint_limit.gain * self.joint_limit.slope(q[t])
                curvature = self.w_inv * self.joint_limit.gain * self.joint_limit.curvature(q[t])
            else:
                null_step, curvature = np.zeros(nv), np.zeros(nv)
            w_jac = jac * self.w_inv
            gram = w_jac @ jac.T
            gram.flat[:: rows + 1] += self.damping
            _, solved, info = dposv(gram, w_jac, lower=1)
            if info != 0:
                raise np.linalg.LinAlgError(f"damped task Gram matrix is not positive definite (LAPACK info {info})")
            pinv = solved.T  # J# (nv, rows): the Gram matrix is symmetric
            projector = identity - pinv @ jac
            q[t + 1] = q[t] + pinv @ (delta - jac @ null_step) + null_step
            transition[t] = projector * (1.0 - curvature)[None, :]
            inputs[t] = pinv[:, : task.dim] * w[None, :]
            config.update(q[t + 1])
        return Trajectory(q, x, jac_task, reference, transition, inputs)

    def gradient(self, trajectory: Trajectory, by_q: np.ndarray) -> np.ndarray:
        """dC/dA, shape (K, d), of a cost C whose derivative by each state q_t is `by_q` (T + 1, nv).

        (Row 0, the start, is fixed and does not count.) One adjoint pass:
        lambda_T = g_T, lambda_t = g_t + A_t^T lambda_{t+1}, dC/dr_{t+1} = B_t^T lambda_{t+1}.
        """
        adjoint = by_q[-1].copy()
        by_reference = np.empty((self.steps, self.task.dim))
        for t in range(self.steps - 1, -1, -1):
            by_reference[t] = trajectory.input[t].T @ adjoint
            adjoint = by_q[t] + trajectory.transition[t].T @ adjoint
        return self.response.T @ by_reference
