"""Swept-sphere shape approximations of hands and objects, as plain parameters.

The paper computes hand-object distances "using swept volume shape approximations",
the sphere-swept volumes of Honda's Rcs library: a point swept by a sphere (a sphere),
a line segment swept by a sphere (a capsule, Rcs' SSL), a box or cylinder optionally
inflated by a swept sphere (`margin`, a rounded box ~ Rcs' SSR). Each shape is
described in its body frame: centred on the frame origin, with its long axis (capsule
and cylinder) along the local z axis. Units are metres.

`to_coal` turns a description into a coal geometry; coal's `setSweptSphereRadius`
realises the margin, so distances are exact for the rounded shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from tutelage.learning.validation import finite_array, positive


@dataclass(frozen=True)
class Sphere:
    """A sphere of `radius` (m) centred on the body origin."""

    radius: float
    margin: float = 0.0


@dataclass(frozen=True)
class Capsule:
    """A capsule: a segment of `length` (m) along local z, swept by a sphere of `radius` (m)."""

    radius: float
    length: float
    margin: float = 0.0


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder of `radius` and `height` (m), its axis along local z."""

    radius: float
    height: float
    margin: float = 0.0


@dataclass(frozen=True)
class Box:
    """A box with `half_extents` (3,) in metres along the local x, y, z axes."""

    half_extents: tuple[float, float, float]
    margin: float = 0.0


Shape = Sphere | Capsule | Cylinder | Box


def to_coal(shape: Shape) -> coal.ShapeBase:
    """Build the coal geometry for `shape`, inflated by its swept-sphere `margin`."""
    if isinstance(shape, Sphere):
        geometry = coal.Sphere(positive("Sphere.radius", shape.radius))
    elif isinstance(shape, Capsule):
        geometry = coal.Capsule(positive("Capsule.radius", shape.radius), positive("Capsule.length", shape.length))
    elif isinstance(shape, Cylinder):
        geometry = coal.Cylinder(positive("Cylinder.radius", shape.radius), positive("Cylinder.height", shape.height))
    elif isinstance(shape, Box):
        half = finite_array("Box.half_extents", shape.half_extents, (3,))
        if (half <= 0).any():
            raise ValueError(f"Box.half_extents must be positive, got {tuple(half)}")
        geometry = coal.Box(*(2.0 * half))
    else:
        raise ValueError(f"shape must be a Sphere, Capsule, Cylinder or Box, got {type(shape).__name__}")
    margin = float(shape.margin)
    if not np.isfinite(margin) or margin < 0:
        raise ValueError(f"{type(shape).__name__}.margin must be >= 0, got {shape.margin!r}")
    geometry.setSweptSphereRadius(margin)
    return geometry
