"""The learned movement primitive without physics: the real controller, IK and kinematic tree, perfect servos.

A skill is learned from synthetic stacking demonstrations in a forced task space: the
paper's `L1.bottom@L2.top` or its mirror `L2.top@L1.bottom`, the two that selection
returns. The robot's memory is a Persistent Object Memory of the built-in humanoid
with two cylinders observed on the table, on perfect servos (a `KinematicRobot`); the
left hand reaches, grasps and lifts one of them with the scripted primitives, as the
one-handed sequence does before its skill slot. The roles L1 and L2 are bound on the memory, never named in the
primitive.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pytest

from tutelage.control.collision import CollisionAvoidance
from tutelage.learning.skill import LearnedSkill
from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import pouring_demonstrations
from tutelage.learning.task_space_pool import CAMERA_AXIS
from tutelage.memory.pom import feature_frame
from tutelage.sequencing.learned import ALIGNED, APART, RIM_CLEARANCE, LearnedMovement
from tutelage.sequencing.movement_planning import MovementOptimisation
from tutelage.sequencing.kinematic import KinematicRobot
from tutelage.sequencing.primitive import Sequence, Status
from tutelage.sequencing.scripted import Grasp, Lift, ReachPreGrasp

SPACES = ["L1.bottom@L2.top", "L2.top@L1.bottom"]


@pytest.fixture(scope="module", params=SPACES)
def skill(request, stacking_skill) -> LearnedSkill:
    return stacking_skill(request.param)


@dataclass
class Stacking:
    """A learned movement run to its end on `linked` objects, and what was seen on the way."""

    rig: KinematicRobot
    movement: LearnedMovement
    status: Status
    linked: dict[str, str]
    start: np.ndarray  # (3,) the skill space's value when the movement started
    tracking: np.ndarray  # (N, 2) movement time [s] and |value - target_at(time)| [m], each control period

    def value(self) -> np.ndarray:
        """(3,) the skill space's value (point feature in the frame feature) at the commanded configuration."""
        space = self.movement.space
        point = feature_frame(self.linked[space.point_object], space.point_feature)
        frame = feature_frame(self.linked[space.frame_object], space.frame_feature)
        return self.rig.relative(point, frame)


def stack(rig: KinematicRobot, skill: LearnedSkill, held: str, base: str) -> Stacking:
    """`held` picked up with the left hand and bound as L1, `base` on the table as L2, the skill run to its end."""
    rig.pick_up(held)
    rig.pom.bind({"L1": held, "L2": base})
    movement = LearnedMovement(skill)
    run = Stacking(rig, movement, Status.RUNNING, {"L1": held, "L2": base}, np.zeros(3), np.zeros((0, 2)))
    run.start = run.value()
    began, tracking = rig.ctx.time, []

    def track() -> None:
        t = rig.ctx.time - began
        tracking.append((t, np.linalg.norm(run.value() - movement.target_at(t)[0])))

    run.status = rig.run(movement, max_time=30.0, each=track)
    run.tracking = np.array(tracking)
    return run


@pytest.fixture(scope="module")
def red_on_green(make_rig, skill) -> Stacking:
    return stack(make_rig(), skill, held="red", base="green")


@pytest.fixture(scope="module")
def green_on_red(make_rig, skill) -> Stacking:
    """The same skill with the roles bound the other way round: green in the hand is L1, red on the table L2."""
    return stack(make_rig(), skill, held="green", base="red")


def test_the_learned_movement_reaches_done(red_on_green):
    assert red_on_green.status is Status.DONE, red_on_green.movement.failure


def test_it_ends_within_its_tolerance_of_the_gmr_means_end(red_on_green, skill):
    """The skill space's value (L1's bottom and L2's top, either way round) at the end is mu(T)."""
    end = skill.reproduce().means[-1]
    assert np.linalg.norm(red_on_green.value() - end) < red_on_green.movement.tolerance


def test_it_drops_its_tasks_when_done(red_on_green):
    assert red_on_green.rig.controller.active == {}


def test_the_target_starts_where_the_robot_is_and_ends_at_the_gmr_means_end(red_on_green, skill):
    movement = red_on_green.movement
    np.testing.assert_allclose(movement.target_at(0.0)[0], red_on_green.start, atol=1e-9)
    np.testing.assert_allclose(movement.target_at(movement.duration)[0], skill.reproduce().means[-1], atol=1e-12)
    np.testing.assert_allclose(movement.target_at(movement.duration + 1.0)[0], skill.reproduce().means[-1], atol=1e-12)


def test_the_target_moves_with_time_no_faster_than_the_task_speed(red_on_green):
    """Time-indexed tracking: x*(t) is continuous in t, its speed bounded by `max_speed` (the time base stretched)."""
    movement = red_on_green.movement
    times = np.linspace(0.0, movement.duration, 2001)
    targets = np.array([movement.target_at(t)[0] for t in times])
    speeds = np.linalg.norm(np.diff(targets, axis=0), axis=1) / np.diff(times)
    assert speeds.max() <= movement.max_speed * (1 + 1e-9)
    assert speeds[: len(speeds) // 2].max() > 0.0 and speeds[len(speeds) // 2 :].max() > 0.0, "it moves all along"


def test_the_robot_tracks_the_target_over_time(red_on_green):
    """Each control period the value is near x*(t) of that time (a lag of about 1.5 cm at 0.15 m/s, gain 10/s).

    Stop-and-go towards waypoints or the end would start 30 cm off the target of t = 0.
    """
    assert red_on_green.tracking[:, 1].max() < 0.04
    assert red_on_green.tracking[-1, 0] >= red_on_green.movement.duration - 0.011, "it ran its whole time base"


def test_the_weights_lie_in_0_1(red_on_green):
    weights = red_on_green.movement.weights
    assert weights.shape == (red_on_green.movement.skill.time_steps, 3)
    assert np.all(weights > 0.0) and np.all(weights <= 1.0)


def test_the_weights_are_smallest_where_the_gmr_spread_is_largest(red_on_green, skill):
    """W_t ~ Sigma_t^-1 per axis: sorted by the GMR's spread (largest first), the weights never decrease."""
    movement = red_on_green.movement
    spread = np.sqrt(np.einsum("tii->ti", skill.reproduce().covariances)).ravel()
    weights = np.array([movement.target_at(t)[1] for t in movement.clock]).ravel()  # at the skill's steps
    order = np.argsort(-spread)
    assert np.all(np.diff(weights[order]) >= -1e-12)
    assert weights[order[0]] < weights[order[-1]]


def test_the_roles_come_from_the_linked_objects(green_on_red):
    """Bound the other way round, the same skill moves green (now L1) onto red (now L2); red stays on the table."""
    assert green_on_red.status is Status.DONE, green_on_red.movement.failure
    assert green_on_red.movement.objects == {"L1": "green", "L2": "red"}
    assert green_on_red.rig.pom.holder("green") == "left"
    np.testing.assert_allclose(green_on_red.rig.pom.pose("red"), green_on_red.rig.truth["red"], atol=1e-12)


def test_bound_the_other_way_round_it_ends_at_the_gmr_means_end(green_on_red, skill):
    end = skill.reproduce().means[-1]
    assert np.linalg.norm(green_on_red.value() - end) < green_on_red.movement.tolerance


@pytest.mark.parametrize("spread_known", [True, False])
def test_a_movement_that_gets_no_nearer_is_done_within_where_the_demonstrations_ended(make_rig, stacking_skill,
                                                                                       spread_known):
    """A tolerance it cannot meet (1 nm): by the timeout it is done if its error is within the GMR's
    end spread, and fails once that spread is taken away."""
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    movement = LearnedMovement(stacking_skill(SPACES[0]), tolerance=1e-9, timeout=0.5)

    def forget_the_spread() -> None:
        if not spread_known:
            movement.end_spread = 0.0

    status = rig.run(movement, max_time=40.0, each=forget_the_spread)
    if spread_known:
        assert status is Status.DONE, movement.failure
        assert 0.0 < movement.end_spread < 0.02
        assert any("within where the demonstrations ended" in line for line in rig.ctx.log)
        assert rig.controller.active == {}
    else:
        assert status is Status.FAILED
        assert "still off by" in movement.failure


def test_given_the_sequences_roles_it_keeps_them_whatever_is_linked_now(make_rig, stacking_skill):
    """The saliency may link others meanwhile (the tutor handles an object): the movement binds the roles it is given."""
    rig = make_rig()
    rig.pom.bind({"L1": "green", "L2": "red"})
    movement = LearnedMovement(stacking_skill(SPACES[0]), roles={"L1": "red", "L2": "green"})
    assert movement.prepare(rig.ctx)
    assert movement.objects == {"L1": "red", "L2": "green"}


@pytest.mark.parametrize("linked, missing", [({"L1": "red"}, "L2"), ({"L2": "green"}, "L1"), ({}, "L1, L2")])
def test_a_missing_linked_object_fails_with_a_reason(make_rig, stacking_skill, linked, missing):
    rig = make_rig()
    rig.pom.bind(linked)
    movement = LearnedMovement(stacking_skill(SPACES[0]))
    assert rig.run(movement, max_time=1.0) is Status.FAILED
    assert movement.failure == f"{movement.name}: no object is linked as {missing}"
    assert rig.controller.active == {}


def test_held_in_both_hands_l2_keeps_its_place_in_either_space_of_the_mirror_pair(make_rig, skill):
    """Fig. 8b: the right hand holds green (L2) still and the left brings red (L1) onto it.

    Which object stays must not depend on the mirror: held still, L1 would need L2's top
    to come down to it, in the simulator past the table.
    """
    rig = make_rig()
    rig.pick_up("red")
    right = Sequence("pick up green", [ReachPreGrasp("right", "green"), Grasp("right", "green"), Lift("green", 0.06)])
    assert rig.run(right, max_time=20.0) is Status.DONE, right.failure
    rig.pom.bind({"L1": "red", "L2": "green"})
    green, red = (rig.pom.pose(feature_frame(n, "bottom"))[:3, 3].copy() for n in ("green", "red"))
    movement = LearnedMovement(skill)
    assert rig.run(movement, max_time=30.0) is Status.DONE, movement.failure
    assert np.linalg.norm(rig.pom.pose("green.bottom")[:3, 3] - green) < 0.01
    assert np.linalg.norm(rig.pom.pose("red.bottom")[:3, 3] - red) > 0.1


def test_stacking_held_in_both_hands_avoids_each_hand_only_close_to_the_other_object(make_rig, stacking_skill):
    """Put together, the two objects touch, and each holding hand's palm comes within 2-3 cm of the
    other object: avoided at the full activation distance, that stalled a bimanual stack 1 cm short."""
    rig = make_rig()
    rig.pick_up("red")
    right = Sequence("pick up green", [ReachPreGrasp("right", "green"), Grasp("right", "green"), Lift("green", 0.06)])
    assert rig.run(right, max_time=20.0) is Status.DONE, right.failure
    rig.pom.bind({"L1": "red", "L2": "green"})
    collision = rig.ctx.collision = CollisionAvoidance(rig.pom)
    assert collision.avoided_within("left_hand", "green") == collision.activation
    LearnedMovement(stacking_skill("L1.bottom@L2.top")).start(rig.ctx)
    assert collision.avoided_within("red", "green") is None
    assert collision.avoided_within("left_hand", "green") == collision.avoided_within("right_hand", "red") == APART
    assert collision.avoided_within("left_hand", "table") == collision.activation


@functools.cache
def pouring_skill() -> LearnedSkill:
    """A pouring skill learned from five synthetic pours, the angle space selected and modelled too."""
    return learn_skill(pouring_demonstrations(5, np.random.default_rng(0)), name="pouring", include_angle=True)


def test_a_skill_with_an_angle_model_tips_the_object_as_the_demonstrations_did(make_rig):
    """Red in the left hand is the bottle, green on the table the glass: red is tipped and brought back.

    The angle `L1.angle@L2` is tracked beside the position; red is not kept upright but
    kept tipping in the plane the camera sees.
    """
    skill = pouring_skill()
    assert skill.orientation is not None and skill.orientation.task_space == "L1.angle@L2"
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    movement = LearnedMovement(skill)
    began, angles, misses, out_of_view = rig.ctx.time, [], [], []

    def track() -> None:
        tree = rig.controller.configuration.tree
        angles.append(movement.angle.value(tree)[0])
        misses.append(np.linalg.norm(movement.task.value(tree) - movement.target_at(rig.ctx.time - began)[0]))
        out_of_view.append(abs(tree.pose("red")[:3, 2] @ CAMERA_AXIS))

    assert rig.run(movement, max_time=40.0, each=track) is Status.DONE, movement.failure
    demonstrated = skill.reproduce_angle().means[:, 0]
    tipped = int(np.argmax(angles))
    assert angles[tipped] == pytest.approx(demonstrated.max(), abs=0.1), "tipped as far as the demonstrations"
    assert abs(angles[-1] - demonstrated[-1]) < 0.05, "and back"
    # about 1.5 cm of lag at the task speed, more while the tipping starts
    assert max(misses) < 0.035, "the position followed its target all the while"
    assert max(out_of_view) < 0.05, "red tipped in the plane the camera sees, as the angle is defined"


def test_a_movement_that_returns_brings_the_object_back_by_the_robots_own_offset(make_rig):
    """The synthetic pours put the bottle back where it stood: where the robot's bottle stood, not the tutor's.

    The demonstrations agree in the pouring phase, not at the start or the end: the start
    offset is faded out into the pour and back in after it, so the robot ends where it
    began, moved only as the demonstrations moved their bottles from start to end.
    """
    skill = pouring_skill()
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    movement = LearnedMovement(skill)
    assert movement.prepare(rig.ctx)
    means = skill.reproduce().means
    start, end = movement.targets[0], movement.targets[-1]
    np.testing.assert_allclose(end - start, means[-1] - means[0], atol=0.01)
    pouring = int(np.argmin(np.linalg.norm(np.sqrt(np.einsum("tii->ti", skill.reproduce().covariances)), axis=1)))
    np.testing.assert_allclose(movement.targets[pouring], means[pouring], atol=0.002)  # over the glass as demonstrated


def test_an_optimised_pour_drives_the_position_and_the_angle_as_one_vector(make_rig):
    """Optimised, the attractor vectors are (K, 4): the bottle's mouth over the glass and its viewed angle."""
    skill = pouring_skill()
    rig = make_rig()
    rig.pick_up("red")
    rig.pom.bind({"L1": "red", "L2": "green"})
    movement = LearnedMovement(skill, optimisation=MovementOptimisation(iterations=6))
    angles = []
    assert rig.run(movement, max_time=40.0,
                   each=lambda: angles.append(movement.angle.value(rig.controller.configuration.tree)[0])) is Status.DONE
    assert movement.optimised.attractors.shape == (MovementOptimisation().attractors, 4)
    assert movement.optimised.after["total"] < movement.optimised.before["total"]
    demonstrated = skill.reproduce_angle().means[:, 0]
    assert max(angles) == pytest.approx(demonstrated.max(), abs=0.15), "tipped as far as the demonstrations"
    assert abs(angles[-1] - demonstrated[-1]) < 0.05, "and back"


def test_a_skill_without_an_angle_model_says_so_when_asked_for_its_angle(skill):
    with pytest.raises(ValueError, match="skill 'stacking' has no angle model"):
        skill.reproduce_angle()


def test_the_landing_guard_holds_the_object_above_the_others_top_until_it_is_over_its_place(red_on_green):
    """Away from its final place horizontally, the bottom stays `RIM_CLEARANCE` above the top (cylinders: no rim)."""
    movement, ctx = red_on_green.movement, red_on_green.rig.ctx
    sign, least, reach = movement.landing
    assert 0.06 < reach < 0.07  # green's radius and red's (3.2 + 2.8 cm) and the proxies' margins
    assert least == pytest.approx(RIM_CLEARANCE)
    low = movement.targets[-1] * [1.0, 1.0, 0.0]  # the final place, at the top's height
    np.testing.assert_allclose(movement._guarded(ctx, low), low)  # there now: it may land
    planned = movement.targets
    try:
        movement.targets = planned + [ALIGNED + 0.005, 0.0, 0.0]  # its place 1.5 cm away
        assert sign * movement._guarded(ctx, low)[2] == pytest.approx(least)
        high = low + [0.0, 0.0, sign * 0.05]
        np.testing.assert_allclose(movement._guarded(ctx, high), high)  # above the least height: left alone
    finally:
        movement.targets = planned
