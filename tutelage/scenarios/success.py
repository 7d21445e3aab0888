"""Physical success checks, read from the simulator's own state.

A stacking run succeeds only if, after the objects have settled and no hand holds
them, the top object's bottom is within 1 cm (horizontally) of the bottom object's top,
the top object is tilted less than 10 degrees, and it rests on the bottom object (their
geoms touch and the gap between the two feature points is below 5 mm).

A pouring run succeeds only if, once everything has settled and no hand holds the
bottle, at least 90 % of the grains the bottle held lie inside the glass, the glass is
still upright (tilted less than 10 degrees) and the bottle stands upright on the table.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from tutelage.scenarios.world import World


UPRIGHT_DEG = 10.0
"""[deg] the most an object may tilt and still count as upright."""
SETTLED_SPEED = 0.01
"""[m/s] slower than this, an object has settled."""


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
    max_tilt_deg: float = UPRIGHT_DEG,
    max_gap: float = 0.005,
    max_speed: float = SETTLED_SPEED,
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


@dataclass(frozen=True)
class PouringOutcome:
    """What the simulator says of a pouring attempt (angles in degrees)."""

    success: bool
    grains_in_glass: int
    grains_in_bottle: int
    grains_spilled: int
    glass_tilt_deg: float
    bottle_tilt_deg: float
    bottle_on_table: bool
    held: bool
    settled: bool

    def as_dict(self) -> dict[str, float | bool | int]:
        return asdict(self)


def check_pouring(world: World, bottle: str, glass: str, min_share: float = 0.9) -> PouringOutcome:
    """Judge from the simulator whether the grains `bottle` held at the start are in `glass` as required."""
    total = world.scene.contents.get(bottle, 0)
    if total == 0:
        raise ValueError(f"{bottle!r} held no grains at the start: there is nothing to judge a pouring by")
    inside, left = world.grains_in(glass), world.grains_in(bottle)
    glass_tilt, bottle_tilt = _tilt_deg(world, glass), _tilt_deg(world, bottle)
    on_table = world.in_contact(bottle, "table")
    held = any(world.held_object(side) == bottle for side in world.robot.hands)
    settled = all(np.linalg.norm(world.object_velocity(n)[:3]) < SETTLED_SPEED for n in (bottle, glass))
    success = (inside >= math.ceil(min_share * total) and glass_tilt <= UPRIGHT_DEG and bottle_tilt <= UPRIGHT_DEG
               and on_table and not held and settled)
    return PouringOutcome(success, inside, left, total - inside - left, glass_tilt, bottle_tilt, on_table, held, settled)
