"""The one shape vocabulary: spheres, capsules, cylinders and boxes, in their own frame.

Every room reads these: the world builds MuJoCo geoms from them, the robot's collision
avoidance and the segmentation measure distances on them with coal (`to_coal`), the
viewer meshes them, the camera fits them. The robot's own links come from Pinocchio
as coal geometry and join the vocabulary through `from_coal`.

A shape is centred on its frame's origin, its long axis (capsule, cylinder) along the
local z axis. Sizes are half sizes, as MuJoCo takes them and coal reports them
(`halfLength`, `halfSide`); units are metres. The paper's swept-sphere volumes are a
sphere (a point swept by a sphere) and a capsule (a segment swept by a sphere).

An unknown shape is an error everywhere: no conversion falls back to a sphere.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import coal
import numpy as np

#: Corners of the polygon that circumscribes a round shape's circles in `hull_points`.
_RING = 16


def _length(owner: str, name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{owner}.{name} must be a positive length [m], got {value!r}")
    return value


def _ring(radius: float, z: float) -> np.ndarray:
    """A 16-gon circumscribing the circle of `radius` at height z, shape (16, 3)."""
    angles = np.linspace(0.0, 2.0 * np.pi, _RING, endpoint=False)
    r = radius / math.cos(math.pi / _RING)
    return np.column_stack([r * np.cos(angles), r * np.sin(angles), np.full(_RING, z)])


@dataclass(frozen=True)
class Sphere:
    """A sphere of `radius` [m] about the origin."""

    radius: float
    kind: ClassVar[str] = "sphere"

    def __post_init__(self) -> None:
        _length("Sphere", "radius", self.radius)

    @property
    def size(self) -> tuple[float, ...]:
        """MuJoCo's size: (radius,)."""
        return (self.radius,)

    def volume(self) -> float:
        """Volume [m^3]."""
        return 4.0 / 3.0 * math.pi * self.radius**3

    def hull_points(self) -> np.ndarray:
        """Points (18, 3): the equator's circumscribing 16-gon and the poles (the sphere's bounding box)."""
        return np.vstack([_ring(self.radius, 0.0), [[0.0, 0.0, self.radius], [0.0, 0.0, -self.radius]]])

    def bounding_capsule(self) -> tuple[np.ndarray, float, float]:
        """A capsule containing the shape: unit axis (3,), half length and radius [m]."""
        return np.array([0.0, 0.0, 1.0]), 0.0, self.radius


@dataclass(frozen=True)
class _Axial:
    """What capsules and cylinders share: a `radius` [m] about the z axis, a `half_length` [m] along it."""

    radius: float
    half_length: float

    def __post_init__(self) -> None:
        _length(type(self).__name__, "radius", self.radius)
        _length(type(self).__name__, "half_length", self.half_length)

    @property
    def size(self) -> tuple[float, ...]:
        """MuJoCo's size: (radius, half_length)."""
        return (self.radius, self.half_length)

    def bounding_capsule(self) -> tuple[np.ndarray, float, float]:
        """A capsule containing the shape: unit axis (3,), half length and radius [m]."""
        return np.array([0.0, 0.0, 1.0]), self.half_length, self.radius


@dataclass(frozen=True)
class Capsule(_Axial):
    """A segment from z = -half_length to +half_length swept by a sphere of `radius` [m]."""

    kind: ClassVar[str] = "capsule"

    def volume(self) -> float:
        """Volume [m^3]."""
        return math.pi * self.radius**2 * 2.0 * self.half_length + 4.0 / 3.0 * math.pi * self.radius**3

    def hull_points(self) -> np.ndarray:
        """Points (32, 3): 16-gons circumscribing the circles at the caps' tips, z = +-(half_length + radius)."""
        tip = self.half_length + self.radius
        return np.vstack([_ring(self.radius, -tip), _ring(self.radius, tip)])


@dataclass(frozen=True)
class Cylinder(_Axial):
    """A solid cylinder of `radius` from z = -half_length to +half_length [m]."""

    kind: ClassVar[str] = "cylinder"

    def volume(self) -> float:
        """Volume [m^3]."""
        return math.pi * self.radius**2 * 2.0 * self.half_length

    def hull_points(self) -> np.ndarray:
        """Points (32, 3) whose convex hull contains the cylinder: 16-gons circumscribing its end circles."""
        return np.vstack([_ring(self.radius, -self.half_length), _ring(self.radius, self.half_length)])


@dataclass(frozen=True)
class Box:
    """A box with `half_extents` (hx, hy, hz) [m] along the local axes."""

    half_extents: tuple[float, float, float]
    kind: ClassVar[str] = "box"

    def __post_init__(self) -> None:
        half = tuple(self.half_extents)
        if len(half) != 3:
            raise ValueError(f"Box.half_extents must be 3 lengths [m], got {self.half_extents!r}")
        for axis, value in zip("xyz", half):
            _length("Box", f"half_extents.{axis}", value)
        object.__setattr__(self, "half_extents", tuple(float(v) for v in half))

    @property
    def size(self) -> tuple[float, ...]:
        """MuJoCo's size: (hx, hy, hz)."""
        return self.half_extents

    def volume(self) -> float:
        """Volume [m^3]."""
        hx, hy, hz = self.half_extents
        return 8.0 * hx * hy * hz

    def hull_points(self) -> np.ndarray:
        """The 8 corners, shape (8, 3)."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        return signs * np.asarray(self.half_extents)

    def bounding_capsule(self) -> tuple[np.ndarray, float, float]:
        """A capsule containing the box, along its longest axis: unit axis (3,), half length and radius [m]."""
        half = np.asarray(self.half_extents)
        longest = int(np.argmax(half))
        return np.eye(3)[longest], float(half[longest]), float(np.linalg.norm(np.delete(half, longest)))


Shape = Sphere | Capsule | Cylinder | Box

#: The shapes by their `kind` name, as run files and scene files spell them.
SHAPES: dict[str, type[Shape]] = {cls.kind: cls for cls in (Box, Cylinder, Sphere, Capsule)}


def require_shape(shape: object, where: str) -> Shape:
    """`shape` if it is one of the vocabulary's shapes; else a TypeError naming `where`."""
    if not isinstance(shape, (Sphere, Capsule, Cylinder, Box)):
        raise TypeError(f"{where} must be a Sphere, Capsule, Cylinder or Box, got {type(shape).__name__}")
    return shape


def shape_from_size(kind: str, size: Sequence[float], where: str = "shape") -> Shape:
    """The shape of MuJoCo's `kind` ("box", "cylinder", "sphere", "capsule") and half sizes `size`.

    Trailing zeros (MuJoCo pads sizes to 3) are ignored. Raises ValueError naming
    `where` for an unknown kind or the wrong number of sizes.
    """
    if kind not in SHAPES:
        raise ValueError(f"{where}: unknown shape {kind!r}; expected one of {sorted(SHAPES)}")
    values = [float(v) for v in size]
    count = {"box": 3, "cylinder": 2, "capsule": 2, "sphere": 1}[kind]
    if len(values) < count or any(v != 0.0 for v in values[count:]):
        raise ValueError(f"{where}: a {kind} takes {count} half size(s) [m], got {list(size)}")
    values = values[:count]
    if kind == "box":
        return Box((values[0], values[1], values[2]))
    if kind == "sphere":
        return Sphere(values[0])
    return SHAPES[kind](values[0], values[1])


def to_coal(shape: Shape) -> coal.ShapeBase:
    """The coal geometry of `shape`, centred on its frame's origin."""
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    if isinstance(shape, Capsule):
        return coal.Capsule(shape.radius, 2.0 * shape.half_length)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, 2.0 * shape.half_length)
    if isinstance(shape, Box):
        return coal.Box(*(2.0 * np.asarray(shape.half_extents)))
    raise TypeError(f"to_coal: expected a Sphere, Capsule, Cylinder or Box, got {type(shape).__name__}")


def from_coal(geometry: coal.ShapeBase) -> Shape:
    """The shape of a coal primitive (as Pinocchio reads a model file's geoms); TypeError for others (meshes)."""
    if isinstance(geometry, coal.Sphere):
        return Sphere(float(geometry.radius))
    if isinstance(geometry, coal.Capsule):
        return Capsule(float(geometry.radius), float(geometry.halfLength))
    if isinstance(geometry, coal.Cylinder):
        return Cylinder(float(geometry.radius), float(geometry.halfLength))
    if isinstance(geometry, coal.Box):
        half = [float(c) for c in geometry.halfSide]
        return Box((half[0], half[1], half[2]))
    raise TypeError(f"from_coal: no shape for a coal {type(geometry).__name__} (spheres, capsules, cylinders, boxes)")
