"""The tutor's body in the world, moved by a human kinematic model (paper Sect. 3.2).

The tutor's joint servo targets come from inverse kinematics on its Pinocchio model
(built from the same file as its MuJoCo body) for the 9-D task of head and hand
positions, with human joint limits and joint speed limits, and a light pull towards a
relaxed posture. Gestures may add a hand's orientation: its fingers kept level
near the table, or its whole rotation held while it carries an object, so that the
object stays upright. While pouring, only the held container's axis is prescribed (its
spin about that axis is left to the arm, which then stays clear of its joint limits),
the hand's target is a point of the container (its mouth), and that point's position
weighs more than the axis: a mouth a few centimetres off spills, a few degrees of tilt
do not.

The kinematics (model, stance, the IK of head and hands with human joint and speed
limits) are `tutelage.kinematics.tutor.TutorKinematics`, the same the robot's tutor
model fits to what it senses; the two share no state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tutelage.kinematics.ik import Goal
from tutelage.kinematics.tasks import Inclination, Orientation, Polar, Position, Posture
from tutelage.kinematics.tree import WORLD, inverse
from tutelage.kinematics.tutor import TutorKinematics
from tutelage.scenarios.world import World


@dataclass
class EffectorTargets:
    """Where the tutor's head and palms should be, in the world frame.

    Attributes:
        head: head centre, shape (3,).
        hands: by side ("left", "right"), shape (3,) each: the palm centre, or the held
            object's frame while that hand holds an object.
        hand_rotations: by side, the world rotation (3, 3) a hand must keep (while it
            holds something); absent when the hand's orientation is not prescribed.
        level_hands: by side, hands whose fingers must stay level (horizontal), with the
            world direction (3,) the fingers should point in, or None for any.
        held_axes: by side, the world unit direction (3,) the held object's z axis must
            point in, its spin about it free (pouring); instead of a hand rotation.
    """

    head: np.ndarray
    hands: dict[str, np.ndarray]
    hand_rotations: dict[str, np.ndarray] = field(default_factory=dict)
    level_hands: dict[str, np.ndarray | None] = field(default_factory=dict)
    held_axes: dict[str, np.ndarray] = field(default_factory=dict)

    def copy(self) -> EffectorTargets:
        return EffectorTargets(
            self.head.copy(),
            {s: p.copy() for s, p in self.hands.items()},
            {s: r.copy() for s, r in self.hand_rotations.items()},
            dict(self.level_hands),
            {s: a.copy() for s, a in self.held_axes.items()},
        )


class TutorBody:
    """Drives the tutor's servos so that head and palms follow `EffectorTargets`.

    Args:
        world: the world whose tutor it moves.
        posture_weight: weight of the relaxed-posture task relative to the hands.
        head_weight: weight of the head's position relative to the hands (the head
            follows the body's lean; the hands must arrive).
        pour_weight: weight [1/m] of a held point's position while the held object's
            axis is prescribed, against the axis's weight `AXIS_WEIGHT` [1/rad]: 1 cm
            of the point counts as much as `pour_weight / AXIS_WEIGHT` cm-radians.
    """

    AXIS_WEIGHT = 0.5
    """Weight of a prescribed hand rotation or held axis [1/rad], relative to a hand position's 1 [1/m]."""

    def __init__(self, world: World, posture_weight: float = 0.03, head_weight: float = 0.3, pour_weight: float = 8.0) -> None:
        self.world = world
        self.head_weight = head_weight
        self.pour_weight = pour_weight
        if world.tutor is None:
            raise ValueError("the world has no tutor to move")
        self.description = world.tutor
        dt = world.substeps * world.model.opt.timestep
        self.kinematics = TutorKinematics(self.description, dt, world.tutor_joint_positions())
        if self.kinematics.kinematics.joint_names != world.tutor_servos.joint_names:
            raise ValueError("the tutor's Pinocchio and MuJoCo joints differ in order")
        self.tree = self.kinematics.tree
        nv = self.kinematics.kinematics.nv
        self._posture = Goal(Posture(list(range(nv)), nv, name="tutor rest posture"), self.kinematics.rest, posture_weight)
        self._orientations = {}
        self._levels = {}
        self._pointing = {}
        self._axes = {}
        self._holding: dict[str, np.ndarray] = {}
        for side, arm in self.description.arms.items():
            self.tree.add(f"hold.{side}", WORLD, np.eye(4))
            self._orientations[side] = Orientation(arm.palm, relative_to=f"hold.{side}")
            self._axes[side] = Inclination(f"held.{side}", (0.0, 0.0, 1.0), relative_to=f"hold.{side}")
            self._levels[side] = Inclination(arm.palm, (0.0, 0.0, -1.0))
            self._pointing[side] = Polar(arm.palm, (0.0, 0.0, -1.0))

    @property
    def base(self) -> np.ndarray:
        """Where the tutor stands: world-from-base (4, 4)."""
        return self.kinematics.base

    @property
    def q(self) -> np.ndarray:
        """The commanded joint angles [rad], shape (nv,)."""
        return self.kinematics.q

    def hold(self, side: str, palm: np.ndarray, obj: np.ndarray) -> None:
        """The hand on `side` now holds an object: its world pose `obj` (4, 4) relative to the palm's `palm` (4, 4).

        The hand's target is then the object's frame, until `grip` names another point.
        """
        self.release(side)
        self.tree.add(f"held.{side}", self.description.arm(side).palm, inverse(palm) @ obj)
        self.tree.add(f"grip.{side}", f"held.{side}", np.eye(4))
        self._holding[side] = np.zeros(3)

    def grip(self, side: str, point: np.ndarray) -> np.ndarray:
        """From now on the hand's target on `side` places the held object's `point` (object frame, (3,)).

        Returns how far [m] (world, (3,)) the new point lies from the old one at the
        commanded posture: add it to a target given for the old point.
        """
        if side not in self._holding:
            raise ValueError(f"the tutor's {side} hand holds nothing whose point it could place")
        rotation = self.kinematics.world_rotation(f"held.{side}")
        shift = rotation @ (np.asarray(point, dtype=float) - self._holding[side])
        local = np.eye(4)
        local[:3, 3] = point
        self.tree.remove(f"grip.{side}")
        self.tree.add(f"grip.{side}", f"held.{side}", local)
        self._holding[side] = np.array(point, dtype=float)
        return shift

    def held_axis(self, side: str) -> np.ndarray:
        """World direction (3,) of the z axis of the object held on `side`, at the commanded posture."""
        return self.kinematics.world_rotation(f"held.{side}")[:, 2].copy()

    def release(self, side: str) -> None:
        """The hand on `side` holds nothing any more."""
        if side in self._holding:
            self.tree.remove(f"held.{side}")
            del self._holding[side]

    def effectors(self) -> EffectorTargets:
        """Where head and hands (palm, or held object) are now, at the commanded posture, in the world."""
        world = self.kinematics.world_position
        hands = {side: world(self._hand_frame(side)) for side in self.description.arms}
        return EffectorTargets(world(self.description.head), hands)

    def _hand_frame(self, side: str) -> str:
        return f"grip.{side}" if side in self._holding else self.description.arm(side).palm

    def palm_rotation(self, side: str) -> np.ndarray:
        """World rotation (3, 3) of the palm on `side` at the commanded posture."""
        return self.kinematics.world_rotation(self.description.arm(side).palm)

    def shoulder(self, side: str) -> np.ndarray:
        """World position (3,) of the shoulder on `side` at the commanded posture."""
        return self.kinematics.world_position(self.description.arm(side).shoulder)

    def track(self, targets: EffectorTargets) -> None:
        """One control period of IK towards `targets`; sends the joint targets to the servos."""
        kinematics = self.kinematics
        goals = [self._posture, kinematics.part_goal("head", targets.head, self.head_weight)]
        for side, position in targets.hands.items():
            if side in self._holding:
                weight = self.pour_weight if side in targets.held_axes else 1.0
                goals.append(Goal(Position(f"grip.{side}"), kinematics.to_base(position), weight))
            else:
                goals.append(kinematics.part_goal(f"{side}_hand", position))
        to_base = inverse(kinematics.base)[:3, :3]
        for side, rotation in targets.hand_rotations.items():
            hold = np.eye(4)
            hold[:3, :3] = to_base @ rotation
            self.tree.set_world_pose(f"hold.{side}", hold)
            goals.append(Goal(self._orientations[side], np.zeros(3), self.AXIS_WEIGHT))
        for side, axis in targets.held_axes.items():
            self.tree.set_world_pose(f"hold.{side}", _frame_along(to_base @ axis))
            goals.append(Goal(self._axes[side], np.zeros(1), self.AXIS_WEIGHT))
        for side, fingers in targets.level_hands.items():
            if fingers is None:
                goals.append(Goal(self._levels[side], np.array([0.5 * np.pi]), self.AXIS_WEIGHT))
            else:
                heading = to_base @ fingers
                goals.append(Goal(self._pointing[side], np.array([0.5 * np.pi, np.arctan2(heading[1], heading[0])]), self.AXIS_WEIGHT))
        self.world.set_tutor_targets(kinematics.step(goals))


def _frame_along(z: np.ndarray) -> np.ndarray:
    """A pose (4, 4) at the origin whose z axis is the unit vector `z` (3,)."""
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    return pose
