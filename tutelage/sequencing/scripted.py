"""Scripted movement primitives: the preparatory movements the paper pre-programs.

Reach to pre-grasp, grasp, lift, move one object's feature point relative to another's,
place, release and return to rest. Targets are computed from the Persistent Object
Memory when a primitive starts; the primitives act on the robot only through tasks,
hand commands and body-schema changes.
"""

from __future__ import annotations

import math

import numpy as np

from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.tasks import Gaze, GazeKey, Inclination, Orientation, Polar, Position, Posture
from tutelage.kinematics.tree import WORLD, cross
from tutelage.memory.pom import PersistentObjectMemory, feature_frame
from tutelage.sequencing.lying_grasp import (
    GRASPABLE_TILT,
    OUT_OF_REACH,
    lies_on_its_side,
    lying_grasp_target,
    tilt_from_upright,
)
from tutelage.sequencing.primitive import AttractorPrimitive, Primitive, RobotContext, Status, TaskGoal

UPRIGHT = np.zeros(1)


def grasp_target_frame(obj: str, side: str) -> str:
    """Name of the tree frame where `side`'s grasp frame must be to hold `obj`."""
    return f"{obj}.grasp.{side}"


def place_grasp_target(pom: PersistentObjectMemory, obj: str, side: str, approach_angle: float = math.radians(75)) -> float:
    """Put the grasp target of `side` on `obj` into the tree, as `grasp_target_frame(obj, side)` (a
    child of the object); returns how far [m] the best reach the robot imagines for it falls short.

    The hand comes from its own side: the approach direction (the palm normal z) is the
    horizontal direction from the shoulder to the object, turned outwards by
    `approach_angle`; the grasp axis y is the object's axis (up or down as the hand's
    description says); the frame sits on the grasp point, `radius + palm_clearance` from
    the object's axis. An object lying on its side is taken from above instead, of the
    grasps the robot imagines the one that gets there (`tutelage.sequencing.lying_grasp`);
    lifting it upright turns it in the hand. A standing object's reach is not imagined: 0.
    """
    hand = pom.robot.description.hand(side)
    description = pom.description(obj)
    if description.grasp is None:
        raise ValueError(f"object {obj!r} ({description.kind}) cannot be grasped")
    pose = pom.pose(obj)
    axis_point = pose[:3, :3] @ np.array([0.0, 0.0, description.grasp.height]) + pose[:3, 3]
    offset = description.grasp.radius + hand.palm_clearance
    name = grasp_target_frame(obj, side)
    if lies_on_its_side(pose):
        return lying_grasp_target(pom, obj, side, axis_point, offset, name)
    toward = axis_point - pom.pose(hand.shoulder_body)[:3, 3]
    toward[2] = 0.0
    toward /= np.linalg.norm(toward)
    turn = -approach_angle if side == "left" else approach_angle
    c, s = math.cos(turn), math.sin(turn)
    approach = np.array([c * toward[0] - s * toward[1], s * toward[0] + c * toward[1], 0.0])
    y = hand.grasp_axis_up * pose[:3, 2]
    z = approach - (approach @ y) * y
    z /= np.linalg.norm(z)
    target = np.eye(4)
    target[:3, :3] = np.column_stack([cross(y, z), y, z])
    target[:3, 3] = axis_point - z * offset
    pom.tree.put_at(name, obj, target)
    return 0.0


def _hand_goals(ctx: RobotContext, side: str, target_frame: str, offset: np.ndarray, tolerance: float) -> list[TaskGoal]:
    grasp = ctx.pom.robot.description.hand(side).grasp_frame
    return [
        TaskGoal(Position(grasp, relative_to=target_frame), offset, tolerance=tolerance, max_speed=0.3),
        TaskGoal(Orientation(grasp, relative_to=target_frame), np.zeros(3), tolerance=0.03, max_speed=1.2),
    ]


class LookAt(Primitive):
    """Point the head camera at a frame and keep it there (the gaze task stays active)."""

    def __init__(self, frame: str) -> None:
        self.frame = frame
        self.name = f"look at {frame}"

    def start(self, ctx: RobotContext) -> None:
        camera = ctx.pom.robot.description.head.optical_frame
        ctx.controller.drop(*(k for k in ctx.controller.active if isinstance(k, GazeKey) and k.camera_frame == camera))
        ctx.controller.pursue(Gaze(camera, self.frame), np.zeros(2), weight=0.5, tolerance=0.05, max_speed=1.0)

    def tick(self, ctx: RobotContext) -> Status:
        return Status.DONE


class AwaitRest(Primitive):
    """Hold still until object `obj` is at rest where the sensors place it (a dropped object falls and rolls).

    Done once its sensed position has stayed within `tolerance` [m] for `still` [s];
    fails if that has not happened within `timeout` [s].
    """

    def __init__(self, obj: str, tolerance: float = 0.004, still: float = 0.5, timeout: float = 6.0) -> None:
        self.obj, self.tolerance, self.still, self.timeout = obj, tolerance, still, timeout
        self.name = f"wait for {obj} to come to rest"
        self._began = self._since = 0.0
        self._at = np.zeros(3)

    def start(self, ctx: RobotContext) -> None:
        self._began = self._since = ctx.time
        self._at = ctx.pom.pose(self.obj)[:3, 3].copy()

    def tick(self, ctx: RobotContext) -> Status:
        here = ctx.pom.pose(self.obj)[:3, 3]
        if np.linalg.norm(here - self._at) > self.tolerance:
            self._since, self._at = ctx.time, here.copy()
        if ctx.time - self._since >= self.still:
            return Status.DONE
        if ctx.time - self._began > self.timeout:
            return self.fail(ctx, f"it did not come to rest within {self.timeout:g} s")
        return Status.RUNNING


class ReachPreGrasp(AttractorPrimitive):
    """Bring the hand to `standoff` metres in front of its grasp target on `obj`.

    It fails at once, saying so, if `obj` neither stands nor lies within `GRASPABLE_TILT` (it
    leans on something, or stands upside down), or lies where the best reach the robot
    imagines falls `OUT_OF_REACH` short.
    """

    def __init__(self, side: str, obj: str, standoff: float = 0.08) -> None:
        super().__init__()
        self.side, self.obj, self.standoff = side, obj, standoff
        self.name = f"reach {side} hand to pre-grasp of {obj}"
        self.unfit: str | None = None

    def start(self, ctx: RobotContext) -> None:
        pose = ctx.pom.pose(self.obj)
        tilt = tilt_from_upright(pose)
        self.unfit = None
        if tilt > GRASPABLE_TILT and not lies_on_its_side(pose):
            self.unfit = f"{self.obj} is tilted {math.degrees(tilt):.0f} deg from upright: " \
                         "the hand takes objects standing or lying only"
        elif (shortfall := place_grasp_target(ctx.pom, self.obj, self.side)) > OUT_OF_REACH:
            self.unfit = f"{self.obj} lies on its side out of the {self.side} hand's reach: the best grasp " \
                         f"from above it imagines falls {100 * shortfall:.1f} cm short (of its target, " \
                         "or of clearing what is near)"
        if self.unfit is None:
            super().start(ctx)

    def tick(self, ctx: RobotContext) -> Status:
        return self.fail(ctx, self.unfit) if self.unfit is not None else super().tick(ctx)

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        target = grasp_target_frame(self.obj, self.side)  # placed as it started
        return [_hand_goals(ctx, self.side, target, np.array([0.0, 0.0, -self.standoff]), tolerance=0.01)]


class Grasp(AttractorPrimitive):
    """Move the hand onto its grasp target, close it and, if it holds the object, attach it.

    The commanded arm converges before the real one: the hand closes once the servos
    have had `settle_time` and the grasp frame, as the encoders put it, is within
    `reach_tolerance` of its target (or `settle_timeout` has passed). The simulated
    hand takes hold only within its grasp tolerance, so a bad reach fails here,
    honestly.
    """

    settle_time = 0.3
    settle_timeout = 2.0
    reach_tolerance = 0.004
    """[m] how near its target the sensed grasp frame must be for the hand to close."""

    def __init__(self, side: str, obj: str) -> None:
        super().__init__()
        self.side, self.obj = side, obj
        self.name = f"grasp {obj} with {side} hand"
        self._close_at: float | None = None

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        if ctx.collision is not None:
            ctx.collision.ignore(f"{self.side}_hand", self.obj)
        self._close_at = None
        target = grasp_target_frame(self.obj, self.side)
        if not ctx.pom.tree.has(target):
            place_grasp_target(ctx.pom, self.obj, self.side)
        return [_hand_goals(ctx, self.side, target, np.zeros(3), tolerance=0.003)]

    def finish(self, ctx: RobotContext) -> Status:
        self._close_at = ctx.time + self.settle_time
        return Status.RUNNING

    def tick(self, ctx: RobotContext) -> Status:
        if self._close_at is None:
            return super().tick(ctx)
        if ctx.time < self._close_at or (not self._hand_there(ctx) and ctx.time < self._close_at + self.settle_timeout):
            return Status.RUNNING
        ctx.hands.close(self.side)
        held = ctx.hands.holding(self.side)
        if held != self.obj:
            ctx.hands.open(self.side)
            return self.fail(ctx, f"the {self.side} hand closed on {held or 'nothing'}: not in grasp pose")
        ctx.pom.attach(self.obj, to=self.side)
        if ctx.collision is not None:
            ctx.collision.refresh()
        return super().finish(ctx)

    def _hand_there(self, ctx: RobotContext) -> bool:
        """Whether the grasp frame, where the sensed joint angles put it, is at its target on the object."""
        grasp_frame = ctx.pom.robot.description.hand(self.side).grasp_frame
        gap = ctx.pom.pose(grasp_frame)[:3, 3] - ctx.pom.pose(grasp_target_frame(self.obj, self.side))[:3, 3]
        return float(np.linalg.norm(gap)) < self.reach_tolerance


#: [m/s^2] how hard a carried object with another standing loose on it is accelerated. A
#: slim object in a shallow cup tips at about g * radius / height of its centre of mass
#: (3 m/s^2 for the candle); this keeps a margin of three.
LOADED_ACCELERATION = 1.0


class CarryTo(AttractorPrimitive):
    """Carry a held object upright so that its bottom passes through `points` (world, (3,) each).

    While other objects stand loose on it, its acceleration is bounded by
    `LOADED_ACCELERATION`, so that they stay where they stand.
    """

    def __init__(self, obj: str, points: list[np.ndarray], name: str | None = None, tolerance: float = 0.004) -> None:
        super().__init__()
        self.obj = obj
        self.points = [np.asarray(p, dtype=float) for p in points]
        self.tolerance = tolerance
        self.name = name or f"carry {obj}"

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        bottom = Position(feature_frame(self.obj, "bottom"))
        upright = TaskGoal(Inclination(self.obj), UPRIGHT, tolerance=0.05, max_speed=0.8)
        acceleration = LOADED_ACCELERATION if ctx.pom.resting_on(self.obj) else math.inf
        last = len(self.points) - 1
        return [
            [
                TaskGoal(
                    bottom,
                    p,
                    tolerance=self.tolerance if i == last else 0.01,
                    max_speed=0.25 if i < last else 0.12,
                    max_acceleration=acceleration,
                ),
                upright,
            ]
            for i, p in enumerate(self.points)
        ]


class Lift(CarryTo):
    """Lift a held object straight up by `height` metres, keeping it upright."""

    def __init__(self, obj: str, height: float = 0.12) -> None:
        super().__init__(obj, [], name=f"lift {obj}", tolerance=0.01)
        self.height = height

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        self.points = [ctx.pom.pose(feature_frame(self.obj, "bottom"))[:3, 3] + [0.0, 0.0, self.height]]
        return super().plan(ctx)


def place_on_table(obj: str, xy: tuple[float, float], table_height: float, clearance: float = 0.003) -> CarryTo:
    """Set a held object down upright with its bottom at table point (x, y), coming from above."""
    above = np.array([*xy, table_height + 0.05])
    down = np.array([*xy, table_height + clearance])
    return CarryTo(obj, [above, down], name=f"place {obj} on the table", tolerance=0.003)


class MoveFeature(AttractorPrimitive):
    """Move feature point `feature` of `obj` through `offsets` relative to `reference`'s `ref_feature`.

    The task is the relative position `obj.feature @ reference.ref_feature`; both
    objects are kept upright. If the reference object is held too, its bottom also
    keeps its place in the world, so the two arms move together (paper Fig. 8b).
    """

    def __init__(
        self,
        obj: str,
        feature: str,
        reference: str,
        ref_feature: str,
        offsets: list[np.ndarray],
        tolerance: float = 0.003,
    ) -> None:
        super().__init__()
        self.obj, self.feature, self.reference, self.ref_feature = obj, feature, reference, ref_feature
        self.offsets = [np.asarray(o, dtype=float) for o in offsets]
        self.tolerance = tolerance
        self.name = f"move {obj}.{feature} to {reference}.{ref_feature}"

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        if ctx.collision is not None:
            ctx.collision.ignore(self.obj, self.reference)
        relation = Position(feature_frame(self.obj, self.feature), relative_to=feature_frame(self.reference, self.ref_feature))
        keep = [TaskGoal(Inclination(self.obj), UPRIGHT, tolerance=0.05, max_speed=0.8)]
        if ctx.pom.holder(self.reference) is not None:
            bottom = feature_frame(self.reference, "bottom")
            keep += [
                TaskGoal(Inclination(self.reference), UPRIGHT, tolerance=0.05, max_speed=0.8),
                TaskGoal(Position(bottom), ctx.pom.pose(bottom)[:3, 3], weight=0.3, tolerance=0.03),
            ]
        return [[TaskGoal(relation, offset, tolerance=self.tolerance, max_speed=0.2), *keep] for offset in self.offsets]


class Release(AttractorPrimitive):
    """Open the hand on `side` and back it away, leaving its object on `onto` (world or an object).

    Every held object is held still in the world meanwhile: the released one until the
    arm has settled and the hand opens, the ones in other hands until the hand is back
    (so that what the released object rests on does not move under it). The hand then
    backs away `retreat` metres along its palm normal, the reverse of its reach, and
    slides `withdraw` metres back along itself (towards the wrist, level) while rising
    `rise` metres, the palm still facing the same way: the hand is a flat plate whose
    fingers reach past the object, and only a slide in its own plane takes them out of
    the object's footprint without sweeping through it (`ReturnToRest` then takes it on
    from outside the footprint).
    """

    settle_time = 0.3

    def __init__(self, side: str, onto: str = WORLD, retreat: float = 0.08, withdraw: float = 0.12, rise: float = 0.03) -> None:
        super().__init__()
        self.side, self.onto = side, onto
        self.retreat, self.withdraw, self.rise = retreat, withdraw, rise
        self.name = f"release {side} hand onto {onto}"
        self.obj: str | None = None
        self._open_at: float | None = None
        self._holds: dict[str, list] = {}

    def start(self, ctx: RobotContext) -> None:
        self.obj = ctx.pom.held_by(self.side)
        if self.obj is None:
            return  # the first tick fails, saying why
        self._open_at = ctx.time + self.settle_time
        held = [n for n in ctx.pom.objects if ctx.pom.holder(n) is not None]
        self._holds = {n: [Position(feature_frame(n, "bottom")), Orientation(n)] for n in held}
        for tasks in self._holds.values():
            for task in tasks:
                ctx.controller.hold(task)

    def tick(self, ctx: RobotContext) -> Status:
        if self.obj is None:
            return self.fail(ctx, f"the {self.side} hand holds nothing to release")
        if self._open_at is not None:
            if ctx.time < self._open_at:
                return Status.RUNNING
            self._open_at = None
            ctx.controller.drop(*(task.key for task in self._holds.pop(self.obj)))
            ctx.hands.open(self.side)
            ctx.pom.release(self.obj, onto=self.onto)
            if ctx.collision is not None:
                ctx.collision.refresh()
            super().start(ctx)
        return super().tick(ctx)

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        grasp = ctx.pom.robot.description.hand(self.side).grasp_frame
        pose = ctx.pom.pose(grasp)
        backed = pose[:3, 3] - self.retreat * pose[:3, 2]
        along = pose[:3, 0] * [1.0, 1.0, 0.0]  # the fingers' direction, level
        out = backed - self.withdraw * along / np.linalg.norm(along) + [0.0, 0.0, self.rise]
        facing = Polar(grasp, (0, 0, 1))
        keep_facing = TaskGoal(facing, facing.value(ctx.pom.tree), tolerance=0.1, max_speed=1.0)
        return [[TaskGoal(Position(grasp), point, tolerance=0.015), keep_facing] for point in (backed, out)]

    def finish(self, ctx: RobotContext) -> Status:
        status = super().finish(ctx)
        ctx.controller.drop(*(task.key for tasks in self._holds.values() for task in tasks))
        ctx.pom.tree.remove(grasp_target_frame(self.obj, self.side))
        if ctx.collision is not None:
            ctx.collision.unignore(f"{self.side}_hand", self.obj)
        return status


class ReturnToRest(AttractorPrimitive):
    """Bring the arms on `sides` back to the rest posture, passing above every object.

    A posture alone would leave collision avoidance no null space, and its joint-space
    path swings the hands across the table. So each hand first rises straight up to
    `clearance` metres above the highest object, then moves level to above its rest
    position (both position tasks, avoidance acting in their null space), and only then
    does the posture take the arms the last way down.
    """

    def __init__(self, sides: tuple[str, ...] = ("left", "right"), clearance: float = 0.08) -> None:
        super().__init__()
        self.sides, self.clearance = sides, clearance
        self.name = "return to rest"

    def plan(self, ctx: RobotContext) -> list[list[TaskGoal]]:
        robot = ctx.pom.robot
        names = [j for side in self.sides for j in robot.description.hand(side).arm_joints]
        joints = [robot.joint_index(j) for j in names]
        rest = robot.description.rest_vector(names)
        q = np.array(ctx.controller.q)
        q[joints] = rest
        at_rest = Configuration.mirroring(ctx.pom.tree, q).tree
        above = ctx.pom.highest_point() + self.clearance
        grasps = [robot.description.hand(side).grasp_frame for side in self.sides]
        up, over = [], []
        for grasp in grasps:
            now, home = ctx.pom.tree.position(grasp), at_rest.position(grasp)
            up.append(TaskGoal(Position(grasp), [now[0], now[1], max(now[2], above)], tolerance=0.015))
            over.append(TaskGoal(Position(grasp), [home[0], home[1], max(home[2], above)], tolerance=0.015))
        posture = Posture(joints, robot.nv, name=f"rest posture {'+'.join(self.sides)}")
        return [up, over, [TaskGoal(posture, rest, tolerance=0.03, max_speed=1.5)]]
