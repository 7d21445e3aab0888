"""Object descriptions: shape, size, colour, mass and the feature points top/center/bottom.

An object is described once, here, and every part of the system reads the same
description: the world builds MuJoCo geoms from its parts, the robot's mind builds
collision proxies and feature-point frames from it, the viewer builds meshes from it.

The object frame has its origin at the centre of the object's footprint on its bottom
face and z along the object's up axis, so an object standing on a table at height h has
its origin at z = h. A part is one shape of `tutelage.description.shapes` (half sizes,
as MuJoCo takes them) placed in the object frame.
"""

from __future__ import annotations

import functools
import inspect
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tutelage.description.shapes import Box, Cylinder, Shape, require_shape

FEATURE_POINTS = ("top", "center", "bottom")


@dataclass(frozen=True)
class Part:
    """One primitive shape of an object, placed in the object frame.

    Attributes:
        shape: a Sphere, Capsule, Cylinder or Box of `tutelage.description.shapes`.
        pos: part centre in the object frame [m], shape (3,).
        quat: part orientation in the object frame, (w, x, y, z).
    """

    shape: Shape
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        require_shape(self.shape, "Part.shape")

    def volume(self) -> float:
        """Volume of the part [m^3]."""
        return self.shape.volume()

    def rotation(self) -> np.ndarray:
        """Rotation of the part in the object frame, shape (3, 3)."""
        return quat_to_matrix(self.quat)

    def pose(self) -> np.ndarray:
        """The part's frame in the object frame, shape (4, 4)."""
        pose = np.eye(4)
        pose[:3, :3] = self.rotation()
        pose[:3, 3] = self.pos
        return pose

    def corners(self) -> np.ndarray:
        """Points whose convex hull bounds the part, in the object frame, shape (n, 3), read-only.

        Boxes give their 8 corners; round parts a 16-gon circumscribing each end circle
        (or the sphere's equator and poles), so bounds taken from them are tight.
        """
        return self._corners

    @functools.cached_property
    def _corners(self) -> np.ndarray:
        # Perception and segmentation ask for them every control period; the part never changes.
        corners = self.shape.hull_points() @ self.rotation().T + np.asarray(self.pos)
        corners.setflags(write=False)
        return corners


@dataclass(frozen=True)
class SideGrasp:
    """Where a hand may hold the object from the side.

    Attributes:
        height: height of the grasp point above the object's bottom [m].
        radius: distance of the object's surface from its z axis at that height [m]; the
            palm rests this far from the axis.
    """

    height: float
    radius: float


@dataclass(frozen=True)
class ObjectDescription:
    """A physical object as the world builds it and as the robot knows it.

    Attributes:
        name: unique name in the scene ("red", "bottle", ...).
        kind: the catalogue entry it was made from ("cylinder", "glass", ...).
        parts: its primitive shapes; several for hollow containers.
        rgba: colour, shape (4,), components in [0, 1].
        mass: total mass [kg], spread over the parts by volume.
        feature_points: "top", "center", "bottom" -> point in the object frame, (3,).
        grasp: the side grasp, or None if the object cannot be grasped.
        container: True if the object is hollow and can hold poured material.
        axisymmetric: True if a turn about its z axis maps the object onto itself: its
            spin about that axis is then not a property of the object (nothing can
            observe it), and the robot's memory keeps its frame without one.
    """

    name: str
    kind: str
    parts: tuple[Part, ...]
    rgba: tuple[float, float, float, float]
    mass: float
    feature_points: dict[str, np.ndarray]
    grasp: SideGrasp | None
    container: bool = False
    axisymmetric: bool = False
    _proxy: Part | None = field(default=None, repr=False)

    def feature_point(self, name: str) -> np.ndarray:
        """The feature point `name` in the object frame, shape (3,)."""
        try:
            return self.feature_points[name]
        except KeyError:
            raise KeyError(
                f"object {self.name!r} has no feature point {name!r}; it has {sorted(self.feature_points)}"
            ) from None

    @property
    def height(self) -> float:
        """Height of the object's top feature point above its bottom [m]."""
        return float(self.feature_points["top"][2] - self.feature_points["bottom"][2])

    @property
    def proxy(self) -> Part:
        """One convex part bounding the object: a z-aligned cylinder, or the part itself.

        The robot's collision avoidance and the segmentation's swept volumes use this
        proxy; the world simulates the exact parts.
        """
        if self._proxy is not None:
            return self._proxy
        if len(self.parts) == 1:
            return self.parts[0]
        points = np.vstack([part.corners() for part in self.parts])
        radius = float(np.max(np.hypot(points[:, 0], points[:, 1])))
        z_lo, z_hi = float(points[:, 2].min()), float(points[:, 2].max())
        return Part(Cylinder(radius, (z_hi - z_lo) / 2.0), (0.0, 0.0, (z_hi + z_lo) / 2.0))

    def part_masses(self) -> list[float]:
        """Mass of each part [kg], proportional to its volume."""
        volumes = [part.volume() for part in self.parts]
        total = sum(volumes)
        return [self.mass * v / total for v in volumes]


def quat_to_matrix(quat: tuple[float, float, float, float] | np.ndarray) -> np.ndarray:
    """Rotation matrix, shape (3, 3), of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _axis_angle_quat(axis: tuple[float, float, float], angle: float) -> tuple[float, float, float, float]:
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    s = math.sin(angle / 2.0)
    return (math.cos(angle / 2.0), a[0] * s, a[1] * s, a[2] * s)


def _quat_mul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )


def _features(top: tuple[float, float, float], center: tuple[float, float, float]) -> dict[str, np.ndarray]:
    return {"top": np.array(top, float), "center": np.array(center, float), "bottom": np.zeros(3)}


def ring(radius: float, z_lo: float, z_hi: float, thickness: float, segments: int = 16, tilt: float = 0.0) -> list[Part]:
    """A closed wall of `segments` boxes around the z axis, from z_lo to z_hi.

    `radius` is the wall's mid radius at mid height. A non-zero `tilt` [rad] leans every
    segment inwards by that angle (a cone, e.g. a bottle's shoulder); the segments are
    as wide as the cone's wide end needs, so that no gap opens there.
    """
    half_height = (z_hi - z_lo) / 2.0 / math.cos(tilt)
    widest = radius + thickness / 2.0 + half_height * abs(math.sin(tilt))
    half_width = widest * math.tan(math.pi / segments) + thickness / 2.0
    parts = []
    for i in range(segments):
        theta = 2.0 * math.pi * i / segments
        yaw = _axis_angle_quat((0, 0, 1), theta)
        quat = _quat_mul(yaw, _axis_angle_quat((0, 1, 0), -tilt))
        pos = (radius * math.cos(theta), radius * math.sin(theta), (z_lo + z_hi) / 2.0)
        parts.append(Part(Box((thickness / 2.0, half_width, half_height)), pos, quat))
    return parts


def cylinder(name: str, radius: float, height: float, rgba: tuple[float, ...], mass: float = 0.2) -> ObjectDescription:
    """A solid upright cylinder."""
    return ObjectDescription(
        name=name,
        kind="cylinder",
        parts=(Part(Cylinder(radius, height / 2.0), (0.0, 0.0, height / 2.0)),),
        rgba=tuple(rgba),
        mass=mass,
        feature_points=_features((0, 0, height), (0, 0, height / 2.0)),
        grasp=SideGrasp(height=0.6 * height, radius=radius),
        axisymmetric=True,
    )


def box(name: str, size: tuple[float, float, float], rgba: tuple[float, ...], mass: float = 0.2) -> ObjectDescription:
    """A solid box of full size (x, y, z) [m]; graspable across its narrower side."""
    sx, sy, sz = size
    return ObjectDescription(
        name=name,
        kind="box",
        parts=(Part(Box((sx / 2.0, sy / 2.0, sz / 2.0)), (0.0, 0.0, sz / 2.0)),),
        rgba=tuple(rgba),
        mass=mass,
        feature_points=_features((0, 0, sz), (0, 0, sz / 2.0)),
        grasp=SideGrasp(height=0.6 * sz, radius=min(sx, sy) / 2.0),
    )


def candle(name: str = "candle", radius: float = 0.014, height: float = 0.12, mass: float = 0.08) -> ObjectDescription:
    """A thin white candle: a cylinder with a short dark wick on top."""
    body = cylinder(name, radius, height, (0.95, 0.93, 0.85, 1.0), mass)
    wick = Part(Cylinder(0.002, 0.006), (0.0, 0.0, height + 0.006))
    return ObjectDescription(
        name=name,
        kind="candle",
        parts=body.parts + (wick,),
        rgba=body.rgba,
        mass=mass,
        feature_points=body.feature_points,
        grasp=body.grasp,
        axisymmetric=True,
        _proxy=body.parts[0],
    )


def candle_holder(name: str = "holder", rgba: tuple[float, ...] = (0.72, 0.55, 0.2, 1.0), mass: float = 0.5) -> ObjectDescription:
    """A candlestick whose cup sits on an arm beside its stem: its top is *not* above its centre.

    A heavy round base, a central stem a hand can hold from the side, and at the stem's
    head an arm along +x carrying a shallow cup 4.5 cm off the axis. `top` is the
    centre of the cup's floor, where a candle stands; `center` is on the axis, half way
    up, so a movement learned between centres puts the candle against the stem.
    """
    base_height, stem_radius, stem_top = 0.014, 0.014, 0.115
    cup_x, cup_radius, arm_half_height = 0.045, 0.024, 0.005
    cup_floor = stem_top + 0.004
    parts = [
        Part(Cylinder(0.05, base_height / 2.0), (0.0, 0.0, base_height / 2.0)),
        Part(Cylinder(stem_radius, (stem_top - base_height) / 2.0), (0.0, 0.0, (stem_top + base_height) / 2.0)),
        Part(Box((cup_x / 2.0, 0.008, arm_half_height)), (cup_x / 2.0, 0.0, stem_top - arm_half_height)),
        Part(Cylinder(cup_radius + 0.003, 0.002), (cup_x, 0.0, cup_floor - 0.002)),
        *[
            Part(p.shape, (p.pos[0] + cup_x, p.pos[1], p.pos[2]), p.quat)
            for p in ring(cup_radius + 0.0015, cup_floor - 0.004, cup_floor + 0.014, 0.003, segments=12)
        ],
    ]
    return ObjectDescription(
        name=name,
        kind="candle_holder",
        parts=tuple(parts),
        rgba=tuple(rgba),
        mass=mass,
        feature_points=_features((cup_x, 0.0, cup_floor), (0.0, 0.0, cup_floor / 2.0)),
        grasp=SideGrasp(height=0.05, radius=stem_radius),
    )


def glass(name: str = "glass", radius: float = 0.035, height: float = 0.10,
          rgba: tuple[float, ...] = (0.6, 0.8, 0.95, 1.0), mass: float = 0.15) -> ObjectDescription:
    """A hollow open glass: a floor disc and a wall of boxes; top is the rim's centre."""
    wall = 0.004
    floor = Part(Cylinder(radius, wall / 2.0), (0.0, 0.0, wall / 2.0))
    parts = (floor, *ring(radius - wall / 2.0, wall, height, wall))
    return ObjectDescription(
        name=name,
        kind="glass",
        parts=parts,
        rgba=tuple(rgba),
        mass=mass,
        feature_points=_features((0, 0, height), (0, 0, height / 2.0)),
        grasp=SideGrasp(height=height / 2.0, radius=radius),
        container=True,
        axisymmetric=True,
    )


def bottle(name: str = "bottle", radius: float = 0.033, rgba: tuple[float, ...] = (0.15, 0.55, 0.25, 1.0),
           mass: float = 0.25, height: float = 0.21) -> ObjectDescription:
    """A hollow bottle `height` [m] tall: body, conical shoulder and open neck, all walls of boxes.

    The body and shoulder scale with the height; the neck is 5 cm long and 14 mm wide
    whatever the height (spheres of radius up to 8 mm pass through it). `top` is the
    mouth's centre.
    """
    wall = 0.004
    mouth = height
    body_top, shoulder_top = 0.13 * (mouth - 0.05) / 0.16, mouth - 0.05
    neck_radius = 0.014
    slope = math.atan2(radius - neck_radius, shoulder_top - body_top)
    parts = (
        Part(Cylinder(radius, wall / 2.0), (0.0, 0.0, wall / 2.0)),
        # The body's wall reaches a wall's thickness into the shoulder: no seam between them.
        *ring(radius - wall / 2.0, wall, body_top + wall, wall),
        *ring((radius + neck_radius) / 2.0 - wall / 2.0, body_top, shoulder_top, wall, tilt=slope),
        *ring(neck_radius - wall / 2.0, shoulder_top, mouth, wall, segments=10),
    )
    return ObjectDescription(
        name=name,
        kind="bottle",
        parts=parts,
        rgba=tuple(rgba),
        mass=mass,
        feature_points=_features((0, 0, mouth), (0, 0, mouth / 2.0)),
        grasp=SideGrasp(height=0.07, radius=radius),
        container=True,
        axisymmetric=True,
    )


CATALOGUE = {
    "cylinder": cylinder,
    "box": box,
    "candle": candle,
    "candle_holder": candle_holder,
    "glass": glass,
    "bottle": bottle,
}


def object_from_dict(entry: dict[str, Any], where: str) -> ObjectDescription:
    """Build an object from a scene-file entry such as {"kind": "cylinder", "name": "red", ...}.

    Args:
        entry: the entry's fields: "kind" (a catalogue name), "name", and the keyword
            arguments of that catalogue function ("radius", "height", "size", "rgba",
            "mass", ...).
        where: where the entry came from, e.g. "scene.toml, objects[2]", named in errors.

    Raises:
        ValueError: naming `where` and the field, for an unknown kind, a missing or
            unknown field, or a value of the wrong type or range.
    """
    fields = dict(entry)
    kind = fields.pop("kind", None)
    if kind not in CATALOGUE:
        raise ValueError(f"{where}: field 'kind' must be one of {sorted(CATALOGUE)}, got {kind!r}")
    if not isinstance(fields.get("name"), str) or not fields["name"]:
        raise ValueError(f"{where}: field 'name' must be a non-empty string")
    builder = CATALOGUE[kind]
    parameters = inspect.signature(builder).parameters
    for key, value in fields.items():
        if key not in parameters:
            raise ValueError(f"{where}: unknown field {key!r} for kind {kind!r}; expected one of {sorted(parameters)}")
        if key == "rgba":
            if not (isinstance(value, (list, tuple)) and len(value) == 4 and all(0 <= float(c) <= 1 for c in value)):
                raise ValueError(f"{where}: field 'rgba' must be 4 numbers in [0, 1], got {value!r}")
        elif key == "size":
            if not (isinstance(value, (list, tuple)) and len(value) == 3 and all(float(c) > 0 for c in value)):
                raise ValueError(f"{where}: field 'size' must be 3 positive lengths [m], got {value!r}")
        elif key != "name" and not (isinstance(value, (int, float)) and value > 0):
            raise ValueError(f"{where}: field {key!r} must be a positive number, got {value!r}")
    missing = [
        name for name, p in parameters.items() if p.default is inspect.Parameter.empty and name not in fields
    ]
    if missing:
        raise ValueError(f"{where}: kind {kind!r} needs field(s) {missing}")
    if "size" in fields:
        fields["size"] = tuple(float(c) for c in fields["size"])
    if "rgba" in fields:
        fields["rgba"] = tuple(float(c) for c in fields["rgba"])
    return builder(**fields)
