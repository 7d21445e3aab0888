"""Movement segmentation by hand-object correlation, equations (3)-(7) of Mühlig et al. 2012.

For a hand and an object the correlation

    f = 1/2 g(|p1 - p2|) + 1/2 h(v1, v2)                              (3)
    g(d) = zeta(c1 (d - c2))                                           (4)
    h(v1, v2) = alpha(v1, v2) zeta(c3 (|v1 - v2| - c4))                (5)
    alpha(v1, v2) = zeta(c5 (|v1| - c6)) zeta(c7 (|v2| - c8))           (6)
    v_i = v_ia + w_i x r_i                                             (7)

is evaluated at every sample, with zeta the logistic sigmoid of eq. (1). p1, p2 are
the closest points of the hand and object shapes (computed by coal on the shapes of
`tutelage.description.shapes`: spheres and capsules, the paper's swept-sphere volumes,
and cylinders and boxes; clipped at zero distance when the shapes interpenetrate, as a
grasping hand does); r_i = p_i - (origin of body i), and
v_ia, w_i are the smoothed linear and angular velocities of body i
(`tutelage.learning.velocity`). Using the velocities of the closest points rather
than of the body origins makes the result independent of the shapes: a hand turning
a stick moves its grasp point with the stick even though the stick's centre moves
much faster (Fig. 4).

f is about 0 far away or at rest apart, about 0.5 near but still, and tends to 1 when
hand and object move together. A segment (one demonstration) starts when f rises to
`start_threshold` and ends when it falls below `end_threshold` (hysteresis).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
from scipy.special import expit

from tutelage.description.shapes import Shape, require_shape, to_coal
from tutelage.learning.validation import finite_array, increasing_times, positive, rotation_array
from tutelage.learning.velocity import body_velocities


@dataclass(frozen=True)
class SegmentationParams:
    """The eight constants of eqs. (4)-(6), the two thresholds and the smoothing.

    Odd constants are steepnesses, even ones are thresholds (SI units). The defaults
    are tuned for a tutor at table scale tracked at 50-200 Hz with a few millimetres
    of noise: "near" means within about 3 cm, "moving" above about 8 cm/s, and "moving
    together" a closest-point velocity difference below about 10 cm/s.
    """

    c1: float = -200.0  # 1/m; negative so that g -> 1 as the distance falls below c2
    c2: float = 0.03  # m
    c3: float = -40.0  # s/m; negative so that h -> 1 as |v1 - v2| falls below c4
    c4: float = 0.10  # m/s
    c5: float = 60.0  # s/m, hand speed gate
    c6: float = 0.08  # m/s
    c7: float = 60.0  # s/m, object speed gate
    c8: float = 0.08  # m/s
    start_threshold: float = 0.8
    end_threshold: float = 0.6  # above 0.5, so that a hand resting at the object ends the segment
    velocity_window: float = 0.2  # s, width of the local fit that differentiates the poses
    min_duration: float = 0.3  # s, shorter segments are discarded as blips

    def __post_init__(self) -> None:
        if not 0.0 < self.end_threshold < self.start_threshold < 1.0:
            raise ValueError(
                "thresholds must satisfy 0 < end_threshold < start_threshold < 1, got "
                f"start_threshold={self.start_threshold}, end_threshold={self.end_threshold}"
            )
        positive("velocity_window", self.velocity_window)
        if self.min_duration < 0:
            raise ValueError(f"min_duration must be >= 0 s, got {self.min_duration}")


@dataclass(frozen=True, eq=False)
class BodyTrack:
    """A named hand or object: its shape and its poses over the stream's N samples.

    positions: (N, 3) body origin in the world frame, metres.
    rotations: (N, 3, 3) world-from-body rotation matrices.
    """

    name: str
    shape: Shape
    positions: np.ndarray
    rotations: np.ndarray


@dataclass(frozen=True)
class Segment:
    """One demonstration: from `start` to `end` (s), `hand` manipulated `object`."""

    start: float
    end: float
    hand: str
    object: str


@dataclass(frozen=True, eq=False)
class Correlation:
    """Eq. (3) along a stream, with its inputs: all arrays have N rows.

    f: (N,) correlation; distance: (N,) closest-point distance in metres (0 when the
    shapes touch or overlap); hand_velocity, object_velocity: (N, 3) world-frame
    velocities (m/s) of the closest points, eq. (7).
    """

    f: np.ndarray
    distance: np.ndarray
    hand_velocity: np.ndarray
    object_velocity: np.ndarray


def correlation(
    distance: np.ndarray, v1: np.ndarray, v2: np.ndarray, params: SegmentationParams = SegmentationParams()
) -> np.ndarray:
    """Eqs. (3)-(6): f for distances (N,) and closest-point velocities v1, v2 (N, 3) -> (N,)."""
    p = params
    distance, v1, v2 = (np.asarray(a, dtype=float) for a in (distance, v1, v2))
    g = expit(p.c1 * (distance - p.c2))
    alpha = expit(p.c5 * (np.linalg.norm(v1, axis=-1) - p.c6)) * expit(p.c7 * (np.linalg.norm(v2, axis=-1) - p.c8))
    h = alpha * expit(p.c3 * (np.linalg.norm(v1 - v2, axis=-1) - p.c4))
    return 0.5 * g + 0.5 * h


def _checked_track(track: BodyTrack, count: int) -> tuple[np.ndarray, np.ndarray, coal.ShapeBase]:
    positions = finite_array(f"{track.name}.positions", track.positions, (count, 3))
    rotations = rotation_array(f"{track.name}.rotations", track.rotations, count)
    return positions, rotations, to_coal(require_shape(track.shape, f"{track.name}.shape"))


def closest_points(times: np.ndarray, first: BodyTrack, second: BodyTrack) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of two tracked shapes at every sample, by coal.

    Returns (distance (N,), points on `first` (N, 3), points on `second` (N, 3)) in the
    world frame; the distance is negative (coal's penetration depth) when they overlap.
    """
    count = increasing_times("times", times).size
    pos1, rot1, geom1 = _checked_track(first, count)
    pos2, rot2, geom2 = _checked_track(second, count)
    request = coal.DistanceRequest()
    distance = np.empty(count)
    points1 = np.empty((count, 3))
    points2 = np.empty((count, 3))
    for i in range(count):
        result = coal.DistanceResult()
        distance[i] = coal.distance(
            geom1, coal.Transform3s(rot1[i], pos1[i]), geom2, coal.Transform3s(rot2[i], pos2[i]), request, result
        )
        points1[i] = result.getNearestPoint1()
        points2[i] = result.getNearestPoint2()
    return distance, points1, points2


def point_velocity(track: BodyTrack, times: np.ndarray, points: np.ndarray, window: float) -> np.ndarray:
    """Eq. (7): world velocity (N, 3) of the body-fixed points `points` (N, 3) of `track`."""
    linear, angular = body_velocities(times, track.positions, track.rotations, window)
    return linear + np.cross(angular, points - np.asarray(track.positions, dtype=float))


def hand_object_correlation(
    times: np.ndarray, hand: BodyTrack, obj: BodyTrack, params: SegmentationParams = SegmentationParams()
) -> Correlation:
    """Eqs. (3)-(7) along a stream of N samples for one hand and one object."""
    distance, hand_points, object_points = closest_points(times, hand, obj)
    hand_velocity = point_velocity(hand, times, hand_points, params.velocity_window)
    object_velocity = point_velocity(obj, times, object_points, params.velocity_window)
    distance = np.maximum(distance, 0.0)
    f = correlation(distance, hand_velocity, object_velocity, params)
    return Correlation(f, distance, hand_velocity, object_velocity)


def threshold_segments(
    times: np.ndarray, f: np.ndarray, params: SegmentationParams = SegmentationParams()
) -> list[tuple[float, float]]:
    """(start, end) times where f rises to the start threshold and later falls below the end one.

    A segment still open at the end of the stream is not reported (the demonstration
    has not finished); segments shorter than `params.min_duration` are dropped.
    """
    times = increasing_times("times", times)
    f = finite_array("f", f, (times.size,))
    segments = []
    start = None
    for i, value in enumerate(f):
        if start is None and value >= params.start_threshold:
            start = i
        elif start is not None and value < params.end_threshold:
            if times[i] - times[start] >= params.min_duration:
                segments.append((float(times[start]), float(times[i])))
            start = None
    return segments


def segment(
    times: np.ndarray,
    hands: Sequence[BodyTrack],
    objects: Sequence[BodyTrack],
    params: SegmentationParams = SegmentationParams(),
) -> list[Segment]:
    """Segment a stream into demonstrations, for every hand-object pair, sorted by start time."""
    found = []
    for hand in hands:
        for obj in objects:
            f = hand_object_correlation(times, hand, obj, params).f
            found.extend(
                Segment(start, end, hand.name, obj.name) for start, end in threshold_segments(times, f, params)
            )
    return sorted(found, key=lambda s: (s.start, s.hand, s.object))
