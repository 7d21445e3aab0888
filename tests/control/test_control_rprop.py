"""iRprop+ on closed-form costs: sign-based steps reach minima that differ in scale by orders of magnitude."""

from __future__ import annotations

import numpy as np
import pytest

from tutelage.control.rprop import irprop_plus


def ill_scaled(x: np.ndarray) -> tuple[float, np.ndarray]:
    """sum c_i (x_i - 1)^2 with curvatures c_i from 1e-4 to 1e4: a fixed gradient step fails on it."""
    c = np.logspace(-4, 4, len(x))
    return float(np.sum(c * (x - 1.0) ** 2)), 2.0 * c * (x - 1.0)


def rosenbrock(x: np.ndarray) -> tuple[float, np.ndarray]:
    a, b = x
    cost = (1 - a) ** 2 + 100 * (b - a * a) ** 2
    return cost, np.array([-2 * (1 - a) - 400 * a * (b - a * a), 200 * (b - a * a)])


def test_it_finds_the_minimum_of_terms_eight_orders_of_magnitude_apart():
    result = irprop_plus(ill_scaled, np.zeros(9), initial_step=0.1, iterations=200)
    np.testing.assert_allclose(result.x, 1.0, atol=1e-4)


def test_it_follows_the_rosenbrock_valley_to_its_minimum():
    start = np.array([-1.2, 1.0])
    result = irprop_plus(rosenbrock, start, initial_step=0.05, iterations=2000, min_step=1e-9)
    assert rosenbrock(start)[0] > 24.0 and result.cost < 1e-3
    np.testing.assert_allclose(result.x, [1.0, 1.0], atol=0.03)


def test_it_returns_the_best_point_it_evaluated():
    result = irprop_plus(rosenbrock, np.array([-1.2, 1.0]), initial_step=0.5, iterations=30)
    assert result.cost == min(result.history) == rosenbrock(result.x)[0]
    assert result.evaluations == 31


def points_visited(x0: float, step: float, iterations: int) -> list[float]:
    """The points iRprop+ evaluates on x^2 from x0."""
    seen = []

    def cost(x: np.ndarray) -> tuple[float, np.ndarray]:
        seen.append(float(x[0]))
        return float(x[0] ** 2), 2.0 * x

    irprop_plus(cost, np.array([x0]), initial_step=step, iterations=iterations)
    return seen


def test_a_step_that_overshoots_and_raises_the_cost_is_taken_back():
    """0.3 -> -0.7: the sign flips and the cost rises (0.09 to 0.49), so that step is reverted (the '+' of iRprop+)."""
    assert points_visited(0.3, 1.0, 2) == pytest.approx([0.3, -0.7, 0.3])


def test_after_a_flip_that_lowered_the_cost_it_pauses_then_steps_at_half_the_size():
    """0.3 -> -0.2 lowers the cost: no step back, no step at the flip, then half the step (0.25) towards 0."""
    assert points_visited(0.3, 0.5, 3) == pytest.approx([0.3, -0.2, -0.2, 0.05])


@pytest.mark.parametrize("kwargs", [{"increase": 1.0}, {"decrease": 1.0}, {"decrease": 0.0}, {"initial_step": 0.0}])
def test_bad_settings_are_refused(kwargs):
    settings = {"initial_step": 0.1, "iterations": 3} | kwargs
    with pytest.raises(ValueError, match="R-Prop"):
        irprop_plus(ill_scaled, np.zeros(2), **settings)
