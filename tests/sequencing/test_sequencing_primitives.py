"""Movement primitives without physics: the real controller, IK and kinematic tree, perfect servos.

The robot is a `KinematicRobot`: a Persistent Object Memory of the built-in humanoid,
with objects observed where the test puts them, on servos that follow the commanded
joint angles exactly. Its hands take hold of an object only where it really is,
which the memory may have wrong.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage.control.collision import CollisionAvoidance
from tutelage.description.objects import candle_holder, cylinder
from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.tasks import Position
from tutelage.scenarios.scene import GREEN, RED, Table
from tutelage.sequencing.kinematic import KinematicRobot
from tutelage.sequencing.primitive import Parallel, RobotContext, Sequence, Status
from tutelage.sequencing.scripted import (
    LOADED_ACCELERATION,
    AwaitRest,
    CarryTo,
    Grasp,
    Lift,
    ReachPreGrasp,
    Release,
    ReturnToRest,
)

ROBOT = builtin_humanoid()
DT = 0.01  # the session's control period [s]
TABLE = Table().height
OBJECTS = {
    "red": cylinder("red", radius=0.028, height=0.08, rgba=RED),
    "green": cylinder("green", radius=0.032, height=0.10, rgba=GREEN),
}
REACHABLE = {"red": (0.42, 0.20), "green": (0.44, -0.14)}  # table points each hand reaches (the stacking regions)
OUT_OF_REACH = (1.5, 0.2)  # across the table, far beyond the arm


def upright(x: float, y: float) -> np.ndarray:
    """An upright object's frame (its bottom centre) on the table at (x, y), shape (4, 4)."""
    pose = np.eye(4)
    pose[:3, 3] = [x, y, TABLE]
    return pose


def robot_at(seen: dict[str, tuple[float, float]], truth: dict[str, tuple[float, float]] | None = None) -> KinematicRobot:
    """The robot on perfect servos, objects seen upright at `seen` table points and really at `truth`."""
    return KinematicRobot(ROBOT, OBJECTS, {n: upright(*xy) for n, xy in seen.items()},
                          None if truth is None else {n: upright(*xy) for n, xy in truth.items()}, dt=DT)


class SlowReach(ReachPreGrasp):
    """A reach whose attractors move at most `speed` [m/s, rad/s]."""

    def __init__(self, side: str, obj: str, speed: float) -> None:
        super().__init__(side, obj)
        self.speed = speed

    def plan(self, ctx: RobotContext):
        waypoints = super().plan(ctx)
        for goal in waypoints[0]:
            goal.max_speed = self.speed
        return waypoints


def keys(primitive) -> set:
    """The task keys of an attractor primitive's waypoints."""
    return {goal.task.key for waypoint in primitive.waypoints for goal in waypoint}


def test_a_reach_in_range_converges_and_drops_its_tasks():
    """The rig works: without this, the failures below could be failures of the rig."""
    rig = robot_at(REACHABLE)
    reach = ReachPreGrasp("left", "red")
    assert rig.run(reach, max_time=8.0) is Status.DONE, reach.failure
    assert rig.ctx.time < 4.0
    assert keys(reach) and keys(reach).isdisjoint(rig.controller.active)


def test_a_target_out_of_reach_stalls_and_fails_as_unreachable():
    rig = robot_at({"red": OUT_OF_REACH})
    reach = ReachPreGrasp("left", "red")
    assert rig.run(reach, max_time=reach.timeout) is Status.FAILED
    assert reach.failure.startswith("reach left hand to pre-grasp of red: unreachable: ")
    assert "off by" in reach.failure
    assert rig.ctx.time < reach.timeout, "it gave up once stalled, before its time-out"
    assert keys(reach) <= set(rig.controller.active), "the robot rests at the nearest pose it could reach"


def lying(x: float, y: float, heading_deg: float) -> np.ndarray:
    """Red's frame lying on its side at table point (x, y), its axis along `heading_deg` from world y, (4, 4)."""
    pose = upright(x, y)
    pose[:3, :3] = (Rotation.from_euler("z", heading_deg, degrees=True) * Rotation.from_euler("x", 90, degrees=True)).as_matrix()
    pose[2, 3] += OBJECTS["red"].grasp.radius
    return pose


@pytest.mark.parametrize(("side", "heading"), [("left", 90), ("left", 225), ("right", 0), ("right", 315)])
def test_an_object_lying_on_its_side_is_taken_from_above_and_lifted_upright(side, heading):
    """Which way the fingers run along a lying object decides whether the arm gets there: the robot
    imagines the reach first (with the fingers ranking alone, 2 of these 4 stall at the pre-grasp)."""
    where = REACHABLE["red"] if side == "left" else REACHABLE["green"]
    rig = KinematicRobot(ROBOT, OBJECTS, {"red": lying(*where, heading)}, dt=DT)
    take = Sequence("take red", [ReachPreGrasp(side, "red"), Grasp(side, "red"), Lift("red")])
    assert rig.run(take, max_time=20.0) is Status.DONE, take.failure
    pose = rig.pom.pose("red")
    assert rig.pom.held_by(side) == "red"
    assert np.degrees(np.arccos(pose[2, 2])) < 5.0, "turned upright in the hand"
    assert pose[2, 3] > TABLE + 0.1


def test_an_object_lying_out_of_the_hands_reach_from_above_fails_at_once_saying_so():
    """Lying on the right of the table, low: the left hand cannot come at it from above."""
    rig = KinematicRobot(ROBOT, OBJECTS, {"red": lying(*REACHABLE["green"], 0)}, dt=DT)
    reach = ReachPreGrasp("left", "red")
    assert rig.run(reach, max_time=1.0) is Status.FAILED
    assert reach.failure.startswith("reach left hand to pre-grasp of red: red lies on its side out of the left "
                                    "hand's reach: the best grasp from above it imagines falls ")
    assert rig.ctx.time < 0.05 and not keys(reach)


def test_a_reach_for_an_object_leaning_over_fails_at_once_saying_so():
    leaning = upright(*REACHABLE["red"])
    leaning[:3, :3] = Rotation.from_euler("x", 45, degrees=True).as_matrix()
    rig = KinematicRobot(ROBOT, OBJECTS, {"red": leaning, "green": upright(*REACHABLE["green"])}, dt=DT)
    reach = ReachPreGrasp("left", "red")
    assert rig.run(reach, max_time=1.0) is Status.FAILED
    assert reach.failure == "reach left hand to pre-grasp of red: red is tilted 45 deg from upright: " \
                            "the hand takes objects standing or lying only"
    assert rig.ctx.time < 0.05 and not keys(reach)


def test_waiting_for_an_object_to_rest_ends_once_it_has_stayed_put():
    rig = robot_at(REACHABLE)
    falling = {"z": 0.2}

    def fall() -> None:  # the memory sees red come down 1 cm per period, onto the table
        falling["z"] = max(0.0, falling["z"] - 0.01)
        pose = upright(*REACHABLE["red"])
        pose[2, 3] += falling["z"]
        rig.pom.tree.set_world_pose("red", pose)

    wait = AwaitRest("red")
    assert rig.run(wait, max_time=3.0, each=fall) is Status.DONE, wait.failure
    assert 0.2 + wait.still - 0.02 <= rig.ctx.time <= 0.2 + wait.still + 0.05


def test_waiting_for_an_object_that_never_rests_fails_saying_so():
    rig = robot_at(REACHABLE)
    wait = AwaitRest("red", timeout=0.5)

    def roll() -> None:
        pose = rig.pom.pose("red")
        pose[1, 3] += 0.01
        rig.pom.tree.set_world_pose("red", pose)

    assert rig.run(wait, max_time=2.0, each=roll) is Status.FAILED
    assert wait.failure == "wait for red to come to rest: it did not come to rest within 0.5 s"


def test_a_waypoint_not_reached_in_time_times_out():
    """A slow attractor (5 cm/s) has not settled, so has not stalled, when the time-out comes."""
    rig = robot_at(REACHABLE)
    reach = SlowReach("left", "red", speed=0.05)
    reach.timeout = 1.0
    assert rig.run(reach, max_time=3.0) is Status.FAILED
    assert reach.failure.startswith("reach left hand to pre-grasp of red: timed out after 1.0 s: ")
    assert rig.ctx.time == pytest.approx(1.0 + DT, abs=1.5 * DT)


def test_a_failing_parallel_branch_fails_the_whole_and_drops_the_other_branches_tasks():
    """The right hand is asked to release what it does not hold while the left hand reaches for red."""
    rig = robot_at(REACHABLE)
    reach = ReachPreGrasp("left", "red")
    both = Parallel("reach and release", [reach, Release("right")])
    both.start(rig.ctx)
    assert keys(reach) <= set(rig.controller.active), "the left hand's reach is under way"
    assert both.tick(rig.ctx) is Status.FAILED
    assert both.failure == "release right hand onto world: the right hand holds nothing to release"
    assert not rig.controller.active, "the reach's tasks went with the failure"


def test_a_parallel_branch_that_stalls_drops_the_branch_still_running():
    """The left hand's object is out of reach; the right hand's slow reach is still under way when it stalls."""
    rig = robot_at({"red": OUT_OF_REACH, "green": REACHABLE["green"]})
    left, right = ReachPreGrasp("left", "red"), SlowReach("right", "green", speed=0.02)
    assert rig.run(Parallel("reach both", [left, right]), max_time=left.timeout) is Status.FAILED
    assert keys(right).isdisjoint(rig.controller.active), "the right hand's reach was dropped"
    assert right.index == 0, "it was still running"


def test_a_grasp_where_the_memory_has_the_object_wrong_closes_on_nothing_and_fails():
    """Red really stands 4 cm further along y than the robot saw it: the hand closes on air."""
    x, y = REACHABLE["red"]
    rig = robot_at({"red": (x, y)}, truth={"red": (x, y + 0.04)})
    grasp = Sequence("grasp red", [ReachPreGrasp("left", "red"), Grasp("left", "red")])
    assert rig.run(grasp, max_time=12.0) is Status.FAILED
    assert grasp.failure == "grasp red with left hand: the left hand closed on nothing: not in grasp pose"
    assert rig.hands.closed["left"] is False, "the hand opened again"
    assert rig.pom.held_by("left") is None and rig.pom.holder("red") is None


def test_a_grasp_where_the_object_is_takes_hold_of_it():
    """The same grasp with the memory right: the rig's hand does take hold (so the test above can fail)."""
    rig = robot_at({"red": REACHABLE["red"]})
    grasp = Sequence("grasp red", [ReachPreGrasp("left", "red"), Grasp("left", "red")])
    assert rig.run(grasp, max_time=12.0) is Status.DONE, grasp.failure
    assert rig.pom.held_by("left") == "red"


@pytest.mark.parametrize("held_by_right", [False, True], ids=["nothing held", "the other hand holds it"])
def test_releasing_with_a_hand_that_holds_nothing_fails_with_a_reason(held_by_right):
    rig = robot_at(REACHABLE)
    if held_by_right:
        rig.hold("red", "right")
    release = Release("left", onto="green")
    release.start(rig.ctx)
    assert release.tick(rig.ctx) is Status.FAILED
    assert release.failure == "release left hand onto green: the left hand holds nothing to release"
    assert not rig.controller.active, "nothing was set in motion"
    assert rig.pom.holder("red") == ("right" if held_by_right else None), "the body schema is unchanged"
    assert rig.hands.held["right"] == ("red" if held_by_right else None), "no hand was opened"


def hand_distance(meter: CollisionAvoidance, rig: KinematicRobot, side: str, obj: str) -> float:
    """Distance [m] between the hand on `side` and the bounding proxy of `obj`, at the commanded configuration."""
    near = [p.distance for p in meter.proximities(rig.controller.configuration.tree) if {p.a.owner, p.b.owner} == {f"{side}_hand", obj}]
    return min(near, default=np.inf)


@pytest.mark.parametrize("withdraw", [True, False], ids=["as shipped", "posture only"])
def test_after_a_release_the_hand_returns_with_a_margin_and_never_nearer_the_object(withdraw):
    """The right hand lets go of a candlestick (its base 5 cm wide, a cup on an arm) and returns to rest.

    The hand is a flat plate whose fingers reach past what it held. Backing off along
    the palm normal and then taking the rest posture passes the candlestick's bounds at
    about 1.2 cm, which the servos' lag closed in the simulator: the hand caught it under
    its arm and dragged it off the table. As shipped, the hand slides out along itself,
    rises above everything and only then takes the rest posture.
    """
    x, y = REACHABLE["green"]
    rig = KinematicRobot(ROBOT, {"holder": candle_holder()}, {"holder": upright(x, y)}, dt=DT)
    grasp = Sequence("grasp holder", [ReachPreGrasp("right", "holder"), Grasp("right", "holder")])
    assert rig.run(grasp, max_time=12.0) is Status.DONE, grasp.failure
    release, back = Release("right"), ReturnToRest(("right",))
    if not withdraw:
        release.withdraw = release.rise = 0.0
        back.plan = lambda ctx: ReturnToRest.plan(back, ctx)[-1:]
    assert rig.run(release, max_time=10.0) is Status.DONE, release.failure
    meter = CollisionAvoidance(rig.pom, activation=0.5)
    start = hand_distance(meter, rig, "right", "holder")
    distances = []
    assert rig.run(back, max_time=15.0, each=lambda: distances.append(hand_distance(meter, rig, "right", "holder"))) is Status.DONE
    arm = ROBOT.hand("right").arm_joints
    np.testing.assert_allclose(rig.controller.q[[rig.pom.robot.joint_index(j) for j in arm]], ROBOT.rest_vector(arm), atol=0.03)
    if withdraw:
        assert min(distances) > 0.025 and min(distances) > start - 0.002, (start, min(distances))
    else:
        assert min(distances) < 0.015, "the posture alone passes close (else this test could not fail)"


def test_carrying_an_object_with_another_loose_on_it_accelerates_gently():
    rig = robot_at(REACHABLE)
    rig.hold("green", "right")
    carry = CarryTo("green", [np.array([0.44, 0.0, TABLE + 0.05])])
    assert {goal.max_acceleration for goal in carry.plan(rig.ctx)[0]} == {np.inf}
    rig.pom.attach("red", to="left")
    rig.pom.release("red", onto="green")
    bottom = next(goal for goal in carry.plan(rig.ctx)[0] if goal.task.key == Position("green.bottom").key)
    assert bottom.max_acceleration == LOADED_ACCELERATION
