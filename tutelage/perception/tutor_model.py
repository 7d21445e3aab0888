"""The tutor model: a human kinematic model fitted to the sensed head and hands (paper Sect. 3.2).

The 3-D positions of the tutor's head and hands, as sensors report them to the POM,
form a 9-D task that inverse kinematics projects onto the posture of a model of the
tutor's upper body (the same human model file the world's tutor is built from). Joint
limits and joint speed limits keep the model from moving unnaturally fast, so the
model filters the hands realistically while a sensor loses them (occlusion): a part
not seen for `stale` seconds drops out of the task and the model holds it where its
posture puts it. The fitted posture is written back to the POM: `pom.tutor` and the
tree nodes "tutor.head", "tutor.left_hand", "tutor.right_hand", "tutor.left_shoulder"
and "tutor.right_shoulder".

Where the tutor stands is estimated once, from the first sight of the head: the
tutor is assumed to stand upright facing the robot.
"""

from __future__ import annotations

import math

import numpy as np

from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal, NullSpaceIK
from tutelage.kinematics.limits import standard_limits
from tutelage.kinematics.tasks import Position, Posture
from tutelage.description.tutor import TutorDescription
from tutelage.kinematics.tree import WORLD, KinematicTree, RobotKinematics, inverse
from tutelage.memory.pom import PersistentObjectMemory, TutorState

PART_FRAMES = {"head": "head", "left_hand": "left", "right_hand": "right"}
NODES = ("head", "left_hand", "right_hand", "left_shoulder", "right_shoulder")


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
        self.kinematics = RobotKinematics(description)
        self.tree = KinematicTree(self.kinematics)
        self.ik = NullSpaceIK(dt, standard_limits(self.kinematics, description.max_joint_speed), damping=1e-3)
        self.q = description.rest_vector(self.kinematics.joint_names)
        self.configuration = Configuration(self.tree, self.q)
        nv = self.kinematics.nv
        arm_joints = {self.kinematics.joint_index(j) for arm in description.arms.values() for j in arm.joints}
        trunk = [i for i in range(nv) if i not in arm_joints]
        arms = sorted(arm_joints)
        # The trunk keeps upright unless the head is seen elsewhere; the arms go where the hands are.
        self._postures = [
            Goal(Posture(trunk, nv, name="tutor model trunk"), self.q[trunk], 0.3),
            Goal(Posture(arms, nv, name="tutor model arms"), self.q[arms], 0.03),
        ]
        self._tasks = {
            "head": Position(description.head),
            "left_hand": Position(description.arm("left").palm),
            "right_hand": Position(description.arm("right").palm),
        }
        self._frames = {
            "head": description.head,
            "left_hand": description.arm("left").palm,
            "right_hand": description.arm("right").palm,
            "left_shoulder": description.arm("left").shoulder,
            "right_shoulder": description.arm("right").shoulder,
        }
        self.base: np.ndarray | None = None

    def update(self, time: float) -> TutorState | None:
        """One IK step towards the fresh percepts; writes and returns the tutor's state (None before the head is seen)."""
        fresh = {part: p.position for part, p in self.pom.tutor_percepts.items() if time - p.time <= self.stale}
        if self.base is None:
            if "head" not in fresh:
                return None
            self.base = self._stance(fresh["head"])
            for node in NODES:
                self.pom.tree.add(f"tutor.{node}", WORLD, np.eye(4))
        to_base = inverse(self.base)
        goals = self._postures + [
            Goal(self._tasks[part], to_base[:3, :3] @ position + to_base[:3, 3])
            for part, position in fresh.items()
        ]
        self.q = self.ik.step(self.configuration, goals).q
        parts = {node: self.base[:3, :3] @ self.tree.position(frame) + self.base[:3, 3] for node, frame in self._frames.items()}
        for node, position in parts.items():
            pose = np.eye(4)
            pose[:3, 3] = position
            self.pom.tree.set_world_pose(f"tutor.{node}", pose)
        state = TutorState(time, self.q.copy(), self.base.copy(), parts, frozenset(fresh))
        self.pom.tutor = state
        return state

    def _stance(self, head: np.ndarray) -> np.ndarray:
        """Where the tutor stands, (4, 4): upright, facing the robot, under the seen head."""
        yaw = math.atan2(-head[1], -head[0])
        c, s = math.cos(yaw), math.sin(yaw)
        base = np.eye(4)
        base[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        self.tree.update(self.q)
        head_in_base = self.tree.position(self.description.head)
        base[:2, 3] = head[:2] - base[:2, :2] @ head_in_base[:2]
        return base
