"""Seeded, human-like demonstrations of the paper's two experiments, on plain arrays.

For tests, benchmarks and examples of the learning layer, which must run without a
simulator. Each demonstration varies like a human tutor's: other objects (heights),
other start positions, its own duration and speed profile (a random monotonic time
warp of a minimum-jerk movement), a few millimetres of placement error and tracker
noise (1.5 mm, 0.5 degrees). The tutor stands across the table (world +x), so the object
to stack starts on that side. Objects are cylinders with their frame at the centre,
`top`/`bottom` on the axis at +-height/2; the table top is at z = TABLE_HEIGHT.

- stacking (section 6.1): L1 is lifted and put with its bottom on L2's top.
- pouring (section 6.2): the bottle L1 is carried so that its top (the opening) is
  held just above the glass L2's top while tilted about the camera axis (world x),
  then put back.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from tutelage.learning.demonstration import Demonstration, ObjectTrack

TABLE_HEIGHT = 0.8  # m
RATE = 100.0  # Hz
POSITION_NOISE = 0.0015  # m
ROTATION_NOISE = np.deg2rad(0.5)  # rad
YAW_SPREAD = np.deg2rad(5.0)  # rad; a tracker reports an upright cylinder's frame about world-aligned


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    """The minimum-jerk profile 10u^3 - 15u^4 + 6u^5 on u in [0, 1] (clipped outside)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def _phase(u: np.ndarray, start: float, end: float) -> np.ndarray:
    return minimum_jerk((u - start) / (end - start))


def _about(axis: str, angles: np.ndarray) -> Rotation:
    """Rotations (N) by angles (N,) radians about one world axis "x", "y" or "z"."""
    return Rotation.from_euler(axis, np.asarray(angles, dtype=float)[:, None])


def _cylinder(height: float) -> dict[str, np.ndarray]:
    return {"top": np.array([0, 0, height / 2]), "center": np.zeros(3), "bottom": np.array([0, 0, -height / 2])}


def _clock(rng: np.random.Generator, duration_range: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Sample times (N,) and the tutor's warped movement phase u (N,) in [0, 1]."""
    duration = rng.uniform(*duration_range)
    times = np.arange(0.0, duration, 1.0 / RATE)
    u = (times / times[-1]) ** rng.uniform(0.8, 1.25)
    return times, u + rng.uniform(-0.5, 0.5) * np.sin(2.0 * np.pi * u) / (2.0 * np.pi)


def _track(rng: np.random.Generator, centres: np.ndarray, rotations: Rotation, height: float) -> ObjectTrack:
    """An object track as a tracker reports it: centres (N, 3) and rotations with noise."""
    noisy_rotations = Rotation.from_rotvec(rng.normal(0.0, ROTATION_NOISE, (len(centres), 3))) * rotations
    noisy_centres = centres + rng.normal(0.0, POSITION_NOISE, centres.shape)
    return ObjectTrack(noisy_centres, noisy_rotations.as_matrix(), _cylinder(height))


def _stacking(rng: np.random.Generator) -> tuple[np.ndarray, ObjectTrack, ObjectTrack]:
    """One stacking demonstration: times, L1 (moved) and L2 (base)."""
    times, u = _clock(rng, (1.6, 2.6))
    h1, h2 = rng.uniform(0.05, 0.18), rng.uniform(0.04, 0.22)
    base = np.array([rng.uniform(0.35, 0.55), rng.uniform(-0.15, 0.15), TABLE_HEIGHT + h2 / 2])
    heading = rng.uniform(-0.8, 0.8)
    start = base + rng.uniform(0.18, 0.30) * np.array([np.cos(heading), np.sin(heading), 0.0])
    start[2] = TABLE_HEIGHT + h1 / 2
    goal = base + np.array([*rng.normal(0.0, 0.003, 2), (h1 + h2) / 2 + rng.normal(0.0, 0.0015)])
    s = minimum_jerk(u)[:, None]
    lift = rng.uniform(0.06, 0.14) * 4.0 * s * (1.0 - s) * np.array([0, 0, 1])
    yaw0, turn = rng.normal(0.0, YAW_SPREAD), rng.normal(0.0, 2 * YAW_SPREAD)
    l1 = _track(rng, start + (goal - start) * s + lift, _about("z", yaw0 + turn * s[:, 0]), h1)
    l2 = _track(rng, np.tile(base, (times.size, 1)), _about("z", np.full(times.size, rng.normal(0.0, YAW_SPREAD))), h2)
    return times, l1, l2


def _pouring(rng: np.random.Generator, bottle_height: float | None) -> tuple[np.ndarray, ObjectTrack, ObjectTrack]:
    """One pouring demonstration: times, the bottle L1 and the glass L2."""
    times, u = _clock(rng, (2.5, 4.0))
    hb, hg = rng.uniform(0.20, 0.32), rng.uniform(0.07, 0.16)
    hb = hb if bottle_height is None else bottle_height
    glass = np.array([rng.uniform(0.35, 0.55), rng.uniform(-0.2, 0.0), TABLE_HEIGHT + hg / 2])
    glass_top = glass + np.array([0, 0, hg / 2])
    rest_top = glass + np.array([rng.normal(0, 0.02), rng.uniform(0.22, 0.30), 0.0])
    rest_top[2] = TABLE_HEIGHT + hb
    pour_top = glass_top + np.array([*rng.normal(0.0, 0.004, 2), 0.03 + rng.normal(0.0, 0.003)])
    out, back = _phase(u, 0.0, 0.4)[:, None], _phase(u, 0.7, 1.0)[:, None]
    tops = rest_top + (pour_top - rest_top) * out + (rest_top - pour_top) * back
    tops[:, 2] += rng.uniform(0.03, 0.08) * np.sin(np.pi * out[:, 0]) ** 2 * (1.0 - back[:, 0])
    tilt = rng.uniform(np.deg2rad(95), np.deg2rad(120)) * (_phase(u, 0.2, 0.45) - _phase(u, 0.65, 0.9))
    bottle_rotation = _about("x", tilt) * _about("z", np.full(u.size, rng.normal(0.0, YAW_SPREAD)))
    centres = tops - bottle_rotation.apply(np.array([0, 0, hb / 2]))
    l1 = _track(rng, centres, bottle_rotation, hb)
    l2 = _track(rng, np.tile(glass, (times.size, 1)), _about("z", np.full(u.size, rng.normal(0.0, YAW_SPREAD))), hg)
    return times, l1, l2


def stacking_demonstrations(count: int, rng: np.random.Generator) -> list[Demonstration]:
    """`count` demonstrations of putting L1's bottom onto L2's top, labelled stacking-1, ..."""
    return [Demonstration(*_stacking(rng), f"stacking-{k + 1}") for k in range(count)]


def pouring_demonstrations(
    count: int, rng: np.random.Generator, bottle_height: float | None = None
) -> list[Demonstration]:
    """`count` demonstrations of pouring from the bottle L1 into the glass L2, labelled pouring-1, ...

    Each pours from a bottle of its own height, or from the one bottle `bottle_height` [m] high.
    """
    return [Demonstration(*_pouring(rng, bottle_height), f"pouring-{k + 1}") for k in range(count)]
