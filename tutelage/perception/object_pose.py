"""An object's pose from its blob: tilt from image moments, position from the visible surface.

Orientation convention (the paper's footnote 1: one angle about the normal axis of the
camera plane). The camera measures one angle `tilt` [rad] about its optical axis a (the
optical frame's z axis, in the world). An object's pose is

    R = Rot(a, tilt) @ Rz(yaw),        t = its frame's origin (bottom centre) in the world,

so tilt = 0 is upright (z up). Positive tilt turns the object's top towards the image's
right (clockwise as the image is displayed), a right-handed turn about a. Seen by that
camera, the object's up axis projected onto the image plane is turned by `tilt` from
the world's up axis projected there, which is the angle `L1.angle@L2` of the task-space
pool measures about a.

`yaw` (about the world's z) is fitted for objects that are not symmetric about their
axis; for symmetric ones it is unobservable and kept as given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from tutelage.kinematics.tree import skew
from tutelage.perception.camera_geometry import PinholeIntrinsics, inverse_transform_points, transform_points
from tutelage.perception.object_shape import ObjectShape, rotation_z


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation (3, 3) by `angle` [rad] about the unit vector `axis` (3,) (Rodrigues)."""
    k = skew(axis)
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def object_rotation(optical_axis: np.ndarray, tilt: float, yaw: float) -> np.ndarray:
    """The convention above: Rot(optical_axis, tilt) @ Rz(yaw), shape (3, 3)."""
    return axis_rotation(optical_axis, tilt) @ rotation_z(yaw)


def yaw_of(rotation: np.ndarray, optical_axis: np.ndarray) -> float:
    """The yaw of a rotation (3, 3) written as Rot(optical_axis, tilt) @ Rz(yaw), for any tilt.

    The tilt is undone by the turn about `optical_axis` that brings the rotation's z
    axis back to the world's z (if the z axis is off that circle, the nearest such turn).
    """
    up = rotation[:, 2]
    a = np.asarray(optical_axis, dtype=float)
    u, w = up - (up @ a) * a, np.array([0.0, 0.0, 1.0]) - a[2] * a
    tilt = math.atan2(float(np.cross(w, u) @ a), float(w @ u))
    upright = axis_rotation(a, -tilt) @ rotation
    return math.atan2(upright[1, 0], upright[0, 0])


def tilt_from_image_angle(
    intrinsics: PinholeIntrinsics, point: np.ndarray, up: np.ndarray, image_angle: float
) -> float | None:
    """The tilt about the optical axis that makes the up axis project in direction `image_angle`.

    Args:
        point: the object's centre (3,) in the camera optical frame.
        up: the upright object's axis (3,) (the world's z) in the camera optical frame.
        image_angle: the wanted direction [rad] of the projected up axis, from the
            image's +u towards +v (a direction: the axis's top points that way).

    Returns:
        the tilt [rad] in (-pi, pi] with Rot(z, tilt) @ up projecting in direction
        `image_angle` at `point` (exact under perspective), the smaller one if two
        do, or None if none does.

    The projected direction of d = Rot(z, tilt) up at point (x, y, z) is parallel to
    (d_x z - x d_z, d_y z - y d_z); parallel to m = (cos, sin) means
    z (m_x d_y - m_y d_x) + d_z (m_y x - m_x y) = 0, which is p sin(tilt) + q cos(tilt) = -k.
    Of its two solutions, those whose projection points along +m (not -m) qualify.
    """
    m = np.array([math.cos(image_angle), math.sin(image_angle)])
    x, y, z = point
    p = z * (m[0] * up[0] + m[1] * up[1])
    q = z * (m[0] * up[1] - m[1] * up[0])
    k = up[2] * (m[1] * x - m[0] * y)
    rho = math.hypot(p, q)
    if rho < 1e-12 or abs(k) > rho:
        return None
    beta = math.atan2(q, p)
    s = math.asin(-k / rho)
    found = []
    for tilt in (s - beta, math.pi - s - beta):
        tilt = math.pi - (math.pi - tilt) % (2.0 * math.pi)
        if intrinsics.image_direction(point, axis_rotation(np.array([0.0, 0.0, 1.0]), tilt) @ up) @ m > 0.0:
            found.append(tilt)
    return min(found, key=abs) if found else None


def silhouette(
    shape: ObjectShape, pose: np.ndarray, camera_pose: np.ndarray, intrinsics: PinholeIntrinsics
) -> np.ndarray:
    """The object's predicted image mask (height, width) uint8 (1 inside) at world `pose` (4, 4).

    The union of the projected convex hulls of its parts, seen from the camera at
    world pose `camera_pose` (4, 4) of its optical frame; parts reaching behind the
    camera are left out.
    """
    mask = np.zeros((intrinsics.height, intrinsics.width), dtype=np.uint8)
    to_camera = np.linalg.inv(camera_pose) @ pose
    for outline in shape.outlines:
        points = transform_points(to_camera, outline)
        if np.any(points[:, 2] < 0.02):
            continue
        pixels = np.round(intrinsics.project(points) * 16.0).astype(np.int32)
        cv2.fillConvexPoly(mask, cv2.convexHull(pixels), 1, lineType=cv2.LINE_8, shift=4)
    return mask


@dataclass(frozen=True)
class PoseFit:
    """The result of fitting an object's shape to surface points.

    Attributes:
        pose: the object's frame in the world, shape (4, 4).
        tilt: its tilt [rad] about the optical axis (the convention above).
        rms: robust RMS [m] of the points' distances to the fitted surface.
        inliers: fraction of the points within the robust scale of the surface.
    """

    pose: np.ndarray
    tilt: float
    rms: float
    inliers: float


def fit_pose(
    shape: ObjectShape,
    points: np.ndarray,
    optical_axis: np.ndarray,
    position: np.ndarray,
    yaw: float,
    tilt: float = 0.0,
    fit_tilt: bool = False,
    search_yaw: bool = True,
    scale: float = 0.004,
    iterations: int = 25,
) -> PoseFit:
    """Fit the object's surface to the visible points (N, 3) of it in the world.

    The pose is Rot(optical_axis, tilt) @ Rz(yaw) at a position: the position is always
    fitted, the yaw if the shape is not symmetric about its axis, the tilt if
    `fit_tilt` (starting from the given one, which the image moments measured).
    Levenberg-Marquardt on the points' signed distances to the surface, Huber-weighted
    with `scale` [m]. The start matters for thin walls (a glass, a bottle): the outside
    of a wall fits its inside as well, so start behind the visible surface.

    Args:
        position: initial guess of the object's frame origin (3,) in the world.
        yaw: initial (for a symmetric shape: the kept) yaw [rad].
        search_yaw: for a shape that is not symmetric, first try starts every 45 deg
            over its symmetry period (two iterations each) and refine the best;
            otherwise refine from `yaw` alone.
    """
    free = [0, 1, 2] + ([3] if shape.yaw_period != 0.0 else []) + ([4] if fit_tilt else [])
    x = np.array([*position, yaw, tilt])
    if 3 in free and search_yaw:
        count = max(1, round(shape.yaw_period / (math.pi / 4.0)))
        starts = [np.array([*position, yaw + shape.yaw_period * k / count, tilt]) for k in range(count)]
        x = min(
            (_levenberg_marquardt(shape, points, optical_axis, start, free, scale, 4) for start in starts),
            key=lambda t: t[1],
        )[0]
    x, cost = _levenberg_marquardt(shape, points, optical_axis, x, free, scale, iterations)
    pose = np.eye(4)
    pose[:3, :3] = object_rotation(optical_axis, x[4], x[3])
    pose[:3, 3] = x[:3]
    d, _ = shape.distance(inverse_transform_points(pose, points))
    return PoseFit(pose, float(x[4]), math.sqrt(cost / points.shape[0]), float(np.mean(np.abs(d) <= scale)))


def _levenberg_marquardt(
    shape: ObjectShape,
    points: np.ndarray,
    axis: np.ndarray,
    x: np.ndarray,
    free: list[int],
    scale: float,
    iterations: int,
) -> tuple[np.ndarray, float]:
    """Minimise the Huber cost of the signed distances over the `free` entries of x = (t (3), yaw, tilt)."""
    n = len(free)
    damping = 1e-3
    cost, residual, jacobian = _linearise(shape, points, axis, x, scale)
    for _ in range(iterations):
        j = jacobian[:, free]
        jw = j * _huber_weights(residual, scale)[:, None]
        normal = jw.T @ j
        step = -np.linalg.solve(normal + damping * (np.diag(np.diag(normal)) + 1e-9 * np.eye(n)), jw.T @ residual)
        trial = x.copy()
        trial[free] += step
        trial_cost, trial_residual, trial_jacobian = _linearise(shape, points, axis, trial, scale)
        if trial_cost < cost:
            x, cost, residual, jacobian = trial, trial_cost, trial_residual, trial_jacobian
            damping = max(damping / 3.0, 1e-7)
            if np.linalg.norm(step[:3]) < 1e-5 and np.all(np.abs(step[3:]) < 1e-4):
                break
        else:
            damping *= 5.0
            if damping > 1e4:
                break
    return x, cost


def _huber(residual: np.ndarray, scale: float) -> np.ndarray:
    """Huber's rho of residuals [m^2]: quadratic within `scale`, linear beyond."""
    a = np.abs(residual)
    return np.where(a <= scale, residual**2, 2.0 * scale * a - scale**2)


def _huber_weights(residual: np.ndarray, scale: float) -> np.ndarray:
    return np.minimum(1.0, scale / np.maximum(np.abs(residual), 1e-12))


def _linearise(
    shape: ObjectShape, points: np.ndarray, axis: np.ndarray, x: np.ndarray, scale: float
) -> tuple[float, np.ndarray, np.ndarray]:
    """Huber cost (m^2), signed distances (N,) and their Jacobian (N, 5) w.r.t. (t, yaw, tilt).

    With q = R^T (p - t) and R = Rot(a, tilt) Rz(yaw): dq/dt = -R^T,
    dq/dyaw = (q_y, -q_x, 0) and dq/dtilt = -R^T (a x (p - t)).
    """
    rotation = object_rotation(axis, x[4], x[3])
    offset = points - x[:3]
    local = offset @ rotation
    d, gradient = shape.distance(local)
    world_gradient = gradient @ rotation.T
    jacobian = np.empty((points.shape[0], 5))
    jacobian[:, :3] = -world_gradient
    jacobian[:, 3] = gradient[:, 0] * local[:, 1] - gradient[:, 1] * local[:, 0]
    jacobian[:, 4] = -np.einsum("ni,ni->n", world_gradient, offset @ skew(axis).T)
    return float(_huber(d, scale).sum()), d, jacobian
