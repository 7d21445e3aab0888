"""Scene descriptions: a table and the objects standing on it, placed by a seed.

A scene is data. `scene_from_dict` reads it from a scenario file's tables (the format is
documented in the README); `stacking_scene` and friends build the built-in ones. Every
object stands upright on the table at a position drawn from its region with the seed,
so the same seed always gives the same scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tutelage.description.objects import CATALOGUE, ObjectDescription, bottle, box, cylinder, glass, object_from_dict


@dataclass(frozen=True)
class Table:
    """A fixed table: top centre (x, y) [m], full size (x, y) [m] and top height [m]."""

    center: tuple[float, float] = (0.53, 0.0)
    size: tuple[float, float] = (0.62, 1.3)
    height: float = 0.72


@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle on the table top [m] from which a position is drawn."""

    x: tuple[float, float]
    y: tuple[float, float]

    def sample(self, rng: np.random.Generator) -> tuple[float, float]:
        return float(rng.uniform(*self.x)), float(rng.uniform(*self.y))


@dataclass(frozen=True)
class Placement:
    """Where an object stands: table position (x, y) [m] and yaw about z [rad]."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class SceneDescription:
    """A table with objects on it.

    Attributes:
        table: the table.
        objects: the objects by name.
        placements: where each object (by name) stands at the start.
        seed: the seed the placements were drawn with.
        contents: how many grains (small spheres, `GRAIN_RADIUS`) each container holds
            at the start, by container name.
    """

    table: Table
    objects: dict[str, ObjectDescription]
    placements: dict[str, Placement]
    seed: int
    contents: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, count in self.contents.items():
            if not self.object(name).container:
                raise ValueError(f"contents: {name!r} is not a container (only containers hold grains)")
            if not isinstance(count, int) or count < 0:
                raise ValueError(f"contents: {name!r} must hold a whole number of grains >= 0, got {count!r}")

    def object(self, name: str) -> ObjectDescription:
        try:
            return self.objects[name]
        except KeyError:
            raise KeyError(f"scene has no object {name!r}; objects are {sorted(self.objects)}") from None


GRAIN_RADIUS = 0.004
"""Radius [m] of the grains poured from container to container (several pass a bottle's neck at once)."""
GRAIN_MASS = 0.002
"""Mass [kg] of one grain."""

RED = (0.85, 0.1, 0.1, 1.0)
GREEN = (0.1, 0.7, 0.2, 1.0)
BLUE = (0.15, 0.3, 0.85, 1.0)
YELLOW = (0.9, 0.8, 0.1, 1.0)


class PlacementError(ValueError):
    """No place clear of the others was drawn for the object `name` in its region."""

    def __init__(self, message: str, name: str) -> None:
        super().__init__(message)
        self.name = name


def place(
    objects: list[ObjectDescription],
    regions: dict[str, Region],
    seed: int,
    table: Table = Table(),
    min_gap: float = 0.05,
    tries: int = 200,
    contents: dict[str, int] | None = None,
) -> SceneDescription:
    """Draw a placement for every object from its region, keeping them `min_gap` apart.

    `contents`: the grains each container holds at the start (see `SceneDescription`).

    Raises:
        ValueError: if an object has no region; PlacementError (a ValueError) if no
            collision-free draw was found.
    """
    rng = np.random.default_rng(seed)
    placements: dict[str, Placement] = {}
    footprints = {obj.name: _footprint(obj) for obj in objects}
    for obj in objects:
        if obj.name not in regions:
            raise ValueError(f"object {obj.name!r} has no placement region")
        for _ in range(tries):
            x, y = regions[obj.name].sample(rng)
            if all(
                np.hypot(x - p.x, y - p.y) > footprints[obj.name] + footprints[other] + min_gap
                for other, p in placements.items()
            ):
                placements[obj.name] = Placement(x, y, float(rng.uniform(-np.pi, np.pi)))
                break
        else:
            raise PlacementError(f"could not place {obj.name!r} in its region clear of the others (seed {seed})",
                                 obj.name)
    return SceneDescription(table, {o.name: o for o in objects}, placements, seed, dict(contents or {}))


def _footprint(obj: ObjectDescription) -> float:
    """Radius [m] of the circle on the table that the object covers."""
    proxy = obj.proxy
    size = proxy.shape.size
    return size[0] if proxy.shape.kind != "box" else float(np.hypot(*size[:2]))


def stacking_scene(seed: int) -> SceneDescription:
    """The stacking scene: a red cylinder on the robot's left, a taller green one on its right."""
    red = cylinder("red", radius=0.028, height=0.08, rgba=RED, mass=0.15)
    green = cylinder("green", radius=0.032, height=0.10, rgba=GREEN, mass=0.25)
    regions = {
        "red": Region(x=(0.36, 0.46), y=(0.14, 0.26)),
        "green": Region(x=(0.38, 0.48), y=(-0.20, -0.08)),
    }
    return place([red, green], regions, seed)


def attention_scene(seed: int) -> SceneDescription:
    """Red, green and a blue box where both the robot and the tutor can reach them."""
    red = cylinder("red", radius=0.028, height=0.08, rgba=RED, mass=0.15)
    green = cylinder("green", radius=0.032, height=0.10, rgba=GREEN, mass=0.25)
    blue = box("blue", (0.05, 0.05, 0.07), rgba=BLUE, mass=0.15)
    regions = {
        "red": Region(x=(0.40, 0.48), y=(0.14, 0.24)),
        "green": Region(x=(0.40, 0.48), y=(-0.24, -0.14)),
        "blue": Region(x=(0.44, 0.52), y=(-0.04, 0.04)),
    }
    return place([red, green, blue], regions, seed)


def pouring_scene(seed: int, grains: int = 10) -> SceneDescription:
    """A bottle holding `grains` grains on the robot's left and an empty glass on its right."""
    regions = {
        # Not farther out to the left: at y = 0.176 the tutor's arm cannot set the bottle down
        # again, and lets it drop from 5 cm.
        "bottle": Region(x=(0.40, 0.46), y=(0.10, 0.16)),
        "glass": Region(x=(0.42, 0.48), y=(-0.16, -0.08)),
    }
    return place([bottle("bottle"), glass("glass")], regions, seed, contents={"bottle": grains})


def check_table(table: Any, at: str) -> None:
    """The table's fields, if given, have the types `Table` takes: center [x, y], size [x, y] > 0, height > 0 [m].

    Raises:
        ValueError: naming `at` and the field.
    """
    if not isinstance(table, dict):
        raise ValueError(f"{at} must be a table with center, size, height; got {table!r}")
    for name, value in table.items():
        pair = _is_pair(value)
        if name == "center" and not pair:
            raise ValueError(f"{at}: field 'center' must be [x, y] in metres, got {value!r}")
        if name == "size" and not (pair and min(value) > 0):
            raise ValueError(f"{at}: field 'size' must be [x, y], two lengths > 0 in metres, got {value!r}")
        if name == "height" and not (is_number(value) and value > 0):
            raise ValueError(f"{at}: field 'height' must be a length > 0 in metres, got {value!r}")


def is_number(value: Any) -> bool:
    """A finite real number: not a bool, not NaN or infinite, not an integer too large for a float."""
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def scene_from_dict(data: dict[str, Any], seed: int, where: str) -> SceneDescription:
    """Read a scene from a scenario file's tables.

    Expected layout (TOML shown)::

        [table]                 # optional; defaults as in `Table`
        center = [0.53, 0.0]
        size = [0.62, 1.3]
        height = 0.72

        [[objects]]
        kind = "cylinder"       # a catalogue entry
        name = "red"
        radius = 0.028
        height = 0.08
        rgba = [0.85, 0.1, 0.1, 1.0]
        at = [0.4, 0.2]         # either a fixed table position [x, y] ...
        # region = [[0.36, 0.46], [0.14, 0.26]]   # ... or a region [[x0, x1], [y0, y1]]

    Raises:
        ValueError: naming `where`, the entry and the field that is wrong.
    """
    table_fields = data.get("table", {})
    check_table(table_fields, f"{where}: [table]")
    unknown = set(table_fields) - {"center", "size", "height"}
    if unknown:
        raise ValueError(f"{where}: [table] has unknown field(s) {sorted(unknown)}; expected center, size, height")
    table = Table(**{k: tuple(v) if isinstance(v, list) else v for k, v in table_fields.items()})
    entries = data.get("objects")
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"{where}: expected at least one [[objects]] entry")
    objects, regions = [], {}
    for i, entry in enumerate(entries):
        at = f"{where}, objects[{i}]"
        if not isinstance(entry, dict):
            raise ValueError(f"{at}: expected a table of fields")
        fields = dict(entry)
        position, region = fields.pop("at", None), fields.pop("region", None)
        _check_entry(fields, at)
        obj = object_from_dict(fields, at)
        if obj.name in regions:
            raise ValueError(f"{at}: field 'name': {obj.name!r} is used twice")
        if (position is None) == (region is None):
            raise ValueError(f"{at}: give exactly one of 'at' = [x, y] or 'region' = [[x0, x1], [y0, y1]]")
        regions[obj.name] = _region(position, region, at)
        objects.append(obj)
    try:
        return place(objects, regions, seed, table)
    except PlacementError as error:  # its region too small for it beside the others
        index = [obj.name for obj in objects].index(error.name)
        raise ValueError(f"{where}, objects[{index}]: field 'region': {error}") from None


def _check_entry(fields: dict[str, Any], at: str) -> None:
    """An object entry's kind is a name, its numbers are finite and its lists hold only numbers
    (`object_from_dict` checks the rest)."""
    if not isinstance(fields.get("kind"), str):
        raise ValueError(f"{at}: field 'kind' must be one of {sorted(CATALOGUE)}, got {fields.get('kind')!r}")
    for key, value in fields.items():
        if isinstance(value, list) and not all(is_number(c) for c in value):
            raise ValueError(f"{at}: field {key!r} must be a list of finite numbers, got {value!r}")
        if isinstance(value, (int, float)) and not isinstance(value, bool) and not is_number(value):
            raise ValueError(f"{at}: field {key!r} must be a finite number, got {value!r}")


def _region(position: Any, region: Any, at: str) -> Region:
    """The region of an entry's 'at' = [x, y] or 'region' = [[x0, x1], [y0, y1]] (finite, x0 <= x1, y0 <= y1 [m])."""
    if position is not None:
        if not _is_pair(position):
            raise ValueError(f"{at}: field 'at' must be [x, y] in metres, got {position!r}")
        x, y = (float(c) for c in position)
        return Region((x, x), (y, y))
    wrong = ValueError(f"{at}: field 'region' must be [[x0, x1], [y0, y1]] in metres, x0 <= x1 and y0 <= y1, "
                       f"got {region!r}")
    if not (isinstance(region, list) and len(region) == 2 and all(_is_pair(r) for r in region)):
        raise wrong
    # + 0.0 makes -0.0 plain 0.0: numpy draws from [0.0, -0.0] no more than from [1, 0]; nor over an infinite span.
    spans = [(float(low) + 0.0, float(high) + 0.0) for low, high in region]
    if not all(low <= high and math.isfinite(high - low) for low, high in spans):
        raise wrong
    return Region(*spans)


def _is_pair(value: Any) -> bool:
    return isinstance(value, list) and len(value) == 2 and all(is_number(c) for c in value)
