"""The Persistent Object Memory (POM): the robot's picture of the world (paper Sect. 3.1).

One kinematic tree holds the robot's links, the predefined static elements (the table),
every object a sensor has reported and the tutor. It shows only what was sensed: the
robot's joint angles come from its encoders (`set_joint_positions`), never from the
controller, which commands a configuration of its own that mirrors this tree's nodes
(`tutelage.kinematics.configuration`). Objects enter and move only through
`observe`, which sensors call; positions pass a median and a low-pass filter; each
object carries its description (shape, feature points), the time of its last sensor
update and the confidence of eq. (1) derived from it. Body-schema operations
(`attach`, `release`) re-parent an object in the tree; while the robot holds an
object, the body schema carries it and sensor reports only refresh its confidence
(the paper freezes the scene while the robot acts). The tutor's sensed head and hands
are kept as percepts for the tutor model (`tutelage.perception.tutor_model`), which
writes the tutor's estimated posture back as `tutor`. Linked objects L1, L2, ... are
bindings to object names, set by the attention system.

Frame names: an object's frame is its name ("red"); its feature points are the nodes
"red.top", "red.center" and "red.bottom"; the robot's frames keep their model names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tutelage.description.objects import FEATURE_POINTS, ObjectDescription, Part
from tutelage.description.robot import RobotDescription
from tutelage.memory.filters import MedianLowPass
from tutelage.kinematics.rotations import rotation_vector_matrix
from tutelage.kinematics.tree import WORLD, KinematicTree, RobotKinematics

REAPPEARANCE_GAP = 0.25
"""An object unseen for longer than this [s] restarts its filter where it is seen again: the
readings before the gap (a lost marker, missed camera frames) say where it was, not where
it is, and a median over them would hold it back there."""
GRIP_RISE = 0.01
"""[m] a covering tutor hand that rises this far above its lowest point has gripped what it covers."""
MISS_GAP = 0.25
"""Misses further apart than this [s] are separate stretches (a sensor saw it covered in between)."""


def without_spin(pose: np.ndarray) -> np.ndarray:
    """`pose` (4, 4) with its rotation reduced to the shortest turn taking the world's z axis onto its own.

    That is the frame an object symmetric about its z axis has: its axis as observed,
    no spin about it. Upright, it is the world's orientation.

    The turn is about e_z x z = (-z_y, z_x, 0) by atan2(|e_z x z|, z_z), in plain floats
    (`rotation_vector_matrix`: scipy's matrix, bit for bit); the loop calls this for every
    observation of an axisymmetric object.
    """
    zx, zy, zz = float(pose[0, 2]), float(pose[1, 2]), float(pose[2, 2])
    sin = math.sqrt(zy * zy + zx * zx)
    if sin > 1e-12:
        angle = math.atan2(sin, zz)
        turn = (-zy / sin * angle, zx / sin * angle, 0.0)
    else:
        turn = (math.pi if zz < 0.0 else 0.0, 0.0, 0.0)  # upright, or upside down: half a turn about x
    out = pose.copy()
    out[:3, :3] = rotation_vector_matrix(*turn)
    return out


def confidence(age: float, a: float = -2.0, b: float = 15.0) -> float:
    """Confidence of a percept `age` seconds after its last sensor update, eq. (1).

    With the paper's a = -2, b = 15 it stays near 1 for about 5 s and is almost 0 after 10 s.
    """
    return 1.0 / (1.0 + math.exp(-(a * age + b)))


@dataclass(frozen=True)
class StaticElement:
    """A predefined fixed element of the scene (e.g. the table): a shape at a world pose."""

    name: str
    part: Part
    pose: np.ndarray


@dataclass
class TutorCarry:
    """An unseen object taken to move with a tutor's hand (`PersistentObjectMemory.carried_by_tutor`).

    Attributes:
        side: the hand's side.
        start: the object's world pose (4, 4) when the cover began.
        grip: the hand's world position (3,) where it gripped (its lowest so far, until `gripped`).
        gripped: the hand has risen `GRIP_RISE` above `grip`: the grip is fixed.
    """

    side: str
    start: np.ndarray
    grip: np.ndarray
    gripped: bool = False


@dataclass
class ObjectRecord:
    """What the POM knows of one object beyond its place in the tree."""

    description: ObjectDescription
    last_update: float
    holder: str | None = None
    filter: MedianLowPass = field(default_factory=MedianLowPass)
    missed_since: float | None = None
    last_missed: float | None = None
    last_covered: float | None = None
    carry: TutorCarry | None = None


@dataclass(frozen=True)
class Percept:
    """A sensed position of a part of the tutor: world position (3,) [m] at `time` [s]."""

    position: np.ndarray
    time: float


@dataclass
class TutorState:
    """The tutor as the tutor model estimates it.

    Attributes:
        time: when it was last updated [s].
        q: the tutor model's joint angles [rad], ordered like its model's joints.
        base: the tutor's frame in the world, shape (4, 4).
        parts: world positions (3,) of "head", "left_hand", "right_hand",
            "left_shoulder", "right_shoulder".
        seen: the parts a sensor reported at the last update.
    """

    time: float
    q: np.ndarray
    base: np.ndarray
    parts: dict[str, np.ndarray]
    seen: frozenset[str]


TUTOR_PARTS = ("head", "left_hand", "right_hand")


def feature_frame(name: str, feature: str) -> str:
    """Frame name of an object's feature point, e.g. ("red", "top") -> "red.top"."""
    return f"{name}.{feature}"


class PersistentObjectMemory:
    """The robot's one tree of itself and the objects it knows of.

    Args:
        robot: the robot's description; its links enter the tree from the model file.
        known_objects: descriptions of the objects the robot may come to see (the
            predefined shape information of the paper); an object enters the tree only
            when a sensor first reports it.
        static: fixed elements known in advance, such as the table.
    """

    def __init__(
        self,
        robot: RobotDescription,
        known_objects: dict[str, ObjectDescription],
        static: list[StaticElement] = (),
    ) -> None:
        self.robot = RobotKinematics(robot)
        self.tree = KinematicTree(self.robot)
        self.known_objects = dict(known_objects)
        self.static = {element.name: element for element in static}
        for element in static:
            self.tree.add(element.name, WORLD, element.pose)
        self.objects: dict[str, ObjectRecord] = {}
        self.time = 0.0
        self.tutor_percepts: dict[str, Percept] = {}
        self.tutor: TutorState | None = None
        self.linked: dict[str, str | None] = {}

    # -- sensing -------------------------------------------------------------------------

    def set_joint_positions(self, q: np.ndarray, time: float) -> None:
        """Proprioception: the robot's measured joint angles [rad], shape (nv,); the only writer of the tree's q."""
        self.time = max(self.time, time)
        self.tree.update(q)

    def observe(self, name: str, pose: np.ndarray, time: float) -> None:
        """A sensor saw object `name` at world pose `pose`, shape (4, 4), at `time` [s].

        A new object enters the tree under the world frame, with its feature points. A
        known object keeps its parent (world, a hand or another object) and takes the
        observed pose relative to it. An axisymmetric object's spin is dropped
        (`without_spin`): a marker stuck on a glass at any angle, or a camera, reports a
        spin the glass does not have, and a relation expressed in its frame would turn
        with it.
        """
        self.time = max(self.time, time)
        description = self._known(name)
        if description.axisymmetric:
            pose = without_spin(pose)
        if name not in self.objects:
            self.tree.add(name, WORLD, pose)
            for feature in FEATURE_POINTS:
                local = np.eye(4)
                local[:3, 3] = description.feature_point(feature)
                self.tree.add(feature_frame(name, feature), name, local)
            self.objects[name] = ObjectRecord(description, time)
            self.objects[name].filter(pose[:3, 3], time)
            return
        record = self.objects[name]
        if time - record.last_update > REAPPEARANCE_GAP or record.carry is not None:
            record.filter.reset()
        record.last_update = time
        record.carry = None
        record.missed_since = record.last_missed = None
        if record.holder is not None:
            return
        steadied = pose.copy()
        steadied[:3, 3] = record.filter(pose[:3, 3], time)
        self.tree.set_world_pose(name, steadied)

    def missed(self, name: str, time: float) -> None:
        """A sensor looked for object `name` where it should show and did not find it (hidden)."""
        self.time = max(self.time, time)
        record = self.objects.get(name)
        if record is None:
            return
        if record.last_missed is None or time - record.last_missed > MISS_GAP:
            record.missed_since = time
        record.last_missed = time

    def covered(self, name: str, time: float) -> None:
        """A sensor looked where object `name` is and saw something else in front of it (a hand,
        an arm, another object): it is unseen for a reason the sensor knows, not missed."""
        self.time = max(self.time, time)
        record = self.objects.get(name)
        if record is not None:
            record.last_covered = time

    def is_covered(self, name: str) -> bool:
        """Whether a sensor saw something in front of object `name` within the last `MISS_GAP` seconds."""
        record = self._record(name)
        return record.last_covered is not None and self.time - record.last_covered <= MISS_GAP

    def carried_by_tutor(self, name: str, side: str, time: float) -> None:
        """A sensor cannot see object `name` because the tutor's hand on `side` covers it while handling it.

        The object is taken to move with that hand (the scene model's filter for
        occlusion) until a sensor sees it again. The hand grips where it stops coming
        down (its lowest point before it first rises by `GRIP_RISE`): from there the
        object moves as the hand does; before, it stays where it was. It never sinks
        into the table. Its confidence is not refreshed.
        """
        self.time = max(self.time, time)
        record = self._record(name)
        if self.tutor is None or record.holder is not None:
            return
        hand = self.tutor.parts[f"{side}_hand"]
        if record.carry is None or record.carry.side != side:
            record.carry = TutorCarry(side, self.pose(name), hand.copy())
        carry = record.carry
        carry.gripped = carry.gripped or hand[2] > carry.grip[2] + GRIP_RISE
        if not carry.gripped and hand[2] <= carry.grip[2]:
            carry.grip = hand.copy()
        pose = carry.start.copy()
        pose[:3, 3] += hand - carry.grip
        corners = record.description.proxy.corners() @ pose[:3, :3].T + pose[:3, 3]  # (n, 3) world
        pose[2, 3] += max(0.0, self._floor_under(pose[:3, 3]) - float(corners[:, 2].min()))
        self.tree.set_world_pose(name, pose)

    def carrier(self, name: str) -> str | None:
        """The side of the tutor's hand that is taken to carry object `name` unseen, or None."""
        carry = self._record(name).carry
        return None if carry is None else carry.side

    def unseen_for(self, name: str) -> float:
        """How long [s] sensors have been missing object `name` without a break.

        0 while it is seen, or merely out of view or covered (no sensor reported it
        missed for `MISS_GAP`).
        """
        record = self._record(name)
        if record.last_missed is None or self.time - record.last_missed > MISS_GAP:
            return 0.0
        return self.time - record.missed_since

    def observe_tutor(self, parts: dict[str, np.ndarray], time: float) -> None:
        """A sensor saw parts of the tutor ("head", "left_hand", "right_hand") at world positions (3,)."""
        self.time = max(self.time, time)
        for part, position in parts.items():
            if part not in TUTOR_PARTS:
                raise KeyError(f"unknown tutor part {part!r}; parts are {list(TUTOR_PARTS)}")
            self.tutor_percepts[part] = Percept(np.asarray(position, dtype=float), time)

    def confidence(self, name: str) -> float:
        """Confidence in object `name` now, eq. (1) of the time since its last update."""
        return confidence(self.time - self._record(name).last_update)

    # -- linked objects ------------------------------------------------------------------

    def bind(self, linked: dict[str, str | None]) -> None:
        """Set the linked objects, e.g. {"L1": "red", "L2": None} (None: bound to the world)."""
        for name in linked.values():
            if name is not None:
                self._record(name)
        self.linked = dict(linked)

    def resolve(self, frame: str) -> str:
        """A frame named on linked objects as a tree frame: "L1.bottom" -> "red.bottom" (or "world")."""
        role, _, feature = frame.partition(".")
        if role not in self.linked:
            return frame
        name = self.linked[role]
        if name is None:
            return WORLD
        return feature_frame(name, feature) if feature else name

    # -- body schema ---------------------------------------------------------------------

    def attach(self, name: str, to: str) -> None:
        """Body schema: object `name` becomes a child of the hand on side `to`, keeping its pose.

        Raises:
            KeyError: for an object not in memory or a side the robot has no hand on.
            ValueError: if that object is already held, by this or the other hand.
        """
        record = self._record(name)
        hand = self.robot.description.hand(to)
        if record.holder is not None:
            raise ValueError(f"cannot attach {name!r} to the {to} hand: the {record.holder} hand already holds it")
        held = self.held_by(to)
        if held is not None:
            raise ValueError(f"cannot attach {name!r} to the {to} hand: it already holds {held!r}")
        self.tree.reparent(name, hand.grasp_frame)
        record.holder = to

    def release(self, name: str, onto: str = WORLD) -> None:
        """Body schema: object `name` leaves its hand and becomes a child of `onto` (world or an object)."""
        record = self._record(name)
        if onto != WORLD:
            self._record(onto)
        self.tree.reparent(name, onto)
        record.holder = None

    def holder(self, name: str) -> str | None:
        """The side of the hand that holds object `name`, or None."""
        return self._record(name).holder

    def resting_on(self, name: str) -> list[str]:
        """The objects released onto object `name`: they stand loose on it, children of it in the tree."""
        return [child for child in self.tree.children(name) if child in self.objects]

    def highest_point(self) -> float:
        """World height [m] of the highest point of any object in memory, from their bounding proxies."""
        tops = []
        for name, record in self.objects.items():
            corners = record.description.proxy.corners()
            pose = self.pose(name)
            tops.append(float(np.max(corners @ pose[2, :3] + pose[2, 3])))
        return max(tops, default=-math.inf)

    def held_by(self, side: str) -> str | None:
        """The object the hand on `side` holds, or None."""
        return next((n for n, r in self.objects.items() if r.holder == side), None)

    # -- queries -------------------------------------------------------------------------

    def description(self, name: str) -> ObjectDescription:
        return self._record(name).description

    def pose(self, frame: str) -> np.ndarray:
        """World pose, shape (4, 4), of any frame: robot link, object, feature point."""
        return self.tree.pose(frame)

    def _floor_under(self, point: np.ndarray) -> float:
        """World height [m] of the highest top of a static box (the table) under `point` (3,), or -inf."""
        tops = [-math.inf]
        for element in self.static.values():
            if element.part.shape.kind != "box":
                continue
            local = element.pose[:3, :3].T @ (point - element.pose[:3, 3])
            half = np.asarray(element.part.shape.size)
            if np.all(np.abs(local[:2]) <= half[:2]):
                tops.append(float(element.pose[2, 3] + abs(element.pose[2, :3]) @ half))
        return max(tops)

    def _record(self, name: str) -> ObjectRecord:
        try:
            return self.objects[name]
        except KeyError:
            raise KeyError(f"no object {name!r} in the Persistent Object Memory; it holds {sorted(self.objects)}") from None

    def _known(self, name: str) -> ObjectDescription:
        try:
            return self.known_objects[name]
        except KeyError:
            raise KeyError(f"a sensor reported {name!r}, which is not among the known objects {sorted(self.known_objects)}") from None
