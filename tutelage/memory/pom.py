"""The Persistent Object Memory (POM): the robot's picture of the world (paper Sect. 3.1).

One kinematic tree holds the robot's links, the predefined static elements (the table)
and every object a sensor has reported. Objects enter and move only through
`observe`, which sensors call; each object carries its description (shape, feature
points), the time of its last sensor update and the confidence of eq. (1) derived from
it. Body-schema operations (`attach`, `release`) re-parent an object in the tree.

Frame names: an object's frame is its name ("red"); its feature points are the nodes
"red.top", "red.center" and "red.bottom"; the robot's frames keep their model names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tutelage.description.objects import FEATURE_POINTS, ObjectDescription, Part
from tutelage.description.robot import RobotDescription
from tutelage.memory.kinematic_tree import WORLD, KinematicTree, RobotKinematics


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
class ObjectRecord:
    """What the POM knows of one object beyond its place in the tree."""

    description: ObjectDescription
    last_update: float
    holder: str | None = None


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

    # -- sensing -------------------------------------------------------------------------

    def set_joint_positions(self, q: np.ndarray, time: float) -> None:
        """Proprioception: the robot's measured joint angles [rad], shape (nv,)."""
        self.time = max(self.time, time)
        self.tree.update(q)

    def observe(self, name: str, pose: np.ndarray, time: float) -> None:
        """A sensor saw object `name` at world pose `pose`, shape (4, 4), at `time` [s].

        A new object enters the tree under the world frame, with its feature points. A
        known object keeps its parent (world, a hand or another object) and takes the
        observed pose relative to it.
        """
        self.time = max(self.time, time)
        if name not in self.objects:
            description = self._known(name)
            self.tree.add(name, WORLD, pose)
            for feature in FEATURE_POINTS:
                local = np.eye(4)
                local[:3, 3] = description.feature_point(feature)
                self.tree.add(feature_frame(name, feature), name, local)
            self.objects[name] = ObjectRecord(description, time)
            return
        self.tree.set_world_pose(name, pose)
        self.objects[name].last_update = time

    def confidence(self, name: str) -> float:
        """Confidence in object `name` now, eq. (1) of the time since its last update."""
        return confidence(self.time - self._record(name).last_update)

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

    def held_by(self, side: str) -> str | None:
        """The object the hand on `side` holds, or None."""
        return next((n for n, r in self.objects.items() if r.holder == side), None)

    # -- queries -------------------------------------------------------------------------

    def description(self, name: str) -> ObjectDescription:
        return self._record(name).description

    def pose(self, frame: str) -> np.ndarray:
        """World pose, shape (4, 4), of any frame: robot link, object, feature point."""
        return self.tree.pose(frame)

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
