"""The task-space pool of section 4.2: relations between two linked objects' feature points.

A positional task space `La.p@Lb.q` is the position of feature point p of linked object
La expressed in the frame located at feature point q of Lb and oriented as Lb's frame:

    x(t) = R_b(t)^T (p_a(t) + R_a(t) f_a,p - p_b(t) - R_b(t) f_b,q)        (3,) metres

For L1, L2 and the feature points top/center/bottom there are 3 x 3 x 2 = 18 of them
(both directions, as the paper includes both reference frames). Optionally the pool
holds the single orientation angle of footnote 1, `La.angle@Lb`: the signed angle
(radians, about the camera's viewing axis) from Lb's up axis (local z) to La's, both
projected onto the image plane, unwrapped over time. It is the tilt a camera sees,
as when a bottle is tipped over a glass.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.learning.demonstration import FEATURE_POINTS, LINKED_OBJECTS, Demonstration
from tutelage.learning.validation import finite_array, positive

#: Default camera viewing axis in the world frame: the robot looks along +x at the tutor.
CAMERA_AXIS = (1.0, 0.0, 0.0)


@dataclass(frozen=True)
class TaskSpace:
    """One relation of the pool: the feature point (or tilt) of `point_object` in a frame of `frame_object`.

    `frame_feature` is None for an angle space.
    """

    point_object: str
    point_feature: str
    frame_object: str
    frame_feature: str | None

    def __post_init__(self) -> None:
        if {self.point_object, self.frame_object} != set(LINKED_OBJECTS):
            raise ValueError(f"a task space relates {LINKED_OBJECTS[0]} and {LINKED_OBJECTS[1]}, got {self.name!r}")
        angle = self.point_feature == "angle" and self.frame_feature is None
        if not angle and (self.point_feature not in FEATURE_POINTS or self.frame_feature not in FEATURE_POINTS):
            raise ValueError(f"feature points must be among {FEATURE_POINTS}, got {self.name!r}")

    @property
    def is_angle(self) -> bool:
        return self.frame_feature is None

    @property
    def dimension(self) -> int:
        """3 for a position, 1 for an angle."""
        return 1 if self.is_angle else 3

    @property
    def name(self) -> str:
        """e.g. "L1.bottom@L2.top" or "L1.angle@L2"."""
        if self.is_angle:
            return f"{self.point_object}.angle@{self.frame_object}"
        return f"{self.point_object}.{self.point_feature}@{self.frame_object}.{self.frame_feature}"

    @property
    def mirror(self) -> TaskSpace:
        """The same relation seen from the other object: L1.bottom@L2.top -> L2.top@L1.bottom."""
        if self.is_angle:
            return TaskSpace(self.frame_object, "angle", self.point_object, None)
        return TaskSpace(self.frame_object, self.frame_feature, self.point_object, self.point_feature)

    @classmethod
    def parse(cls, name: str) -> TaskSpace:
        """The task space called `name` ("L1.bottom@L2.top", "L2.angle@L1", ...)."""
        expected = f"task space name must look like 'L1.bottom@L2.top' or 'L1.angle@L2', got {name!r}"
        try:
            point, frame = name.split("@")
            point_object, point_feature = point.split(".")
        except ValueError:
            raise ValueError(expected) from None
        frame_parts = frame.split(".")
        if point_feature == "angle" and len(frame_parts) == 1:
            return cls(point_object, "angle", frame_parts[0], None)
        if len(frame_parts) != 2:
            raise ValueError(expected)
        return cls(point_object, point_feature, frame_parts[0], frame_parts[1])


def task_space_pool(include_angle: bool = False) -> tuple[TaskSpace, ...]:
    """The 18 positional spaces (L1 in L2's frames first), then optionally the 2 angle spaces."""
    spaces = [
        TaskSpace(point_object, a, frame_object, b)
        for point_object, frame_object in (LINKED_OBJECTS, LINKED_OBJECTS[::-1])
        for a in FEATURE_POINTS
        for b in FEATURE_POINTS
    ]
    if include_angle:
        spaces += [TaskSpace(p, "angle", f, None) for p, f in (LINKED_OBJECTS, LINKED_OBJECTS[::-1])]
    return tuple(spaces)


def _tilt_angle(point_up: np.ndarray, frame_up: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Signed angle (N,) about `axis` from `frame_up` to `point_up` (N, 3), projected, unwrapped."""
    u = point_up - np.outer(point_up @ axis, axis)
    w = frame_up - np.outer(frame_up @ axis, axis)
    return np.unwrap(np.arctan2(np.cross(w, u) @ axis, np.einsum("ni,ni->n", w, u)))


def project(demonstration: Demonstration, space: TaskSpace, camera_axis: Sequence[float] = CAMERA_AXIS) -> np.ndarray:
    """Project a demonstration into one task space: (N, 3) metres or (N, 1) radians."""
    point = demonstration.track(space.point_object)
    frame = demonstration.track(space.frame_object)
    if space.is_angle:
        axis = finite_array("camera_axis", camera_axis, (3,))
        axis = axis / positive("the length of camera_axis", float(np.linalg.norm(axis)))
        return _tilt_angle(point.rotations[:, :, 2], frame.rotations[:, :, 2], axis)[:, None]
    offset = point.feature_trajectory(space.point_feature) - frame.feature_trajectory(space.frame_feature)
    return np.einsum("nji,nj->ni", frame.rotations, offset)


def project_pool(
    demonstrations: Sequence[Demonstration],
    spaces: Sequence[TaskSpace],
    camera_axis: Sequence[float] = CAMERA_AXIS,
) -> dict[str, list[np.ndarray]]:
    """Every demonstration projected into every space: name -> list of (N_i, dimension)."""
    return {space.name: [project(d, space, camera_axis) for d in demonstrations] for space in spaces}
