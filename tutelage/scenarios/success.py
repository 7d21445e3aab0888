"""Physical success checks, read from the simulator's own state.

A stacking run succeeds only if, after the objects have settled and no hand holds
them, the top object's bottom is within 1 cm (horizontally) of the bottom object's top,
the top object is tilted less than 10 degrees, and it rests on the bottom object (their
geoms touch and the gap between the two feature points is below 5 mm).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from tutelage.scenarios.world import World


@dataclass(frozen=True)
class StackingOutcome:
    """What the simulator says of a stacking attempt (lengths in metres, angles in degrees)."""

    success: bool
    horizontal_error: float
    vertical_gap: float
    tilt_deg: float
    bottom_tilt_deg: float
    touching: bool
    held: bool
    settled: bool

    def as_dict(self) -> dict[str, float | bool]:
        return asdict(self)


def _tilt_deg(world: World, name: str) -> float:
    z = world.object_pose(name).rotation[:, 2]
    return math.degrees(math.acos(float(np.clip(z[2], -1.0, 1.0))))


def check_stacking(
    world: World,
    top: str,
    bottom: str,
    max_horizontal: float = 0.01,
    max_tilt_deg: float = 10.0,
    max_gap: float = 0.005,
    max_speed: float = 0.01,
) -> StackingOutcome:
    """Judge from the simulator whether `top` rests on `bottom` as required."""
    top_bottom = world.feature_point(top, "bottom")
    bottom_top = world.feature_point(bottom, "top")
    horizontal = float(np.hypot(*(top_bottom - bottom_top)[:2]))
    gap = float(abs(top_bottom[2] - bottom_top[2]))
    tilt = _tilt_deg(world, top)
    touching = world.in_contact(top, bottom)
    held = any(world.held_object(side) in (top, bottom) for side in world.robot.hands)
    settled = all(np.linalg.norm(world.object_velocity(n)[:3]) < max_speed for n in (top, bottom))
    success = (
        horizontal <= max_horizontal and tilt <= max_tilt_deg and gap <= max_gap and touching and not held and settled
    )
    return StackingOutcome(success, horizontal, gap, tilt, _tilt_deg(world, bottom), touching, held, settled)
