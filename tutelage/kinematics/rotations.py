"""Rotation matrices of rotation vectors, in plain floats, for the loop's per-observation calls.

`rotation_vector_matrix` is scipy's `Rotation.from_rotvec(v).as_matrix()` written out:
the same quaternion (its half-angle scale by the same series below 1e-3 rad) and the same
products, in the same order, so the same bits; without scipy's per-call cost (tens of
microseconds, a sixth of the loop when every observation paid it).
"""

from __future__ import annotations

import math

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def rotation_vector_matrix(x: float, y: float, z: float) -> Matrix3:
    """The rotation matrix (3 rows of 3) turning by |v| [rad] about v = (x, y, z), as scipy computes it."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle <= 1e-3:  # scipy's small-angle series of sin(angle / 2) / angle
        angle2 = angle * angle
        scale = 0.5 - angle2 / 48 + angle2 * angle2 / 3840
    else:
        scale = math.sin(angle / 2) / angle
    qx, qy, qz, qw = scale * x, scale * y, scale * z, math.cos(angle / 2)
    x2, y2, z2, w2 = qx * qx, qy * qy, qz * qz, qw * qw
    xy, zw, xz, yw, yz, xw = qx * qy, qz * qw, qx * qz, qy * qw, qy * qz, qx * qw
    return ((x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)),
            (2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)),
            (2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2))
