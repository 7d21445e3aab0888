"""Movement optimisation on the kinematic rollout (Sect. 5.2): its gradient, R-Prop on each cost, the limits.

The robot on perfect servos has lifted red with its left hand; red is L1, green (on
the table) L2, and the movement is the synthetic stacking skill in `L1.bottom@L2.top`.
Two sets of attractor vectors are rolled out over 3 s: a stacking, which ends with
red's bottom on green's top (touching it: collision avoidance is not told to let
them; also run brisk, in 1.2 s), and a wild one that drives red through green and then 45 cm to the right,
beyond what the left arm reaches, so that the IK without clipping takes the joints
far outside their limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from tutelage.control.attractor import Attractor
from tutelage.control.collision import CollisionAvoidance
from tutelage.control.movement_optimisation import TERMS, CostWeights, MovementCost, optimise
from tutelage.control.rollout import AttractorRollout, attractor_response, interpolation_basis
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal
from tutelage.kinematics.limits import JointLimit
from tutelage.kinematics.tasks import Position
from tutelage.sequencing.learned import OMEGA, LearnedMovement
from tutelage.sequencing.movement_planning import MovementOptimisation
from tutelage.sequencing.primitive import Status

SPACE = "L1.bottom@L2.top"
DT, STEPS = 0.02, 150
KNOTS = np.array([0.0, 1.0, 2.0, 3.0])
BRISK = KNOTS * 0.4
"""The stacking in 1.2 s, fast enough for the joint-speed term."""
GRADIENT_TOLERANCE = {"imitation": 0.02, "joint_limits": 0.15, "collision": 0.05, "smoothness": 0.05, "joint_speeds": 0.05}
"""Relative error of each term's gradient. The joint-limit term's is the loosest: its null-space step's
projector changes with q too, which the tangent-linear model leaves out with dJ#/dq."""


@dataclass
class Problem:
    """The lifted red as L1, green as L2, and the movement prepared from there."""

    rig: object
    movement: LearnedMovement
    x0: np.ndarray  # (3,) where the movement starts, red.bottom in green.top

    def cost(self, weights: CostWeights = CostWeights(), knots: np.ndarray = KNOTS) -> MovementCost:
        configuration = Configuration.mirroring(self.rig.pom.tree, self.rig.controller.q)
        joint_limit = JointLimit.of(configuration.tree.robot)
        keep = [Goal(task, value, weight) for task, value, weight in self.movement.keep]
        rollout = AttractorRollout(configuration, self.movement.task, knots, STEPS, DT, OMEGA, np.ones(3), keep,
                                   joint_limit)
        skill = self.movement.skill
        series = skill.reproduce(np.linspace(0.0, skill.duration, STEPS))
        return MovementCost(rollout, series.means, series.covariances, joint_limit, CollisionAvoidance(self.rig.pom),
                            self.rig.description.max_joint_speed, weights)

    def stacking(self) -> np.ndarray:
        end = self.movement.skill.reproduce().means[-1]
        return np.array([self.x0, [0.0, 0.0, 0.08], end, end])

    def wild(self) -> np.ndarray:
        return np.array([self.x0, [0.0, 0.0, -0.03], [0.0, -0.45, 0.0], [0.0, -0.45, 0.0]])


@pytest.fixture(scope="module")
def problem(make_rig, stacking_skill) -> Problem:
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    movement = LearnedMovement(stacking_skill(SPACE), optimisation=MovementOptimisation())
    assert movement.prepare(rig.ctx)
    return Problem(rig, movement, movement.task.value(rig.pom.tree))


def only(term: str) -> CostWeights:
    """The default weight of `term`, the others 0."""
    return CostWeights(**{t: (CostWeights().of(t) if t == term else 0.0) for t in TERMS})


def past_limits(cost: MovementCost, attractors: np.ndarray) -> float:
    """[rad] the farthest any joint goes beyond its limits in the rollout (negative: inside)."""
    q = cost.evaluate(attractors)[2].q
    limit = cost.joint_limit
    return float(np.max(np.maximum(q - limit.upper, limit.lower - q)))


def test_the_attractor_response_is_the_controllers_attractor():
    """r_{t+1} = c_t r0 + M_t A reproduces `Attractor.step` period by period (its speed bound out of reach)."""
    rng = np.random.default_rng(0)
    attractors, start = rng.normal(size=(4, 3)) * 0.1, rng.normal(size=3) * 0.1
    basis = interpolation_basis(KNOTS, DT * np.arange(STEPS))
    start_weight, response = attractor_response(OMEGA, DT, basis)
    attractor = Attractor(Position("x"), start, attractors[0], omega=OMEGA, max_speed=1e9)
    for t in range(STEPS):
        attractor.target = basis[t] @ attractors
        np.testing.assert_allclose(attractor.step(DT), start_weight[t] * start + response[t] @ attractors, atol=1e-12)


def test_every_term_is_active_in_the_wild_movement(problem):
    terms = problem.cost().evaluate(problem.wild())[0]
    assert all(terms[term] > 0.0 for term in TERMS), terms


@pytest.mark.parametrize("term", TERMS)
def test_the_gradient_of_each_term_matches_finite_differences(problem, term):
    """The adjoint gradient against central differences of whole rollouts, on the brisk stacking."""
    cost = problem.cost(only(term), knots=BRISK)
    attractors = problem.stacking()
    analytic = cost.evaluate(attractors)[1].ravel()
    flat, h = attractors.ravel(), 1e-5
    numeric = np.array([(cost.objective(flat + h * e)[0] - cost.objective(flat - h * e)[0]) / (2 * h)
                        for e in np.eye(len(flat))])
    assert np.linalg.norm(numeric) > 0.0, f"{term} is not active"
    assert np.linalg.norm(analytic - numeric) < GRADIENT_TOLERANCE[term] * np.linalg.norm(numeric)


@pytest.mark.parametrize("term", TERMS)
def test_rprop_lowers_each_term_on_its_own(problem, term):
    cost = problem.cost(only(term))
    result = optimise(cost, problem.wild(), KNOTS, iterations=25)
    assert result.after[term] < 0.5 * result.before[term], (result.before, result.after)
    assert result.after["total"] == min(result.history)


def test_a_movement_far_outside_the_joint_limits_ends_inside_them(problem):
    cost = problem.cost()
    assert past_limits(cost, problem.wild()) > 1.0
    result = optimise(cost, problem.wild(), KNOTS, iterations=25)
    assert past_limits(cost, result.attractors) <= 0.0
    assert result.after["total"] < 0.01 * result.before["total"]


def test_the_optimised_learned_movement_stacks(make_rig, stacking_skill):
    """Executed by the controller on perfect servos, the optimised vectors bring red's bottom onto green's top."""
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    movement = LearnedMovement(stacking_skill(SPACE), optimisation=MovementOptimisation(iterations=8))
    q = []
    assert rig.run(movement, max_time=40.0, each=lambda: q.append(rig.controller.q.copy())) is Status.DONE
    after = movement.optimised.after
    assert after["total"] < movement.optimised.before["total"]
    assert any("optimised 8 attractors" in line for line in rig.ctx.log)
    end = movement.skill.reproduce().means[-1]
    assert np.linalg.norm(movement.task.value(rig.controller.configuration.tree) - end) < movement.tolerance
    speeds = np.abs(np.diff(np.array(q), axis=0)) / rig.dt
    assert speeds.max() < rig.description.max_joint_speed, "the joint-speed term kept it below the IK's bound"
