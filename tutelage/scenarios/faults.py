"""Faults the world injects into a reproduction (`tutelage run stacking --fault NAME`).

The robot meets a fault only through its senses; the world decides when it happens from
its own state (ground truth), never from the robot's mind, and draws what varies from
the run's seed:

    slip      the carried object drops out of the hand when it is `SLIP_SHARE` (40-60 %)
              of its carry along, horizontally from where the hand took it to the object
              it is carried to.
    move      the tutor, by hand, moves the object the carried one goes onto by
              `MOVE_DISTANCE` (5-10 cm) once the robot has taken hold of the carried one.
    blackout  the object sensors (tracker, camera) report nothing for `BLACKOUT_SECONDS`
              from when the carried object is `BLACKOUT_SHARE` of its carry along;
              proprioception (encoders, touch) goes on.

A fault is stepped by the session after every control period (`Fault.step`) and says
what it did and when (`Fault.as_dict`, the "fault" field of a run's result).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from tutelage.scenarios.gestures import Move
from tutelage.scenarios.tutor import ScriptedTutor
from tutelage.scenarios.world import World

FAULTS = ("none", "slip", "move", "blackout")
"""The values of `--fault`; "none" injects nothing."""
SLIP_SHARE = (0.4, 0.6)
"""How far along its carry [share] the held object slips (uniform, by the seed)."""
BLACKOUT_SHARE = (0.3, 0.5)
"""How far along its carry [share] the sensors go dark (uniform, by the seed)."""
BLACKOUT_SECONDS = 2.0
"""[s] how long the object sensors report nothing."""
MOVE_DISTANCE = (0.05, 0.10)
"""[m] how far the tutor moves the object the carried one goes onto (uniform, by the seed)."""
MOVE_GAP = 0.04
"""[m] the moved object keeps at least this gap to every other object's side, and to the table's edge."""


def carry_share(world: World, top: str, bottom: str, start: np.ndarray) -> float:
    """How far [share, 0 at `start`, 1 over `bottom`] object `top` is along its carry, horizontally.

    start: where `top`'s frame was when the robot took hold of it, world (3,).
    """
    here = world.object_pose(top).position[:2]
    goal = world.object_pose(bottom).position[:2]
    total = float(np.linalg.norm(goal - start[:2]))
    return 1.0 - float(np.linalg.norm(goal - here)) / total if total > 0.0 else 1.0


class Fault(ABC):
    """A fault in a run where the robot carries `top` onto `bottom`; `rng` draws what varies.

    Attributes:
        injected_at: [s] when the world injected it, or None (not yet, or never).
        details: what it did, JSON-ready.
    """

    name: str = "fault"

    def __init__(self, top: str, bottom: str, rng: np.random.Generator) -> None:
        self.top, self.bottom, self.rng = top, bottom, rng
        self.injected_at: float | None = None
        self.details: dict[str, Any] = {}
        self._taken_at: np.ndarray | None = None

    def step(self, world: World, tutor: ScriptedTutor | None) -> None:
        """Called after every control period: inject the fault when the world is in its moment."""
        if self.injected_at is not None:
            self.after(world)
            return
        holding = any(world.held_object(side) == self.top for side in world.robot.hands)
        if self._taken_at is None and holding:
            self._taken_at = world.object_pose(self.top).position.copy()
        if holding and self.due(carry_share(world, self.top, self.bottom, self._taken_at)):
            self.injected_at = world.time
            self.inject(world, tutor)

    @abstractmethod
    def due(self, share: float) -> bool:
        """Whether to inject now, `top` being `share` of its carry along (and held)."""

    @abstractmethod
    def inject(self, world: World, tutor: ScriptedTutor | None) -> None:
        """Do it."""

    def after(self, world: World) -> None:
        """Called after every control period once injected."""

    def as_dict(self) -> dict[str, Any]:
        """{"name", "injected_at" [s] or None, and the fault's details}."""
        at = None if self.injected_at is None else round(self.injected_at, 3)
        return {"name": self.name, "injected_at": at, **self.details}


class AtShare(Fault):
    """A fault that comes when the carried object is a drawn share of its carry along, within `shares`."""

    shares: tuple[float, float] = (0.0, 1.0)

    def __init__(self, top: str, bottom: str, rng: np.random.Generator) -> None:
        super().__init__(top, bottom, rng)
        self.share = float(rng.uniform(*self.shares))

    def due(self, share: float) -> bool:
        return share >= self.share


class Slip(AtShare):
    """The carried object drops out of the hand, `SLIP_SHARE` of its carry along."""

    name = "slip"
    shares = SLIP_SHARE

    def inject(self, world: World, tutor: ScriptedTutor | None) -> None:
        side = next(side for side in world.robot.hands if world.held_object(side) == self.top)
        world.slip(side)
        self.details = {"side": side, "share": round(self.share, 3),
                        "at": np.round(world.object_pose(self.top).position, 4).tolist()}

    def after(self, world: World) -> None:
        """Where the dropped object lies, and how tilted, until a hand takes it again."""
        if "taken_again_at" in self.details:
            return
        if any(world.held_object(side) == self.top for side in world.robot.hands):
            self.details["taken_again_at"] = round(world.time, 3)
            return
        pose = world.object_pose(self.top)
        self.details["lies_at"] = np.round(pose.position, 4).tolist()
        self.details["lies_tilted_deg"] = round(math.degrees(math.acos(min(1.0, pose.rotation[2, 2]))), 1)


class Blackout(AtShare):
    """The object sensors report nothing for `BLACKOUT_SECONDS`, from `BLACKOUT_SHARE` of the carry on."""

    name = "blackout"
    shares = BLACKOUT_SHARE

    def inject(self, world: World, tutor: ScriptedTutor | None) -> None:
        world.sensors_dark_until = world.time + BLACKOUT_SECONDS
        self.details = {"share": round(self.share, 3), "seconds": BLACKOUT_SECONDS,
                        "until": round(world.sensors_dark_until, 3)}


class TutorMove(Fault):
    """Once the robot holds `top`, the tutor moves `bottom` by `MOVE_DISTANCE`, by hand (a `Move` gesture).

    The direction is drawn too: the first of twelve, from a drawn angle on, that keeps
    `bottom` `MOVE_GAP` clear of every other object and of the table's edge, and does not
    take it farther from the robot (x does not grow).
    """

    name = "move"

    def __init__(self, top: str, bottom: str, rng: np.random.Generator) -> None:
        super().__init__(top, bottom, rng)
        self.distance = float(rng.uniform(*MOVE_DISTANCE))
        self.angle = float(rng.uniform(0.0, 2.0 * math.pi))
        self._from: np.ndarray | None = None

    def due(self, share: float) -> bool:
        return True  # as soon as the robot holds it

    def inject(self, world: World, tutor: ScriptedTutor | None) -> None:
        if tutor is None:
            raise ValueError("the move fault needs a tutor in the world: the tutor moves the object")
        self._from = world.object_pose(self.bottom).position.copy()
        goal = self.goal(world)
        tutor.add(Move(self.bottom, to=(round(float(goal[0]), 4), round(float(goal[1]), 4))))
        self.details = {"object": self.bottom, "distance_m": round(self.distance, 4),
                        "from": np.round(self._from, 4).tolist(), "to": np.round(goal, 4).tolist()}

    def after(self, world: World) -> None:
        """How far the object has moved so far, horizontally."""
        moved = world.object_pose(self.bottom).position - self._from
        self.details["moved_m"] = round(float(np.hypot(moved[0], moved[1])), 4)

    def goal(self, world: World) -> np.ndarray:
        """The table point (x, y) [m] the tutor moves `bottom` to.

        Raises:
            ValueError: if no direction keeps it clear (naming the object).
        """
        scene, here = world.scene, world.object_pose(self.bottom).position[:2]
        radius = _radius(world, self.bottom)
        table = scene.table
        low = np.asarray(table.center) - np.asarray(table.size) / 2.0 + radius + MOVE_GAP
        high = np.asarray(table.center) + np.asarray(table.size) / 2.0 - radius - MOVE_GAP
        others = [name for name in scene.objects if name not in (self.bottom, self.top)]
        for k in range(12):
            turn = self.angle + k * math.pi / 6.0
            direction = np.array([math.cos(turn), math.sin(turn)])
            if direction[0] > 1e-9:
                continue
            goal = here + self.distance * direction
            clear = all(np.linalg.norm(goal - world.object_pose(o).position[:2]) > radius + _radius(world, o) + MOVE_GAP
                        for o in others)
            if clear and np.all(goal >= low) and np.all(goal <= high):
                return goal
        raise ValueError(f"the tutor finds no place {self.distance * 100:.0f} cm from where {self.bottom!r} stands")


def _radius(world: World, name: str) -> float:
    """[m] the largest horizontal reach of object `name`'s proxy from its axis."""
    corners = world.scene.object(name).proxy.corners()
    return float(np.max(np.hypot(corners[:, 0], corners[:, 1])))


def make_fault(name: str, top: str, bottom: str, seed: int) -> Fault | None:
    """The fault `name` (one of `FAULTS`) for carrying `top` onto `bottom`, drawn from `seed`; None for "none".

    Raises:
        ValueError: for a name not in `FAULTS`.
    """
    kinds = {"slip": Slip, "move": TutorMove, "blackout": Blackout}
    if name == "none":
        return None
    if name not in kinds:
        raise ValueError(f"fault must be one of {', '.join(FAULTS)}, got {name!r}")
    return kinds[name](top, bottom, np.random.default_rng([seed, FAULTS.index(name)]))
