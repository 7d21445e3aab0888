"""An object's known shape as the camera uses it: signed distances, outlines, symmetry.

All geometry here is in the *object frame* (origin at the bottom centre of the
footprint, z up), built from the parts of the object's description.
"""

from __future__ import annotations

import math

import numpy as np

from tutelage.description.objects import ObjectDescription, Part
from tutelage.description.shapes import SHAPES

#: Points on each circle of a cylinder's or capsule's outline.
_RIM_POINTS = 24


def rotation_z(angle: float) -> np.ndarray:
    """Rotation (3, 3) by `angle` [rad] about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _sphere_points(radius: float, n: int = 40) -> np.ndarray:
    """n points (n, 3) spread evenly over a sphere of `radius` (a Fibonacci lattice)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = math.pi * (1.0 + math.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z**2)
    return radius * np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _rim(radius: float, z: float) -> np.ndarray:
    theta = np.linspace(0.0, 2.0 * math.pi, _RIM_POINTS, endpoint=False)
    return np.stack([radius * np.cos(theta), radius * np.sin(theta), np.full(_RIM_POINTS, z)], axis=1)


def part_outline(part: Part) -> np.ndarray:
    """Points (M, 3) in the object frame whose convex hull is (close to) the part."""
    kind, size = part.shape.kind, part.shape.size
    if kind == "box":
        return part.corners()
    if kind == "cylinder":
        r, h = size
        local = np.vstack([_rim(r, -h), _rim(r, h)])
    elif kind == "sphere":
        local = _sphere_points(size[0])
    else:
        r, h = size
        ball = _sphere_points(r)
        local = np.vstack([ball + [0.0, 0.0, -h], ball + [0.0, 0.0, h]])
    return local @ part.rotation().T + np.asarray(part.pos)


class ObjectShape:
    """The parts of one object as a signed distance function and as outlines.

    Args:
        description: the object's description (its parts and feature points).
        symmetry_tolerance: how far [m] the surface may move under a turn about z for
            the object still to count as symmetric about its axis.
        grid_cell, grid_margin: cell size [m] of the sampled distance field used by
            `distance`, and how far [m] it reaches beyond the object's bounding box.

    Attributes:
        yaw_period: the smallest turn about z [rad] that maps the object onto itself:
            0 for an object symmetric about its axis (any turn), pi / 2, pi or 2 pi.
    """

    def __init__(
        self,
        description: ObjectDescription,
        symmetry_tolerance: float = 0.002,
        grid_cell: float = 0.004,
        grid_margin: float = 0.02,
    ) -> None:
        self.description = description
        parts = description.parts
        self._rotations = np.array([p.rotation() for p in parts])
        self._positions = np.array([p.pos for p in parts], dtype=float)
        self._groups = {
            shape: np.array([i for i, p in enumerate(parts) if p.shape.kind == shape])
            for shape in SHAPES
            if any(p.shape.kind == shape for p in parts)
        }
        self._sizes = np.array([list(p.shape.size) + [0.0] * (3 - len(p.shape.size)) for p in parts])
        self.outlines = [part_outline(p) for p in parts]
        self.center = np.asarray(description.feature_point("center"), dtype=float)
        outline = np.vstack(self.outlines)
        #: Typical distance [m] of the surface from the object's axis (RMS over the outlines).
        self.footprint_radius = float(np.sqrt(np.mean(outline[:, 0] ** 2 + outline[:, 1] ** 2)))
        #: Height [m] of the object's highest point above its frame origin.
        self.top = float(outline[:, 2].max())
        self.yaw_period = self._yaw_period(symmetry_tolerance)
        self._grid_origin, self._grid_cell, grid = self._distance_grid(grid_cell, grid_margin)
        self._grid_counts = np.array(grid.shape)
        self._grid_flat = grid.ravel()
        self._grid_strides = np.array([grid.shape[1] * grid.shape[2], grid.shape[2], 1])
        self._corner_offsets = (
            np.array([[dx, dy, dz] for dx in (0, 1) for dy in (0, 1) for dz in (0, 1)]) @ self._grid_strides
        )

    def sdf(self, points: np.ndarray, parts: np.ndarray | None = None) -> np.ndarray:
        """Signed distance (N,) [m] of points (N, 3) in the object frame to the surface (< 0 inside).

        The union of the parts, or of the parts with indices `parts` only.
        """
        best = np.full(points.shape[0], np.inf)
        for shape, idx in self._groups.items():
            if parts is not None:
                idx = np.intersect1d(idx, parts)
                if idx.size == 0:
                    continue
            local = np.einsum("pji,pnj->pni", self._rotations[idx], points[None, :, :] - self._positions[idx, None, :])
            size = self._sizes[idx][:, None, :]
            if shape == "box":
                q = np.abs(local) - size
                d = np.linalg.norm(np.maximum(q, 0.0), axis=2) + np.minimum(q.max(axis=2), 0.0)
            elif shape == "cylinder":
                q = np.stack(
                    [np.hypot(local[..., 0], local[..., 1]) - size[..., 0], np.abs(local[..., 2]) - size[..., 1]],
                    axis=2,
                )
                d = np.linalg.norm(np.maximum(q, 0.0), axis=2) + np.minimum(q.max(axis=2), 0.0)
            elif shape == "sphere":
                d = np.linalg.norm(local, axis=2) - size[..., 0]
            else:
                local[..., 2] -= np.clip(local[..., 2], -size[..., 1], size[..., 1])
                d = np.linalg.norm(local, axis=2) - size[..., 0]
            best = np.minimum(best, d.min(axis=0))
        return best

    def distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """`sdf` of points (N, 3) in the object frame, interpolated in the sampled field (fast).

        Returns:
            the distances (N,) [m] and their gradients (N, 3) in the object frame,
            trilinear in cells of `grid_cell`. Distances beyond `grid_margin` read as
            `grid_margin`, with a zero gradient outside the field.
        """
        counts = self._grid_counts
        index = (points - self._grid_origin) / self._grid_cell
        base = np.minimum(np.maximum(index.astype(int), 0), counts - 2)
        f = np.minimum(np.maximum(index - base, 0.0), 1.0)
        g = 1.0 - f
        # The 8 corners of each point's cell, ordered (x, y, z) as binary digits.
        c = self._grid_flat[(base @ self._grid_strides)[:, None] + self._corner_offsets].reshape(-1, 4, 2)
        along_z = c[:, :, 0] * g[:, 2:3] + c[:, :, 1] * f[:, 2:3]
        slope_z = c[:, :, 1] - c[:, :, 0]
        along_zy = along_z.reshape(-1, 2, 2)
        along_y = along_zy[:, :, 0] * g[:, 1:2] + along_zy[:, :, 1] * f[:, 1:2]
        slope_y = along_zy[:, :, 1] - along_zy[:, :, 0]
        slope_zy = slope_z.reshape(-1, 2, 2)
        slope_z = slope_zy[:, :, 0] * g[:, 1:2] + slope_zy[:, :, 1] * f[:, 1:2]
        value = along_y[:, 0] * g[:, 0] + along_y[:, 1] * f[:, 0]
        gradient = np.stack(
            [
                along_y[:, 1] - along_y[:, 0],
                slope_y[:, 0] * g[:, 0] + slope_y[:, 1] * f[:, 0],
                slope_z[:, 0] * g[:, 0] + slope_z[:, 1] * f[:, 0],
            ],
            axis=1,
        )
        inside = np.all((index >= 0.0) & (index <= counts - 1), axis=1)
        return value, gradient * (inside[:, None] / self._grid_cell)

    def _distance_grid(self, cell: float, margin: float) -> tuple[np.ndarray, float, np.ndarray]:
        """The `sdf`, clamped to `margin`, on a grid over the bounding box plus margin.

        Returns the grid's first corner (3,) in the object frame, its cell size and the
        values (nx, ny, nz).

        Each part is evaluated only on the cells within `margin` of its own bounding
        box: farther cells are at least `margin` from it.
        """
        outline = np.vstack(self.outlines)
        lo = outline.min(axis=0) - margin
        counts = np.ceil((outline.max(axis=0) + margin - lo) / cell).astype(int) + 1
        grid = np.full(counts, margin)
        for i, part_outline in enumerate(self.outlines):
            first = np.maximum(np.floor((part_outline.min(axis=0) - margin - lo) / cell).astype(int), 0)
            last = np.minimum(np.ceil((part_outline.max(axis=0) + margin - lo) / cell).astype(int) + 1, counts)
            axes = [lo[k] + cell * np.arange(first[k], last[k]) for k in range(3)]
            cells = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
            block = tuple(slice(first[k], last[k]) for k in range(3))
            grid[block] = np.minimum(
                grid[block], self.sdf(cells.reshape(-1, 3), np.array([i])).reshape(cells.shape[:3])
            )
        return lo, cell, grid

    def _yaw_period(self, tolerance: float) -> float:
        """The smallest turn about z [rad] (2 pi, pi, pi / 2 or 0 for any) that maps the object onto itself.

        Tested on the outline points and the feature points: a turn keeps the object if
        the surface's signed distance at every turned outline point stays within
        `tolerance` of its value before the turn, and the feature points stay put.
        """
        points = np.vstack(self.outlines)
        features = np.array(list(self.description.feature_points.values()), dtype=float)
        before = self.sdf(points)

        def keeps(angle: float) -> bool:
            turn = rotation_z(angle)
            return bool(
                np.all(np.abs(self.sdf(points @ turn.T) - before) <= tolerance)
                and np.all(np.linalg.norm(features @ turn.T - features, axis=1) <= tolerance)
            )

        if all(keeps(a) for a in np.radians([7.0, 19.0, 31.0, 47.0, 90.0])):
            return 0.0
        for period in (math.pi / 2.0, math.pi):
            if keeps(period):
                return period
        return 2.0 * math.pi
