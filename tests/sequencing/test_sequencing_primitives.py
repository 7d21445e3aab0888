"""Movement primitives without physics: the real controller, IK and kinematic tree, perfect servos.

The robot's memory is a Persistent Object Memory of the built-in humanoid, with objects
observed where the test puts them; the servos follow the commanded joint angles exactly
(the encoders report them back each period). The hands take hold of an object only
where it really is: within `GRASP_REACH` of the grasp frame, judged against the test's
true object positions, which the memory may have wrong.
"""

from __future__ import annotations

import numpy as np
import pytest

from tutelage.control.controller import TaskController
from tutelage.description.objects import cylinder
from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import NullSpaceIK
from tutelage.kinematics.limits import standard_limits
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.scenarios.scene import RED, GREEN, Table
from tutelage.sequencing.primitive import Parallel, Primitive, RobotContext, Sequence, Status
from tutelage.sequencing.scripted import Grasp, ReachPreGrasp, Release

ROBOT = builtin_humanoid()
DT = 0.01  # the session's control period [s]
TABLE = Table().height
GRASP_REACH = 0.01  # [m] a closing hand takes hold of an object whose grasp point is this near its grasp frame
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


class Hands:
    """Kinematic hands: closing takes hold of the object whose true grasp point is within GRASP_REACH."""

    def __init__(self, rig: Rig) -> None:
        self.rig = rig
        self.held: dict[str, str | None] = {"left": None, "right": None}
        self.closed: dict[str, bool] = {"left": False, "right": False}

    def close(self, side: str) -> None:
        self.closed[side] = True
        self.held[side] = next((name for name in self.rig.truth if self._in_grasp(side, name)), None)

    def _in_grasp(self, side: str, name: str) -> bool:
        """Whether the grasp frame (as the encoders put it) is where a grasp of the real object needs it."""
        grasp, hand = OBJECTS[name].grasp, ROBOT.hand(side)
        truth = self.rig.truth[name]
        offset = self.rig.pom.pose(hand.grasp_frame)[:3, 3] - (truth[:3, :3] @ [0.0, 0.0, grasp.height] + truth[:3, 3])
        along = offset @ truth[:3, 2]
        across = np.linalg.norm(offset - along * truth[:3, 2])
        return abs(along) < GRASP_REACH and abs(across - grasp.radius - hand.palm_clearance) < GRASP_REACH

    def open(self, side: str) -> None:
        self.closed[side] = False
        self.held[side] = None

    def holding(self, side: str) -> str | None:
        return self.held[side]


class Rig:
    """The robot's memory, controller and context, objects seen at `seen` and really at `truth` (4, 4) poses."""

    def __init__(self, seen: dict[str, tuple[float, float]], truth: dict[str, tuple[float, float]] | None = None):
        self.pom = PersistentObjectMemory(ROBOT, known_objects=OBJECTS)
        for name, (x, y) in seen.items():
            self.pom.observe(name, upright(x, y), 0.0)
        self.truth = {name: upright(*xy) for name, xy in (truth or seen).items()}
        commanded = Configuration.mirroring(self.pom.tree)
        ik = NullSpaceIK(DT, standard_limits(commanded.tree.robot, ROBOT.max_joint_speed))
        self.controller = TaskController(ik, commanded, memory=self.pom.tree)
        self.hands = Hands(self)
        self.ctx = RobotContext(self.pom, self.controller, None, self.hands)

    def run(self, primitive: Primitive, max_time: float) -> Status:
        """Start `primitive` and tick it with the control loop until it ends or `max_time` [s] has passed."""
        primitive.start(self.ctx)
        status = Status.RUNNING
        while status is Status.RUNNING and self.ctx.time < max_time:
            status = primitive.tick(self.ctx)
            self.step()
        return status

    def step(self) -> None:
        """One control period: the IK moves the commanded angles, the servos reach them, the encoders report."""
        self.controller.step()
        self.ctx.time += DT
        self.pom.set_joint_positions(self.controller.q, self.ctx.time)

    def hold(self, obj: str, side: str) -> None:
        """Put `obj` in the hand on `side`, as a successful grasp leaves it."""
        self.hands.held[side] = obj
        self.pom.attach(obj, to=side)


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
    rig = Rig(REACHABLE)
    reach = ReachPreGrasp("left", "red")
    assert rig.run(reach, max_time=8.0) is Status.DONE, reach.failure
    assert rig.ctx.time < 4.0
    assert keys(reach) and keys(reach).isdisjoint(rig.controller.active)


def test_a_target_out_of_reach_stalls_and_fails_as_unreachable():
    rig = Rig({"red": OUT_OF_REACH})
    reach = ReachPreGrasp("left", "red")
    assert rig.run(reach, max_time=reach.timeout) is Status.FAILED
    assert reach.failure.startswith("reach left hand to pre-grasp of red: unreachable: ")
    assert "off by" in reach.failure
    assert rig.ctx.time < reach.timeout, "it gave up once stalled, before its time-out"
    assert keys(reach) <= set(rig.controller.active), "the robot rests at the nearest pose it could reach"


def test_a_waypoint_not_reached_in_time_times_out():
    """A slow attractor (5 cm/s) has not settled, so has not stalled, when the time-out comes."""
    rig = Rig(REACHABLE)
    reach = SlowReach("left", "red", speed=0.05)
    reach.timeout = 1.0
    assert rig.run(reach, max_time=3.0) is Status.FAILED
    assert reach.failure.startswith("reach left hand to pre-grasp of red: timed out after 1.0 s: ")
    assert rig.ctx.time == pytest.approx(1.0 + DT, abs=1.5 * DT)


def test_a_failing_parallel_branch_fails_the_whole_and_drops_the_other_branches_tasks():
    """The right hand is asked to release what it does not hold while the left hand reaches for red."""
    rig = Rig(REACHABLE)
    reach = ReachPreGrasp("left", "red")
    both = Parallel("reach and release", [reach, Release("right")])
    both.start(rig.ctx)
    assert keys(reach) <= set(rig.controller.active), "the left hand's reach is under way"
    assert both.tick(rig.ctx) is Status.FAILED
    assert both.failure == "release right hand onto world: the right hand holds nothing to release"
    assert not rig.controller.active, "the reach's tasks went with the failure"


def test_a_parallel_branch_that_stalls_drops_the_branch_still_running():
    """The left hand's object is out of reach; the right hand's slow reach is still under way when it stalls."""
    rig = Rig({"red": OUT_OF_REACH, "green": REACHABLE["green"]})
    left, right = ReachPreGrasp("left", "red"), SlowReach("right", "green", speed=0.02)
    assert rig.run(Parallel("reach both", [left, right]), max_time=left.timeout) is Status.FAILED
    assert keys(right).isdisjoint(rig.controller.active), "the right hand's reach was dropped"
    assert right.index == 0, "it was still running"


def test_a_grasp_where_the_memory_has_the_object_wrong_closes_on_nothing_and_fails():
    """Red really stands 4 cm further along y than the robot saw it: the hand closes on air."""
    x, y = REACHABLE["red"]
    rig = Rig({"red": (x, y)}, truth={"red": (x, y + 0.04)})
    grasp = Sequence("grasp red", [ReachPreGrasp("left", "red"), Grasp("left", "red")])
    assert rig.run(grasp, max_time=12.0) is Status.FAILED
    assert grasp.failure == "grasp red with left hand: the left hand closed on nothing: not in grasp pose"
    assert rig.hands.closed["left"] is False, "the hand opened again"
    assert rig.pom.held_by("left") is None and rig.pom.holder("red") is None


def test_a_grasp_where_the_object_is_takes_hold_of_it():
    """The same grasp with the memory right: the rig's hand does take hold (so the test above can fail)."""
    rig = Rig({"red": REACHABLE["red"]})
    grasp = Sequence("grasp red", [ReachPreGrasp("left", "red"), Grasp("left", "red")])
    assert rig.run(grasp, max_time=12.0) is Status.DONE, grasp.failure
    assert rig.pom.held_by("left") == "red"


@pytest.mark.parametrize("held_by_right", [False, True], ids=["nothing held", "the other hand holds it"])
def test_releasing_with_a_hand_that_holds_nothing_fails_with_a_reason(held_by_right):
    rig = Rig(REACHABLE)
    if held_by_right:
        rig.hold("red", "right")
    release = Release("left", onto="green")
    release.start(rig.ctx)
    assert release.tick(rig.ctx) is Status.FAILED
    assert release.failure == "release left hand onto green: the left hand holds nothing to release"
    assert not rig.controller.active, "nothing was set in motion"
    assert rig.pom.holder("red") == ("right" if held_by_right else None), "the body schema is unchanged"
    assert rig.hands.held["right"] == ("red" if held_by_right else None), "no hand was opened"
