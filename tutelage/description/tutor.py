"""The tutor's description: the human model file and the frames that matter.

The world moves the tutor's body from this file (MuJoCo) with inverse kinematics on
its Pinocchio model; the robot's mind keeps its own estimate of the tutor built from
the same file (the paper's tutor model, Sect. 3.2).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class TutorArm:
    """One arm of the tutor: its palm frame, shoulder frame, hand body and joints."""

    side: str
    palm: str
    shoulder: str
    hand_body: str
    joints: tuple[str, ...]


@dataclass(frozen=True)
class TutorDescription:
    """The human tutor's model.

    Names are those of the model file; the world's MuJoCo model carries them with the
    prefix `world_prefix` ("l_palm" is "tutor_l_palm" there).

    Attributes:
        mjcf_path: the one model file (MuJoCo and Pinocchio).
        head: the frame at the centre of the head.
        arms: the arms by the tutor's own side ("left", "right").
        base_position: where the tutor stands in the world, (x, y) [m]; the tutor faces -x.
        rest_posture: joint name -> angle [rad] of the relaxed standing pose.
        max_joint_speed: human joint speed limit [rad/s].
        skin_rgba: the colour of head and hands, which the robot's camera looks for.
    """

    mjcf_path: Path
    head: str
    arms: dict[str, TutorArm]
    base_position: tuple[float, float] = (0.98, 0.0)
    rest_posture: dict[str, float] = field(default_factory=dict)
    max_joint_speed: float = 2.5
    skin_rgba: tuple[float, float, float, float] = (0.87, 0.68, 0.55, 1.0)
    world_prefix: str = "tutor_"

    def arm(self, side: str) -> TutorArm:
        try:
            return self.arms[side]
        except KeyError:
            raise KeyError(f"the tutor has no {side!r} arm; arms are {sorted(self.arms)}") from None

    def rest_vector(self, joint_names: list[str]) -> np.ndarray:
        """The rest posture ordered like `joint_names`, shape (n,)."""
        return np.array([self.rest_posture.get(name, 0.0) for name in joint_names])

    def named_frames(self) -> list[str]:
        """The frames that must exist in the model file."""
        return [self.head] + [f for arm in self.arms.values() for f in (arm.palm, arm.shoulder, arm.hand_body)]

    def base_pose(self) -> np.ndarray:
        """The tutor's frame in the world, shape (4, 4): at `base_position`, facing -x."""
        pose = np.diag([-1.0, -1.0, 1.0, 1.0])
        pose[:2, 3] = self.base_position
        return pose


def _arm(side: str) -> TutorArm:
    s = side[0]
    joints = tuple(
        f"{s}_{j}" for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "forearm_roll", "wrist_pitch", "wrist_roll")
    )
    return TutorArm(side, f"{s}_palm", f"{s}_shoulder_site", f"{s}_hand", joints)


def builtin_tutor() -> TutorDescription:
    """The built-in tutor (`assets/tutor.xml`), standing across the table from the robot."""
    path = Path(str(resources.files("tutelage.description") / "assets" / "tutor.xml"))
    rest = {
        "l_shoulder_pitch": 0.12,
        "r_shoulder_pitch": 0.12,
        "l_shoulder_roll": 0.12,
        "r_shoulder_roll": -0.12,
        "l_elbow": -0.2,
        "r_elbow": -0.2,
        "neck_pitch": 0.35,
    }
    return TutorDescription(path, "head_center", {"left": _arm("left"), "right": _arm("right")}, rest_posture=rest)
