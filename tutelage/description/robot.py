"""The robot's description: its model file and the names of the frames that matter.

The world (MuJoCo) and the robot's mind (Pinocchio) load the *same* MJCF file; this
module only names what both need to find in it, so that another robot model can
replace the built-in humanoid by writing one file and one `RobotDescription`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class HandDescription:
    """One hand of the robot.

    Attributes:
        side: "left" or "right".
        body: the MJCF body that carries the hand (welded to a grasped object).
        grasp_frame: the MJCF site of the grasp frame: x along the fingers, y the grasp
            axis (parallel to a grasped cylinder's axis), z the palm normal.
        arm_joints: the joints of the arm that carries this hand, shoulder to wrist.
        grasp_axis_up: +1 if the grasp axis y points up in a natural side grasp (thumb
            up), -1 if it points down; mirrored hands differ in sign.
        shoulder_body: the body whose origin is the shoulder (approach directions are
            chosen from it).
        palm_clearance: the distance [m] the grasp frame keeps from the surface of a
            grasped object.
    """

    side: str
    body: str
    grasp_frame: str
    arm_joints: tuple[str, ...]
    grasp_axis_up: int
    shoulder_body: str
    palm_clearance: float = 0.004


@dataclass(frozen=True)
class HeadDescription:
    """The pan/tilt head and its RGB-D camera.

    Attributes:
        pan_joint, tilt_joint: joint names.
        camera: the MJCF camera used for rendering.
        optical_frame: the MJCF site at the camera, z forward, x right, y down.
        fovy_deg: the camera's vertical field of view [deg], as in the model file.
    """

    pan_joint: str
    tilt_joint: str
    camera: str
    optical_frame: str
    fovy_deg: float = 80.0


@dataclass(frozen=True)
class RobotDescription:
    """Everything the world and the mind need to know about a robot.

    Attributes:
        mjcf_path: the robot's one model file, read by MuJoCo and by Pinocchio.
        hands: the hands by side ("left", "right").
        head: the head and camera.
        rest_posture: joint name -> angle [rad] of the resting pose; missing joints rest
            at 0.
        max_joint_speed: joint speed limit [rad/s], the same for every joint.
    """

    mjcf_path: Path
    hands: dict[str, HandDescription]
    head: HeadDescription
    rest_posture: dict[str, float] = field(default_factory=dict)
    max_joint_speed: float = 1.5

    def hand(self, side: str) -> HandDescription:
        """The hand on `side`; a clear error for anything but a known side."""
        try:
            return self.hands[side]
        except KeyError:
            raise KeyError(f"robot has no hand {side!r}; hands are {sorted(self.hands)}") from None

    def rest_vector(self, joint_names: list[str]) -> np.ndarray:
        """The rest posture as a vector ordered like `joint_names`, shape (n,)."""
        return np.array([self.rest_posture.get(name, 0.0) for name in joint_names])

    def named_frames(self) -> list[str]:
        """The frames that must exist in the model file."""
        hands = [f for hand in self.hands.values() for f in (hand.grasp_frame, hand.body, hand.shoulder_body)]
        return hands + [self.head.optical_frame]


def _arm(prefix: str) -> tuple[str, ...]:
    return tuple(
        f"{prefix}_{j}"
        for j in (
            "shoulder_pitch",
            "shoulder_roll",
            "shoulder_yaw",
            "elbow",
            "wrist_yaw",
            "wrist_pitch",
            "wrist_roll",
        )
    )


def builtin_humanoid() -> RobotDescription:
    """The built-in upper-body humanoid (`assets/humanoid.xml`): 16 joints."""
    path = Path(str(resources.files("tutelage.description") / "assets" / "humanoid.xml"))
    rest = {"head_tilt": 0.75}
    for side, sign in (("l", 1.0), ("r", -1.0)):
        rest |= {f"{side}_shoulder_pitch": 0.15, f"{side}_shoulder_roll": sign * 0.4, f"{side}_elbow": -2.2, f"{side}_wrist_pitch": 0.5}
    return RobotDescription(
        mjcf_path=path,
        hands={
            "left": HandDescription("left", "l_hand", "l_grasp", _arm("l"), +1, "l_shoulder_pitch_link"),
            "right": HandDescription("right", "r_hand", "r_grasp", _arm("r"), -1, "r_shoulder_pitch_link"),
        },
        head=HeadDescription("head_pan", "head_tilt", "head_camera", "head_camera_optical"),
        rest_posture=rest,
    )
