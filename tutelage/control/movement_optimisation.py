"""Movement optimisation (paper Sect. 5.2, eq. 10): attractor vectors shaped by R-Prop.

A learned movement is executed as a sequence of K attractor vectors of its task (see
`tutelage.control.rollout`). Before the robot moves, the vectors are optimised by
iRprop+ (`tutelage.control.rprop`) against a weighted sum of costs on the kinematic
rollout, each a mean over the T steps of the horizon:

- imitation, eq. (10): (x_t - mu_t)^T W_t (x_t - mu_t), with mu_t and Sigma_t the GMR
  of the learned skill at step t and W_t = Sigma_t^-1, so that the phases in which the
  demonstrations agreed are followed tightly and the others give way to the rest;
- joint limits: the IK's joint-limit cost H(q_t) (`JointLimit`), quadratic in how far
  a joint is into the border zone of its range, and beyond;
- collisions: the avoidance cost of `CollisionAvoidance` (coal distances between the
  robot, the objects it holds, the table and the other objects), zero beyond its
  activation distance;
- smoothness: |q_{t+1} - q_t|^2 / dt^2, the joints' speed;
- joint speeds: sum_j max(0, |q'_j| - s v_j)^2, the speed a joint would need beyond the
  share s (`SPEED_SHARE`) of its limit v_j, which the executing IK would cut off.

Beside the terms, each evaluation counts the joint-limit violations of Fig. 15: the
rollout's steps times joints outside their range (`VIOLATIONS`), which the executing IK
would clip.

The gradient comes from one adjoint pass through the rollout; R-Prop needs only its
signs, so terms of very different sizes do not stall it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.rollout import AttractorRollout, Trajectory
from tutelage.control.rprop import irprop_plus
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.limits import JointLimit

TERMS = ("imitation", "joint_limits", "collision", "smoothness", "joint_speeds")
VIOLATIONS = "joint_limit_violations"
"""The count beside the terms: rollout steps x joints outside their range (not a cost, unweighted)."""
SPEED_SHARE = 0.7
"""The share of a joint's speed limit beyond which the joint-speed term grows."""


@dataclass(frozen=True)
class CostWeights:
    """The weights of the terms of the movement's cost (each term a mean over the horizon).

    Their scales: imitation in squared spreads (1 = one standard deviation off
    throughout); joint limits in squared range fractions (0.005 = one joint 10 % of
    its range into its border zone); collision in metres (0.025 = touching, for a 5 cm
    activation distance); smoothness and joint speeds in (rad/s)^2.
    """

    imitation: float = 1.0
    joint_limits: float = 2000.0
    collision: float = 400.0
    smoothness: float = 0.05
    joint_speeds: float = 2000.0

    def of(self, term: str) -> float:
        return float(getattr(self, term))


@dataclass(frozen=True)
class OptimisedMovement:
    """The result of an optimisation: the attractor vectors and what they cost.

    Attributes:
        knots: (K,) times [s] of the attractor vectors, from the movement's start.
        attractors: (K, d) the optimised vectors in the task's coordinates.
        before, after: the cost terms (unweighted, by name in `TERMS`) of the initial and
            the optimised vectors, "total" (weighted) and `VIOLATIONS`.
        history: the total cost at every evaluation.
        seconds: wall-clock time of the optimisation.
        iterations: the terms, total and `VIOLATIONS` at every iteration (0 = the start), for Fig. 15.
        dt: [s] the rollout's step, in which `VIOLATIONS` are counted.
    """

    knots: np.ndarray
    attractors: np.ndarray
    before: dict[str, float]
    after: dict[str, float]
    history: tuple[float, ...] = field(repr=False)
    seconds: float
    iterations: tuple[dict[str, float], ...] = field(default=(), repr=False)
    dt: float = 0.0

    def as_dict(self) -> dict[str, object]:
        """The JSON-ready record of the optimisation: iterations, costs per iteration, violations before and after."""
        return {
            "iterations": len(self.iterations) - 1,
            "seconds": round(self.seconds, 3),
            "rollout_dt_s": self.dt,
            "joint_limit_violations_before": int(self.before[VIOLATIONS]),
            "joint_limit_violations_after": int(self.after[VIOLATIONS]),
            "per_iteration": [{name: round(value, 6) for name, value in terms.items()} for terms in self.iterations],
        }


class MovementCost:
    """The weighted cost of attractor vectors and its gradient, through a rollout.

    Args:
        rollout: the movement under the attractor vectors.
        means: mu_t, the GMR mean at each of the rollout's states 1..T, shape (T, d).
        covariances: Sigma_t at the same states, shape (T, d, d).
        joint_limit: the joint-limit cost (its border and range).
        collision: collision avoidance on the scene, or None for no collision term.
        max_speed: the joints' speed limits [rad/s], scalar or shape (nv,).
        weights: the terms' weights.
    """

    def __init__(
        self,
        rollout: AttractorRollout,
        means: np.ndarray,
        covariances: np.ndarray,
        joint_limit: JointLimit,
        collision: CollisionAvoidance | None,
        max_speed: float | np.ndarray,
        weights: CostWeights = CostWeights(),
    ) -> None:
        steps = rollout.steps
        if means.shape != (steps, rollout.task.dim) or covariances.shape != (steps, rollout.task.dim, rollout.task.dim):
            raise ValueError(f"the imitation cost needs means ({steps}, d) and covariances ({steps}, d, d) "
                             f"for the rollout's {steps} steps, got {means.shape} and {covariances.shape}")
        self.rollout, self.means, self.joint_limit, self.collision, self.weights = (
            rollout, means, joint_limit, collision, weights)
        self.precisions = np.linalg.inv(covariances)
        self.evaluated: dict[bytes, dict[str, float]] = {}
        """The terms of every point `objective` was asked for, by the bytes of the flattened vectors."""
        self.trace: list[dict[str, float]] = []
        """The terms of every evaluation of `objective`, in order (R-Prop: one per iteration)."""
        self.speed_bound = SPEED_SHARE * np.asarray(max_speed, dtype=float)

    def evaluate(self, attractors: np.ndarray) -> tuple[dict[str, float], np.ndarray, Trajectory]:
        """The terms (unweighted, and "total"), dC/dA (K, d) of the total, and the rollout."""
        rollout, steps, weights = self.rollout, self.rollout.steps, self.weights
        nv = rollout.configuration.nv
        by_q = np.zeros((steps + 1, nv))
        collision_values = np.zeros(steps + 1)

        def observe(t: int, configuration: Configuration) -> None:
            if self.collision is not None and weights.collision:
                collision_values[t], grad = self.collision.value_and_gradient(configuration)
                by_q[t] += weights.collision / steps * grad

        trajectory = rollout.run(attractors, observe)
        q, x = trajectory.q[1:], trajectory.x[1:]
        error = x - self.means
        weighted_error = np.einsum("tij,tj->ti", self.precisions, error)
        terms = {
            "imitation": float(np.einsum("ti,ti->", error, weighted_error)) / steps,
            "joint_limits": self.joint_limit.value(q) / steps,
            "collision": float(collision_values.sum()) / steps,
        }
        by_q[1:] += weights.imitation * 2.0 / steps * np.einsum("ti,tin->tn", weighted_error, trajectory.jacobian[1:])
        by_q[1:] += weights.joint_limits / steps * self.joint_limit.slope(q)
        speed = np.diff(trajectory.q, axis=0) / rollout.dt  # (T, nv), speed[t] = (q_{t+1} - q_t) / dt
        excess = np.sign(speed) * np.maximum(np.abs(speed) - self.speed_bound, 0.0)
        terms["smoothness"] = float(np.sum(speed**2)) / steps
        terms["joint_speeds"] = float(np.sum(excess**2)) / steps
        by_speed = 2.0 / steps * (weights.smoothness * speed + weights.joint_speeds * excess) / rollout.dt
        by_q[1:] += by_speed
        by_q[:-1] -= by_speed
        terms["total"] = sum(weights.of(term) * terms[term] for term in TERMS)
        terms[VIOLATIONS] = float(self.joint_limit.violations(q))
        return terms, rollout.gradient(trajectory, by_q), trajectory

    def objective(self, flat: np.ndarray) -> tuple[float, np.ndarray]:
        """The total and its gradient for the attractor vectors flattened, shape (K * d,)."""
        attractors = flat.reshape(-1, self.rollout.task.dim)
        terms, grad, _ = self.evaluate(attractors)
        self.evaluated[flat.tobytes()] = terms
        self.trace.append(terms)
        return terms["total"], grad.ravel()


def optimise(
    cost: MovementCost,
    initial: np.ndarray,
    knots: np.ndarray,
    iterations: int = 40,
    initial_step: float = 0.01,
    max_step: float = 0.05,
    on_iteration: Callable[[int, float], None] | None = None,
) -> OptimisedMovement:
    """R-Prop on the attractor vectors from `initial` (K, d) at `knots` (K,) [s].

    Steps are in the task's units (metres for a position): `initial_step` at first,
    at most `max_step`, per vector coordinate.
    """
    began = time.perf_counter()
    start = np.array(initial, dtype=float).ravel()
    cost.evaluated.clear()
    cost.trace.clear()
    result = irprop_plus(cost.objective, start, initial_step, iterations,
                         min_step=1e-5, max_step=max_step, on_iteration=on_iteration)
    # R-Prop evaluated both the start and the best point: their terms need no rollout again.
    before, after = cost.evaluated[start.tobytes()], cost.evaluated[result.x.tobytes()]
    return OptimisedMovement(np.asarray(knots, dtype=float), result.x.reshape(initial.shape), before, after,
                             result.history, time.perf_counter() - began, tuple(cost.trace), cost.rollout.dt)
