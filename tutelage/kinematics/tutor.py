"""The tutor's kinematics: a human model, where it stands, and the IK of its head and hands (paper Sect. 3.2).

Two users fit the same human model of a `TutorDescription`, and share no state:

- the world's tutor body (`tutelage.scenarios.tutor_body`) drives the tutor's servos
  so that head and palms follow a gesture script;
- the robot's tutor model (`tutelage.perception.tutor_model`) fits its estimate of the
  tutor to the head and hands its sensors report.

Both solve eq. (13) on a configuration of their own, with the human joint limits of
the model file and the human joint speed limit, for the 9-D task of head and hand
positions. The model's frame is the tutor's *base*: on the floor where the tutor
stands, z up, x pointing the way the tutor faces. Targets are given in the world frame
and expressed in the base here.

The tutor's parts are named as the robot's memory names them: "head", "left_hand",
"right_hand", "left_shoulder", "right_shoulder".
"""

from __future__ import annotations

import math

import numpy as np

from tutelage.description.tutor import TutorDescription
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal, NullSpaceIK
from tutelage.kinematics.limits import standard_limits
from tutelage.kinematics.tasks import Position
from tutelage.kinematics.tree import KinematicTree, RobotKinematics, inverse

#: The parts of the tutor the robot's memory keeps.
PARTS = ("head", "left_hand", "right_hand", "left_shoulder", "right_shoulder")


class TutorKinematics:
    """The human model of `description` at a base pose in the world, with its IK.

    Args:
        description: the human model.
        dt: the control period [s]; with the joint speed limit it bounds each step.
        q: the initial joint angles [rad], shape (nv,); the rest posture if None.
        base: where the tutor stands, world-from-base (4, 4); the description's
            `base_pose()` if None.

    Attributes:
        kinematics: the model (joint names and order are the model file's).
        configuration: joint angles and the tree at them; only `step` moves it.
        ik: the null-space IK with the human joint limits and speed limit.
        base: world-from-base (4, 4).
    """

    def __init__(
        self, description: TutorDescription, dt: float, q: np.ndarray | None = None, base: np.ndarray | None = None
    ) -> None:
        self.description = description
        self.kinematics = RobotKinematics(description)
        self.rest = description.rest_vector(self.kinematics.joint_names)
        self.configuration = Configuration(KinematicTree(self.kinematics), self.rest if q is None else q)
        self.ik = NullSpaceIK(dt, standard_limits(self.kinematics, description.max_joint_speed), damping=1e-3)
        self.place(description.base_pose() if base is None else base)
        self._frames = {"head": description.head}
        for side, arm in description.arms.items():
            self._frames[f"{side}_hand"] = arm.palm
            self._frames[f"{side}_shoulder"] = arm.shoulder
        self._tasks = {part: Position(self._frames[part]) for part in ("head", "left_hand", "right_hand")}

    @property
    def tree(self) -> KinematicTree:
        """The model's tree at the configuration's joint angles (in the base frame)."""
        return self.configuration.tree

    @property
    def q(self) -> np.ndarray:
        """The joint angles [rad], shape (nv,)."""
        return self.configuration.q

    def frame(self, part: str) -> str:
        """The model file's frame of a part ("head", "left_hand" = the left palm, "right_shoulder", ...)."""
        try:
            return self._frames[part]
        except KeyError:
            raise KeyError(f"the tutor has no part {part!r}; parts are {sorted(self._frames)}") from None

    def place(self, base: np.ndarray) -> None:
        """Stand the tutor at `base`, world-from-base (4, 4)."""
        self.base = np.array(base, dtype=float)
        self._to_base = inverse(self.base)

    def stance_under(self, head: np.ndarray) -> np.ndarray:
        """The base (4, 4) of a tutor standing upright under the world point `head` (3,), facing the world origin.

        The head's height is the model's at its current posture; only `head`'s x and y
        are used.
        """
        yaw = math.atan2(-head[1], -head[0])
        c, s = math.cos(yaw), math.sin(yaw)
        base = np.eye(4)
        base[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        head_in_base = self.tree.position(self.description.head)
        base[:2, 3] = head[:2] - base[:2, :2] @ head_in_base[:2]
        return base

    def to_base(self, point: np.ndarray) -> np.ndarray:
        """A world point (3,) in the base frame, (3,)."""
        return self._to_base[:3, :3] @ point + self._to_base[:3, 3]

    def world_position(self, frame: str) -> np.ndarray:
        """World position (3,) of a frame of the model at the configuration's joint angles."""
        return self.base[:3, :3] @ self.tree.position(frame) + self.base[:3, 3]

    def world_rotation(self, frame: str) -> np.ndarray:
        """World rotation (3, 3) of a frame of the model at the configuration's joint angles."""
        return self.base[:3, :3] @ self.tree.pose(frame)[:3, :3]

    def part_goal(self, part: str, position: np.ndarray, weight: float = 1.0) -> Goal:
        """Head ("head") or palm ("left_hand", "right_hand") at the world point `position` (3,)."""
        if part not in self._tasks:
            raise KeyError(f"the tutor's IK moves {sorted(self._tasks)}, not {part!r}")
        return Goal(self._tasks[part], self.to_base(position), weight)

    def step(self, goals: list[Goal]) -> np.ndarray:
        """One IK step of the configuration towards `goals`; the new joint angles [rad], (nv,)."""
        return self.ik.step(self.configuration, goals).q
