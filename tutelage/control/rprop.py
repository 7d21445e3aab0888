"""iRprop+: resilient backpropagation with weight backtracking (Igel & Hüsken 2003).

The optimiser of the paper's movement optimisation (Sect. 5.2). Each parameter has a
step size of its own that only the *sign* of its partial derivative steers: it grows
by `increase` while the sign stays, shrinks by `decrease` when the sign flips, and a
flip that came with a rise of the cost takes the last step of that parameter back.
The size of the gradient never enters, which is what makes R-Prop robust on costs
whose terms differ by orders of magnitude (imitation in spreads, joint limits,
collision distances, smoothness).

    g_i g_i' > 0:  D_i = min(D_i increase, max_step);  dx_i = -sign(g_i) D_i
    g_i g_i' < 0:  D_i = max(D_i decrease, min_step);  dx_i = -dx_i' if E > E', else 0;  g_i = 0
    otherwise:     dx_i = -sign(g_i) D_i

(Primes are the previous iteration's.) scipy has no R-Prop, and the loop is short.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

Objective = Callable[[np.ndarray], tuple[float, np.ndarray]]
"""x (n,) -> (cost, gradient (n,))."""


@dataclass(frozen=True)
class RpropResult:
    """What an R-Prop run found.

    Attributes:
        x: the parameters with the lowest cost seen, shape (n,).
        cost: their cost.
        history: the cost at every evaluation, in order (the first is the start's).
        evaluations: how many times the objective was evaluated.
    """

    x: np.ndarray
    cost: float
    history: tuple[float, ...]

    @property
    def evaluations(self) -> int:
        return len(self.history)


def irprop_plus(
    objective: Objective,
    x0: np.ndarray,
    initial_step: float | np.ndarray,
    iterations: int,
    min_step: float = 1e-6,
    max_step: float = 1.0,
    increase: float = 1.2,
    decrease: float = 0.5,
    on_iteration: Callable[[int, float], None] | None = None,
) -> RpropResult:
    """Minimise `objective` from x0, shape (n,), with `iterations` evaluations after the start's.

    Args:
        objective: returns the cost and its gradient at x.
        x0: the start, shape (n,).
        initial_step: D_i at the start, scalar or shape (n,), in the parameters' units.
        iterations: the number of steps.
        min_step, max_step: the bounds of every D_i.
        increase, decrease: eta+ > 1 and 0 < eta- < 1.
        on_iteration: called with the iteration (0 = the start) and its cost.
    """
    if not (increase > 1.0 and 0.0 < decrease < 1.0):
        raise ValueError(f"R-Prop needs increase > 1 and 0 < decrease < 1, got {increase} and {decrease}")
    x = np.array(x0, dtype=float)
    step_size = np.broadcast_to(np.asarray(initial_step, dtype=float), x.shape).copy()
    if np.any(step_size <= 0.0):
        raise ValueError(f"R-Prop's initial step must be positive, got {initial_step}")
    cost, grad = objective(x)
    best_x, best_cost, history = x.copy(), cost, [cost]
    previous_grad, previous_dx, previous_cost = np.zeros_like(x), np.zeros_like(x), np.inf
    if on_iteration is not None:
        on_iteration(0, cost)
    for iteration in range(1, iterations + 1):
        agree = grad * previous_grad
        step_size = np.where(agree > 0.0, np.minimum(step_size * increase, max_step), step_size)
        step_size = np.where(agree < 0.0, np.maximum(step_size * decrease, min_step), step_size)
        dx = -np.sign(grad) * step_size
        if cost > previous_cost:
            dx = np.where(agree < 0.0, -previous_dx, dx)
        else:
            dx = np.where(agree < 0.0, 0.0, dx)
        grad = np.where(agree < 0.0, 0.0, grad)
        x = x + dx
        previous_grad, previous_dx, previous_cost = grad, dx, cost
        cost, grad = objective(x)
        history.append(cost)
        if cost < best_cost:
            best_x, best_cost = x.copy(), cost
        if on_iteration is not None:
            on_iteration(iteration, cost)
    return RpropResult(best_x, best_cost, tuple(history))
