"""The tutor's body in the world, moved by a human kinematic model (paper Sect. 3.2).

The tutor's joint servo targets come from inverse kinematics on its Pinocchio model
(built from the same file as its MuJoCo body) for the 9-D task of head and hand
positions, with human joint limits and joint speed limits, and a light pull towards a
relaxed posture. Gestures may add a hand's orientation: its fingers kept level
near the table, or its whole rotation held while it carries an object, so that the
object stays upright (or tilts, when pouring).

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
    """

    head: np.ndarray
    hands: dict[str, np.ndarray]
    hand_rotations: dict[str, np.ndarray] = field(default_factory=dict)
    level_hands: dict[str, np.ndarray | None] = field(default_factory=dict)

    def copy(self) -> EffectorTargets:
        return EffectorTargets(
            self.head.copy(),
            {s: p.copy() for s, p in self.hands.items()},
            {s: r.copy() for s, r in self.hand_rotations.items()},
            dict(self.level_hands),
        )


class TutorBody:
    """Drives the tutor's servos so that head and palms follow `EffectorTargets`.

    Args:
        world: the world whose tutor it moves.
        posture_weight: weight of the relaxed-posture task relative to the hands.
        head_weight: weight of the head's position relative to the hands (the head
            follows the body's lean; the hands must arrive).
    """

    def __init__(self, world: World, posture_weight: float = 0.03, head_weight: float = 0.3) -> None:
        self.world = world
        self.head_weight = head_weight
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
        self._holding: set[str] = set()
        for side, arm in self.description.arms.items():
            self.tree.add(f"hold.{side}", WORLD, np.eye(4))
            self._orientations[side] = Orientation(arm.palm, relative_to=f"hold.{side}")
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
        """The hand on `side` now holds an object: its world pose `obj` (4, 4) relative to the palm's `palm` (4, 4)."""
        self.release(side)
        self.tree.add(f"held.{side}", self.description.arm(side).palm, inverse(palm) @ obj)
        self._holding.add(side)

    def release(self, side: str) -> None:
        """The hand on `side` holds nothing any more."""
        if side in self._holding:
            self.tree.remove(f"held.{side}")
            self._holding.discard(side)

    def effectors(self) -> EffectorTargets:
        """Where head and hands (palm, or held object) are now, at the commanded posture, in the world."""
        world = self.kinematics.world_position
        hands = {side: world(self._hand_frame(side)) for side in self.description.arms}
        return EffectorTargets(world(self.description.head), hands)

    def _hand_frame(self, side: str) -> str:
        return f"held.{side}" if side in self._holding else self.description.arm(side).palm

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
                goals.append(Goal(Position(f"held.{side}"), kinematics.to_base(position)))
            else:
                goals.append(kinematics.part_goal(f"{side}_hand", position))
        to_base = inverse(kinematics.base)[:3, :3]
        for side, rotation in targets.hand_rotations.items():
            hold = np.eye(4)
            hold[:3, :3] = to_base @ rotation
            self.tree.set_world_pose(f"hold.{side}", hold)
            goals.append(Goal(self._orientations[side], np.zeros(3), weight=0.5))
        for side, fingers in targets.level_hands.items():
            if fingers is None:
                goals.append(Goal(self._levels[side], np.array([0.5 * np.pi]), weight=0.5))
            else:
                heading = to_base @ fingers
                goals.append(Goal(self._pointing[side], np.array([0.5 * np.pi, np.arctan2(heading[1], heading[0])]), 0.5))
        self.world.set_tutor_targets(kinematics.step(goals))
