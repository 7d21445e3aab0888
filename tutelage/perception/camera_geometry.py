"""Pinhole geometry of a rendered camera: pixels and depth to 3-D points and back.

Frames: the *camera optical frame* has its origin at the camera, z forward along the
optical axis, x to the image right and y to the image bottom (the OpenCV convention,
the robot's "head_camera_optical" frame). Pixel coordinates (u, v) are column and row
indices, the centre of the top-left pixel at (0, 0). Depth is the distance along the
optical axis (z), as MuJoCo renders it.

MuJoCo's cameras have square pixels and the principal point at the image centre, so the
intrinsics follow from the vertical field of view and the image size alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PinholeIntrinsics:
    """Intrinsics of a pinhole camera with square pixels.

    Attributes:
        width, height: image size [pixels].
        focal: focal length [pixels], the same along u and v.
        cu, cv: principal point [pixels], in the pixel-index coordinates above.
    """

    width: int
    height: int
    focal: float
    cu: float
    cv: float

    @classmethod
    def from_fovy(cls, width: int, height: int, fovy_deg: float) -> PinholeIntrinsics:
        """MuJoCo's camera model: f = (height / 2) / tan(fovy / 2), principal point at the centre."""
        if width <= 0 or height <= 0:
            raise ValueError(f"image size must be positive, got {width} x {height}")
        if not 0.0 < fovy_deg < 180.0:
            raise ValueError(f"vertical field of view must be in (0, 180) degrees, got {fovy_deg}")
        focal = (height / 2.0) / math.tan(math.radians(fovy_deg) / 2.0)
        return cls(width, height, focal, (width - 1) / 2.0, (height - 1) / 2.0)

    def back_project(self, u: np.ndarray, v: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """Points (N, 3) in the camera optical frame [m] of pixels u, v (N,) at depths (N,) [m]."""
        z = np.asarray(depth, dtype=float)
        return np.stack(
            [(np.asarray(u) - self.cu) * z / self.focal, (np.asarray(v) - self.cv) * z / self.focal, z], axis=-1
        )

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (N, 2) as (u, v) of points (N, 3) in the camera optical frame (z > 0)."""
        p = np.asarray(points, dtype=float)
        return np.stack([self.focal * p[:, 0] / p[:, 2] + self.cu, self.focal * p[:, 1] / p[:, 2] + self.cv], axis=-1)

    def image_direction(self, point: np.ndarray, direction: np.ndarray) -> np.ndarray:
        """The image direction (2,) (du, dv) in which a 3-D direction (3,) at `point` (3,) projects.

        Both are in the camera optical frame; the result is the derivative of the
        projection of point + s * direction at s = 0 (not normalised).
        """
        x, y, z = point
        dx, dy, dz = direction
        return self.focal * np.array([(dx * z - x * dz) / z**2, (dy * z - y * dz) / z**2])


def transform_points(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (N, 3) mapped by the rigid transform `pose` (4, 4): R p + t."""
    return np.asarray(points) @ pose[:3, :3].T + pose[:3, 3]


def inverse_transform_points(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (N, 3) mapped by the inverse of `pose` (4, 4): R^T (p - t)."""
    return (np.asarray(points) - pose[:3, 3]) @ pose[:3, :3]
