"""One demonstration: the poses of the two linked objects L1, L2 over its samples.

A demonstration is expressed on linked objects (L1 the most salient, L2 the second),
never on object identities. Each object carries its own feature points top, center,
bottom in its own frame, because the objects may differ from one demonstration to
the next (a tall cup today, a short one tomorrow): that is what makes feature-point
task spaces generalise.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from tutelage.learning.validation import finite_array, increasing_times, moving, rotation_array

FEATURE_POINTS = ("top", "center", "bottom")
LINKED_OBJECTS = ("L1", "L2")


@dataclass(frozen=True, eq=False)
class ObjectTrack:
    """A linked object's poses over N samples and its feature points.

    positions: (N, 3) object-frame origin in the world frame, metres.
    rotations: (N, 3, 3) world-from-object rotation matrices.
    feature_points: "top", "center", "bottom" -> (3,) point in the object frame, metres.
    """

    positions: np.ndarray
    rotations: np.ndarray
    feature_points: Mapping[str, np.ndarray]

    def checked(self, name: str, count: int) -> ObjectTrack:
        """A copy with float arrays, validated for N = `count` samples; errors name `name`."""
        if not isinstance(self.feature_points, Mapping):
            raise ValueError(
                f"{name}.feature_points must map {list(FEATURE_POINTS)} to points, got {self.feature_points!r}"
            )
        missing = [p for p in FEATURE_POINTS if p not in self.feature_points]
        if missing:
            raise ValueError(f"{name}.feature_points lacks {missing}; expected keys {list(FEATURE_POINTS)}")
        return ObjectTrack(
            finite_array(f"{name}.positions", self.positions, (count, 3)),
            rotation_array(f"{name}.rotations", self.rotations, count),
            {p: finite_array(f"{name}.feature_points[{p!r}]", self.feature_points[p], (3,)) for p in FEATURE_POINTS},
        )

    def feature_trajectory(self, feature: str) -> np.ndarray:
        """(N, 3) world positions of one feature point over time."""
        return self.positions + self.rotations @ self.feature_points[feature]


@dataclass(frozen=True, eq=False)
class Demonstration:
    """times (N,) in seconds and the tracks of L1 and L2 over those N samples.

    Validated on construction: every error names the label and the field.
    """

    times: np.ndarray
    l1: ObjectTrack
    l2: ObjectTrack
    label: str = field(default="demonstration")

    def __post_init__(self) -> None:
        times = increasing_times(f"{self.label}: times", self.times)
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "l1", self.l1.checked(f"{self.label}: L1", times.size))
        object.__setattr__(self, "l2", self.l2.checked(f"{self.label}: L2", times.size))

    @property
    def duration(self) -> float:
        """Seconds from the first to the last sample."""
        return float(self.times[-1] - self.times[0])

    def track(self, linked_object: str) -> ObjectTrack:
        """The track of "L1" or "L2"."""
        if linked_object not in LINKED_OBJECTS:
            raise ValueError(f"linked object must be one of {LINKED_OBJECTS}, got {linked_object!r}")
        return self.l1 if linked_object == "L1" else self.l2

    def window(self, start: float, end: float, label: str | None = None) -> Demonstration:
        """The samples with start <= time <= end (e.g. one `Segment`) as a new demonstration."""
        keep = (self.times >= start) & (self.times <= end)
        if keep.sum() < 2:
            raise ValueError(f"{self.label}: window [{start}, {end}] s holds fewer than 2 samples")

        def cut(track: ObjectTrack) -> ObjectTrack:
            return ObjectTrack(track.positions[keep], track.rotations[keep], track.feature_points)

        return Demonstration(self.times[keep], cut(self.l1), cut(self.l2), label or self.label)

    def check_relative_motion(self, tolerance: float = 1e-6) -> None:
        """Raise ValueError if L1 never moves relative to L2 (a degenerate demonstration).

        Motion is the largest change of L1's origin in L2's frame (metres) or of their
        relative rotation matrix (dimensionless), compared with `tolerance`.
        """
        relative_rotation = np.einsum("nji,njk->nik", self.l2.rotations, self.l1.rotations)
        relative_position = np.einsum("nji,nj->ni", self.l2.rotations, self.l1.positions - self.l2.positions)
        pose = np.concatenate([relative_position, relative_rotation.reshape(-1, 9)], axis=1)
        moving(f"{self.label}: the pose of L1 relative to L2", pose, tolerance)
