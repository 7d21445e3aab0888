"""The scripted tutor: plays a list of gestures in the world, one after the other.

Each gesture is planned when its turn comes, from the world as it then is, with a
`Style` drawn from the run's seeded generator; the tutor's head and palms then move
from keyframe to keyframe along minimum-jerk paths (hand orientations by spherical
interpolation), and the tutor's body follows through inverse kinematics. The tutor
is part of the world: it sees the objects where they really are. What it did, and
when, is kept in `timeline` (ground truth for tests and run records, never for the
robot's mind).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from tutelage.description.objects import ObjectDescription
from tutelage.scenarios.gestures import (
    Above,
    Aligned,
    AsTaken,
    Fill,
    Free,
    Gesture,
    Grasp,
    HandOrientation,
    Hold,
    Keyframe,
    Level,
    Release,
    Set,
    Style,
    Through,
    Tilted,
)
from tutelage.scenarios.gestures import rotation as _rotation
from tutelage.scenarios.tutor_body import EffectorTargets, TutorBody
from tutelage.scenarios.world import World


def minimum_jerk(tau: float) -> float:
    """The minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1]."""
    tau = min(1.0, max(0.0, tau))
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)


class WorldView:
    """The world as the scripted tutor sees it (ground truth: the tutor is part of the world)."""

    def __init__(self, world: World, body: TutorBody, targets: EffectorTargets) -> None:
        self.world = world
        self.body = body
        self.targets = targets
        table = world.scene.table
        self.table_height = table.height
        self.table_edge = table.center[0] + table.size[0] / 2.0
        self._rest = body.effectors()

    def object_position(self, name: str) -> np.ndarray:
        return self.world.object_pose(name).position

    def object_rotation(self, name: str) -> np.ndarray:
        return self.world.object_pose(name).rotation

    def object_description(self, name: str) -> ObjectDescription:
        return self.world.scene.object(name)

    def rest(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        return self._rest.head.copy(), {s: p.copy() for s, p in self._rest.hands.items()}

    def shoulder(self, side: str) -> np.ndarray:
        return self.body.shoulder(side)

    def hand_half_width(self, side: str) -> float:
        """Half the width [m] of the hand on `side`, across the palm (its box's local x half-size)."""
        tutor = self.world.tutor
        geom = mujoco.mj_name2id(self.world.model, mujoco.mjtObj.mjOBJ_GEOM, tutor.world_prefix + tutor.arm(side).hand_body)
        return float(self.world.model.geom_size[geom][0])

    def hidden_place(self, side: str) -> np.ndarray:
        """Beside the tutor's hip, as low as the arm reaches: below the table's edge as the
        robot sees it, and out of the tracker's range."""
        base = self.base_position()
        sign = 1.0 if side == "right" else -1.0
        return np.array([base[0] - 0.08, base[1] + sign * 0.40, self.table_height - 0.17])

    def base_position(self) -> np.ndarray:
        return self.body.base[:3, 3].copy()

    def holder(self, name: str) -> str | None:
        return next((side for side in ("left", "right") if self.world.tutor_held_object(side) == name), None)

    def hand(self, side: str) -> np.ndarray:
        """Where the hand on `side` is headed now (its current palm target)."""
        return self.targets.hands[side].copy()

    def robot_hands(self) -> list[np.ndarray]:
        """The centres of the robot's hand geoms (palms and fingers, world, (3,) each): the tutor keeps its own hands off them."""
        m, d = self.world.model, self.world.data
        bodies = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, hand.body) for hand in self.world.robot.hands.values()}
        return [d.geom_xpos[g].copy() for g in range(m.ngeom) if m.geom_bodyid[g] in bodies]

    def objects(self) -> list[str]:
        """The objects on or above the table (not those hidden in the tutor's hand)."""
        return [n for n in self.world.scene.objects if self.holder(n) is None and self.object_position(n)[2] > self.table_height - 0.05]


@dataclass
class GestureRecord:
    """One played gesture: its index in the script, description, start and end times [s]."""

    index: int
    gesture: dict[str, Any]
    start: float
    end: float | None = None


class TutorError(RuntimeError):
    """A gesture could not be carried out (e.g. the hand did not reach the object)."""


class ScriptedTutor:
    """Plays `gestures` in `world`.

    Args:
        world: a world with a tutor.
        gestures: the script, already checked.
        seed: seeds the human variability of every gesture.
        say: told what the world does for the script (a refill), for the log.
    """

    def __init__(self, world: World, gestures: list[Gesture], seed: int,
                 say: Callable[[str], None] = lambda message: None) -> None:
        self.world = world
        self.say = say
        self.body = TutorBody(world)
        self.targets = self.body.effectors()
        self.view = WorldView(world, self.body, self.targets)
        self.gestures = list(gestures)
        self.rng = np.random.default_rng(seed)
        self.timeline: list[GestureRecord] = []
        self._index = -1
        self._frames: list[Keyframe] = []
        self._frame_start = 0.0
        self._from = self.targets.copy()
        self._taken: dict[str, np.ndarray] = {}  # by side: the palm's world rotation (3, 3) when it took hold

    @property
    def done(self) -> bool:
        """Whether every gesture has been played."""
        return self._index >= len(self.gestures)

    def add(self, gesture: Gesture) -> None:
        """Play `gesture` after the script's last one (at once if the script is over)."""
        if self.done:
            self._index = len(self.gestures) - 1
        self.gestures.append(gesture)

    @property
    def current(self) -> GestureRecord | None:
        """The gesture being played, if any."""
        return self.timeline[-1] if self.timeline and self.timeline[-1].end is None else None

    def step(self, time: float) -> None:
        """Advance to `time` [s]: move along the current keyframe, start the next when due.

        Once the script is over the tutor stands still: its servos hold the last targets.
        """
        if self.done:
            return
        while True:
            if not self._frames:
                if not self._next_gesture(time):
                    break
                continue
            frame = self._frames[0]
            if time - self._frame_start < frame.duration:
                self._move(frame, minimum_jerk((time - self._frame_start) / frame.duration))
                break
            self._move(frame, 1.0)
            self._arrive(frame)
            self._frames.pop(0)
            self._frame_start += frame.duration
            self._begin_frame()
        self.body.track(self.targets)

    # -- internals -----------------------------------------------------------------------

    def _next_gesture(self, time: float) -> bool:
        """Close the gesture that ended and plan the next one; False when the script is over."""
        if self.current is not None:
            self.current.end = time
        if self._index + 1 >= len(self.gestures):
            self._index = len(self.gestures)
            return False
        self._index += 1
        gesture = self.gestures[self._index]
        try:
            self._frames = gesture.plan(self.view, Style.draw(self.rng))
        except ValueError as error:
            raise TutorError(f"step {self._index + 1} ({gesture.kind}): {error}") from None
        self.timeline.append(GestureRecord(self._index, gesture.describe(), time))
        self._frame_start = time
        self._begin_frame()
        return True

    def _begin_frame(self) -> None:
        """Start the next keyframe: positions move from here; orientation modes take effect."""
        if self._frames:
            frame = self._frames[0]
            for side, mode in frame.orientations.items():
                self._orient(side, mode)
            for side, point in frame.points.items():
                self.targets.hands[side] = self.targets.hands[side] + self.body.grip(side, point)
            for side, goal in frame.hands.items():
                if isinstance(goal, Above):
                    here = self.targets.hands[side]
                    frame.hands[side] = np.array([here[0], here[1], max(goal.z, here[2] + goal.by)])
        self._from = self.targets.copy()

    def _orient(self, side: str, mode: HandOrientation) -> None:
        targets = self.targets
        targets.level_hands.pop(side, None)
        if isinstance(mode, Tilted):
            targets.hand_rotations.pop(side, None)
            if side not in targets.held_axes:
                targets.held_axes[side] = self.body.held_axis(side)
            return
        targets.held_axes.pop(side, None)
        if isinstance(mode, Level):
            targets.level_hands[side] = None if mode.fingers is None else np.asarray(mode.fingers)
        if isinstance(mode, (Free, Level)):
            targets.hand_rotations.pop(side, None)
        elif isinstance(mode, (Aligned, AsTaken, Hold)):
            targets.hand_rotations[side] = self.body.palm_rotation(side)

    def _move(self, frame: Keyframe, s: float) -> None:
        """Set the targets a fraction `s` (after the minimum-jerk profile) of the way through `frame`."""
        if frame.head is not None:
            self.targets.head = self._from.head + s * (frame.head - self._from.head)
        for side, goal in frame.hands.items():
            if isinstance(goal, Through):
                self.targets.hands[side] = goal.at(self._from.hands[side], s)
            else:
                self.targets.hands[side] = self._from.hands[side] + s * (goal - self._from.hands[side])
        for side, mode in frame.orientations.items():
            if isinstance(mode, (Aligned, AsTaken)):
                goal = np.array(mode.rotation) if isinstance(mode, Aligned) else self._taken[side]
                ends = Rotation.from_matrix(np.stack([self._from.hand_rotations[side], goal]))
                self.targets.hand_rotations[side] = Slerp([0.0, 1.0], ends)(s).as_matrix()
            elif isinstance(mode, Tilted):
                start = self._from.held_axes[side]
                goal = _rotation(np.asarray(mode.axis), mode.angle) @ np.array([0.0, 0.0, 1.0])
                turn = np.cross(start, goal)
                sin = float(np.linalg.norm(turn))
                if sin > 1e-9:
                    angle = np.arctan2(sin, float(start @ goal))
                    self.targets.held_axes[side] = _rotation(turn / sin, s * angle) @ start
                else:
                    self.targets.held_axes[side] = goal if s >= 1.0 else start

    def _arrive(self, frame: Keyframe) -> None:
        """Carry out the keyframe's events; a hand's target then switches between palm and held object."""
        world = self.world
        for event in frame.events:
            try:
                if isinstance(event, Fill):
                    count = world.refill(event.container)
                    self.say(f"(the world) {event.container} is refilled: {count} grains put back into it")
                    continue
                if isinstance(event, Set):
                    world.set_down(event.obj, event.at)
                    self.say(f"(the world) {event.obj} is set down at x = {event.at[0]:.2f}, y = {event.at[1]:.2f} m")
                    continue
                if isinstance(event, Grasp):
                    world.tutor_grasp(event.side, event.obj)
                    palm = world.tutor_site_pose(self.body.description.arm(event.side).palm).matrix()
                    self.body.hold(event.side, palm, world.object_pose(event.obj).matrix())
                    self._taken[event.side] = self.body.palm_rotation(event.side)
                elif isinstance(event, Release):
                    world.tutor_release(event.side)
                    self.body.release(event.side)
            except ValueError as error:
                raise TutorError(f"step {self._index + 1} ({self.gestures[self._index].kind}): {error}") from None
            self.targets.hands[event.side] = self.body.effectors().hands[event.side]
