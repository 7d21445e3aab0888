"""Movement optimisation on the kinematic rollout (Sect. 5.2): its gradient, R-Prop on each cost, the limits.

The robot on perfect servos has lifted red with its left hand; red is L1, green (on
the table) L2, and the movement is the synthetic stacking skill in `L1.bottom@L2.top`.
Two sets of attractor vectors are rolled out over 3 s: a stacking, which ends with
red's bottom on green's top (touching it: collision avoidance is not told to let
them; also run brisk, in 1.2 s), and a wild one that drives red through green and then 45 cm to the right,
beyond what the left arm reaches, so that the IK without clipping takes the joints
far outside their limits.

Planning ahead runs the one-handed sequence's steps before its skill (reach, grasp,
lift) on a second rig, in this process or in the planner's worker, and optimises from
the state they end in.
"""

from __future__ import annotations

from concurrent.futures import Future
from dataclasses import dataclass

import numpy as np
import pytest

from tutelage.control.attractor import Attractor
from tutelage.control.collision import CollisionAvoidance
from tutelage.control.movement_optimisation import TERMS, VIOLATIONS, CostWeights, MovementCost, optimise
from tutelage.control.rollout import AttractorRollout, attractor_response, interpolation_basis
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal
from tutelage.kinematics.limits import JointLimit
from tutelage.kinematics.tasks import Position
from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import pouring_demonstrations
from tutelage.sequencing.learned import OMEGA, LearnedMovement
from tutelage.memory.procedural import ProceduralMemory
from tutelage.sequencing.movement_planning import (
    PREDICTION_TOLERANCE,
    MovementOptimisation,
    MovementPlanner,
    Plan,
    PlannedAhead,
    PlanRequest,
    plan_ahead,
    plan_request,
)
from tutelage.sequencing.primitive import Status
from tutelage.sequencing.steps import scripted_primitive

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


def test_the_gradient_of_a_pour_in_position_and_angle_matches_finite_differences(make_rig):
    """The stacked task (bottle mouth over the glass, viewed angle): its attractor vectors are (K, 4)."""
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    skill = learn_skill(pouring_demonstrations(5, np.random.default_rng(0)), name="pouring", include_angle=True)
    movement = LearnedMovement(skill, optimisation=QUICK, touch=False)
    assert movement.prepare(rig.ctx)
    configuration = Configuration.mirroring(rig.pom.tree, rig.controller.q)
    cost, initial, _ = QUICK.problem(movement, configuration, CollisionAvoidance(rig.pom))
    assert initial.shape == (QUICK.attractors, 4)
    analytic = cost.evaluate(initial)[1].ravel()
    flat, h = initial.ravel(), 1e-5
    numeric = np.array([(cost.objective(flat + h * e)[0] - cost.objective(flat - h * e)[0]) / (2 * h)
                        for e in np.eye(len(flat))])
    assert np.linalg.norm(analytic - numeric) < 0.05 * np.linalg.norm(numeric)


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
    counts = [terms[VIOLATIONS] for terms in result.iterations]  # Fig. 15: > 0 before, none at the end
    assert len(counts) == 26 and counts[0] > 0 and result.after[VIOLATIONS] == 0
    record = result.as_dict()
    assert record["joint_limit_violations_before"] == counts[0] and record["joint_limit_violations_after"] == 0
    assert record["iterations"] == 25 and len(record["per_iteration"]) == 26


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


# -- planning ahead ----------------------------------------------------------------------


@dataclass
class Ahead:
    """The one-handed sequence's steps before its skill run on a rig, and the plan made for it beforehand."""

    rig: object
    request: PlanRequest
    plan: Plan
    movement: LearnedMovement
    status: Status


def planned_ahead(make_rig, skill, shift_red: float = 0.0) -> Ahead:
    """Plan from the rig before it reaches (with red `shift_red` m off in the request), then run the sequence's steps."""
    rig = make_rig()
    linked = {"L1": "red", "L2": "green"}
    rig.pom.bind(linked)
    steps = ProceduralMemory.shipped("stacking")["one_handed"].steps
    homes = {obj: rig.pom.pose(obj)[:3, 3].copy() for obj in linked.values()}
    table = float(rig.truth["green"][2, 3])
    request = plan_request(rig.pom, rig.controller.q, linked, steps, homes, table, skill, QUICK, rig.dt)
    if shift_red:
        request.poses["red"][:3, 3] += [0.0, shift_red, 0.0]
    plan = plan_ahead(request)
    for step in request.steps:
        assert rig.run(scripted_primitive(step, linked, homes, table), max_time=30.0) is Status.DONE
    ready: Future = Future()
    ready.set_result(plan)
    movement = LearnedMovement(skill, optimisation=PlannedAhead(ready, QUICK))
    return Ahead(rig, request, plan, movement, rig.run(movement, max_time=40.0))


QUICK = MovementOptimisation(iterations=6)


def test_planned_ahead_the_movement_starts_where_predicted_and_takes_the_plan(make_rig, stacking_skill):
    """On perfect servos the prediction is exact: the plan's vectors run as they are, without optimising again."""
    ahead = planned_ahead(make_rig, stacking_skill(SPACE))
    assert ahead.status is Status.DONE, ahead.movement.failure
    report = ahead.movement.optimisation.report
    assert report["reoptimised"] is False and report["predicted_start_off_m"] < 1e-6
    assert ahead.movement.optimised is ahead.plan.optimised
    assert any("planned ahead;" in line for line in ahead.rig.ctx.log)


def test_a_wrong_prediction_is_optimised_again_from_where_the_movement_starts(make_rig, stacking_skill):
    """The memory had red 5 cm off when the plan was asked for: the movement optimises again, and says so."""
    ahead = planned_ahead(make_rig, stacking_skill(SPACE), shift_red=0.05)
    assert ahead.status is Status.DONE, ahead.movement.failure
    report = ahead.movement.optimisation.report
    assert report["reoptimised"] is True and report["predicted_start_off_m"] > PREDICTION_TOLERANCE
    assert ahead.movement.optimised is not ahead.plan.optimised
    assert any("optimising again from where it is" in line for line in ahead.rig.ctx.log)


def test_the_worker_process_makes_the_same_plan(make_rig, stacking_skill):
    """The request crosses to a spawned worker and back; the plan there is the plan here (deterministic)."""
    rig = make_rig()
    linked = {"L1": "red", "L2": "green"}
    rig.pom.bind(linked)
    steps = ProceduralMemory.shipped("stacking")["one_handed"].steps
    homes = {obj: rig.pom.pose(obj)[:3, 3].copy() for obj in linked.values()}
    request = plan_request(rig.pom, rig.controller.q, linked, steps, homes, float(rig.truth["green"][2, 3]),
                           stacking_skill(SPACE), QUICK, rig.dt)
    planner = MovementPlanner()
    try:
        remote = planner.submit(request).future.result(timeout=120)
    finally:
        planner.close()
    local = plan_ahead(request)
    np.testing.assert_array_equal(remote.optimised.attractors, local.optimised.attractors)
    np.testing.assert_array_equal(remote.start, local.start)
