"""The tutor model: a human kinematic model fitted to the sensed head and hands (paper Sect. 3.2).

The 3-D positions of the tutor's head and hands, as sensors report them to the POM,
form a 9-D task that inverse kinematics projects onto the posture of a model of the
tutor's upper body (the same human model file the world's tutor is built from). Joint
limits and joint speed limits keep the model from moving unnaturally fast, so the
model filters the hands realistically while a sensor loses them (occlusion, a lost
marker): a part not seen for `stale` seconds drops out of the task, and the arm of an
unseen hand holds its posture until the hand is seen again; a seen arm's joints are
drawn weakly towards rest, which only settles its redundancy. The fitted posture is written back to the POM: `pom.tutor` and the
tree nodes "tutor.head", "tutor.left_hand", "tutor.right_hand", "tutor.left_shoulder"
and "tutor.right_shoulder".

Where the tutor stands is estimated once, from the first sight of the head: the
tutor is assumed to stand upright facing the robot. The kinematics (model, stance,
the IK of head and hands with human joint and speed limits) are
`tutelage.kinematics.tutor.TutorKinematics`, the same the world's tutor body moves by.
"""

from __future__ import annotations

import numpy as np

from tutelage.description.tutor import TutorDescription
from tutelage.kinematics.ik import Goal
from tutelage.kinematics.tasks import Posture
from tutelage.kinematics.tree import WORLD
from tutelage.kinematics.tutor import PARTS, TutorKinematics
from tutelage.memory.pom import PersistentObjectMemory, TutorState


class TutorModel:
    """Fits the robot's model of the tutor to the tutor percepts in the POM, once per control period.

    Args:
        pom: the memory holding the percepts; receives the fitted state.
        description: the human model.
        dt: the control period [s] (with the joint speed limit, it bounds each step).
        stale: a percept older than this [s] no longer drives the model.
    """

    def __init__(self, pom: PersistentObjectMemory, description: TutorDescription, dt: float, stale: float = 0.25) -> None:
        self.pom = pom
        self.description = description
        self.stale = stale
        self.kinematics = TutorKinematics(description, dt)
        model = self.kinematics.kinematics
        nv = model.nv
        arm_joints = {f"{side}_hand": [model.joint_index(j) for j in arm.joints] for side, arm in description.arms.items()}
        trunk = [i for i in range(nv) if all(i not in joints for joints in arm_joints.values())]
        # The trunk keeps upright unless the head is seen elsewhere; the arms go where the hands are.
        self._trunk = Goal(Posture(trunk, nv, name="tutor model trunk"), self.kinematics.rest[trunk], 0.3)
        self._arms = {hand: (joints, Posture(joints, nv, name=f"tutor model {hand.replace('_hand', '')} arm"))
                      for hand, joints in arm_joints.items()}
        self.base: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        """The fitted joint angles [rad], shape (nv,)."""
        return self.kinematics.q

    def update(self, time: float) -> TutorState | None:
        """One IK step towards the fresh percepts; writes and returns the tutor's state (None before the head is seen)."""
        fresh = {part: p.position for part, p in self.pom.tutor_percepts.items() if time - p.time <= self.stale}
        kinematics = self.kinematics
        if self.base is None:
            if "head" not in fresh:
                return None
            self.base = kinematics.stance_under(fresh["head"])
            kinematics.place(self.base)
            for part in PARTS:
                self.pom.tree.add(f"tutor.{part}", WORLD, np.eye(4))
        goals = [self._trunk, *self._arm_goals(fresh)]
        goals += [kinematics.part_goal(part, position) for part, position in fresh.items()]
        q = kinematics.step(goals)
        parts = {part: kinematics.world_position(kinematics.frame(part)) for part in PARTS}
        for part, position in parts.items():
            pose = np.eye(4)
            pose[:3, 3] = position
            self.pom.tree.set_world_pose(f"tutor.{part}", pose)
        state = TutorState(time, q.copy(), self.base.copy(), parts, frozenset(fresh))
        self.pom.tutor = state
        return state

    def _arm_goals(self, fresh: dict[str, np.ndarray]) -> list[Goal]:
        """Each arm's posture goal: weakly towards rest while its hand is seen, holding still while not."""
        rest, q = self.kinematics.rest, self.kinematics.q
        return [Goal(posture, rest[joints], 0.03) if hand in fresh else Goal(posture, q[joints].copy(), 1.0)
                for hand, (joints, posture) in self._arms.items()]
