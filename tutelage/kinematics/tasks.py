"""Task descriptors: coordinates relating any frame of the kinematic tree to any other.

Each task maps the tree's state to a small vector x (its `value`) and gives the Jacobian
dx/dq, shape (dim, nv). Relative tasks follow eq. (11)-(12) of the paper: frame 2
expressed in frame 1, with the w1 x r12 term, so that both frames may move. Because
objects are nodes of the same tree, a task on an object moves whatever chain carries it.

Angles are in radians; components marked periodic are compared modulo 2 pi.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from tutelage.kinematics.tree import WORLD, KinematicTree, cross, skew

_AXES = {"x": 0, "y": 1, "z": 2}


def _unit(v: np.ndarray | tuple[float, float, float]) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _relative_angular(tree: KinematicTree, frame: str, relative_to: str) -> np.ndarray:
    """Angular Jacobian of `frame` relative to `relative_to`, (3, nv), in world coordinates."""
    dw = tree.jacobian(frame)[3:]
    return dw if relative_to == WORLD else dw - tree.jacobian(relative_to)[3:]


def _rows(components: str) -> np.ndarray:
    if not components or any(c not in _AXES for c in components) or len(set(components)) != len(components):
        raise ValueError(f"components must be a selection of 'xyz' without repeats, got {components!r}")
    return np.array([_AXES[c] for c in components])


class Task(ABC):
    """A task descriptor x = f(tree) with Jacobian J = dx/dq.

    Subclasses implement `evaluate` (value and Jacobian together, sharing the work) and
    may override `value` where the value alone is cheaper.

    Attributes:
        name: a readable name, e.g. "red.bottom@green.top".
        dim: number of coordinates.
        periodic: (dim,) bool, which coordinates are angles compared modulo 2 pi.
    """

    name: str
    dim: int
    periodic: np.ndarray
    wraps: bool = False

    @abstractmethod
    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        """Current task coordinates, shape (dim,), and the task Jacobian dx/dq, shape (dim, nv)."""

    def value(self, tree: KinematicTree) -> np.ndarray:
        """Current task coordinates, shape (dim,)."""
        return self.evaluate(tree)[0]

    def jacobian(self, tree: KinematicTree) -> np.ndarray:
        """Task Jacobian dx/dq, shape (dim, nv)."""
        return self.evaluate(tree)[1]

    def difference(self, target: np.ndarray, value: np.ndarray) -> np.ndarray:
        """target - value, shape (dim,), periodic coordinates wrapped to [-pi, pi)."""
        delta = target - value
        if self.wraps:
            delta = np.where(self.periodic, (delta + np.pi) % (2.0 * np.pi) - np.pi, delta)
        return delta

    def frames(self) -> tuple[str, ...]:
        """The tree frames this task reads."""
        return ()


class Position(Task):
    """Position of `frame`'s origin in the frame `relative_to`, eq. (11)-(12).

    x = A_10 (r_02 - r_01);  J = A_10 (J_T2 - J_T1 + [r_12]x J_R1), where 1 is
    `relative_to` and 2 is `frame`. `components` selects coordinates, e.g. "xy".
    """

    def __init__(self, frame: str, relative_to: str = WORLD, components: str = "xyz") -> None:
        self.frame, self.relative_to = frame, relative_to
        self.rows = _rows(components)
        self.dim = len(self.rows)
        self.periodic = np.zeros(self.dim, dtype=bool)
        suffix = "" if components == "xyz" else f"[{components}]"
        self.name = f"{frame}@{relative_to}{suffix}"

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    def relative(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        """All three coordinates and their Jacobian: shapes (3,) and (3, nv)."""
        j2 = tree.jacobian(self.frame)[:3]
        if self.relative_to == WORLD:
            return tree.position(self.frame), j2
        ref = tree.pose(self.relative_to)
        r12 = tree.position(self.frame) - ref[:3, 3]
        a10 = ref[:3, :3].T
        j1 = tree.jacobian(self.relative_to)
        return a10 @ r12, a10 @ (j2 - j1[:3] + skew(r12) @ j1[3:])

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        value, jacobian = self.relative(tree)
        return value[self.rows], jacobian[self.rows]

    def value(self, tree: KinematicTree) -> np.ndarray:
        ref = tree.pose(self.relative_to)
        return (ref[:3, :3].T @ (tree.position(self.frame) - ref[:3, 3]))[self.rows]


class Inclination(Task):
    """1-D: the angle between an axis of `frame` and an axis of `relative_to` [rad].

    x = acos(a . b) with a, b the two unit axes in world coordinates;
    J = -n^T (J_Ra - J_Rb) with n = a x b / |a x b|. At x = 0 the gradient direction is
    undefined and the Jacobian is zero: the task is then met.
    """

    def __init__(
        self,
        frame: str,
        axis: tuple[float, float, float] = (0, 0, 1),
        relative_to: str = WORLD,
        reference_axis: tuple[float, float, float] = (0, 0, 1),
    ) -> None:
        self.frame, self.relative_to = frame, relative_to
        self.axis, self.reference_axis = _unit(axis), _unit(reference_axis)
        self.dim = 1
        self.periodic = np.zeros(1, dtype=bool)
        self.name = f"inclination({frame}~{relative_to})"

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    def _axes(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        return tree.pose(self.frame)[:3, :3] @ self.axis, tree.pose(self.relative_to)[:3, :3] @ self.reference_axis

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        a, b = self._axes(tree)
        value = np.array([math.acos(min(1.0, max(-1.0, float(a @ b))))])
        n = cross(a, b)
        sin = math.sqrt(float(n @ n))
        if sin < 1e-9:
            return value, np.zeros((1, tree.robot.nv))
        dw = _relative_angular(tree, self.frame, self.relative_to)
        return value, -((n / sin) @ dw)[None, :]


class Polar(Task):
    """2-D: the direction of an axis of `frame`, in spherical angles in `relative_to` [rad].

    With u the axis in `relative_to` coordinates: x = (polar angle from its z axis,
    azimuth about its z axis). The azimuth is periodic and undefined at the pole.
    """

    def __init__(self, frame: str, axis: tuple[float, float, float] = (0, 0, 1), relative_to: str = WORLD) -> None:
        self.frame, self.relative_to = frame, relative_to
        self.axis = _unit(axis)
        self.dim = 2
        self.periodic = np.array([False, True])
        self.wraps = True
        self.name = f"polar({frame}@{relative_to})"

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    def _direction(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rb = tree.pose(self.relative_to)[:3, :3]
        a_world = tree.pose(self.frame)[:3, :3] @ self.axis
        return rb.T @ a_world, a_world, rb

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        u, a_world, rb = self._direction(tree)
        ux, uy, uz = (float(c) for c in u)
        rho2 = ux * ux + uy * uy
        rho = math.sqrt(rho2)
        value = np.array([math.atan2(rho, uz), math.atan2(uy, ux)])
        if rho < 1e-9:
            return value, np.zeros((2, tree.robot.nv))
        dw = _relative_angular(tree, self.frame, self.relative_to)
        du = -rb.T @ skew(a_world) @ dw
        d_polar = np.array([ux * uz / rho, uy * uz / rho, -rho]) / (rho2 + uz * uz)
        d_azimuth = np.array([-uy, ux, 0.0]) / rho2
        return value, np.vstack([d_polar @ du, d_azimuth @ du])


class Orientation(Task):
    """3-D: orientation of `frame` in `relative_to` as XYZ Euler angles [rad].

    R = R_1^T R_2 = Rx(a) Ry(b) Rz(c). The Euler rates follow from the relative angular
    velocity in frame 1: w = E [a', b', c'] with E = [e_x, Rx(a) e_y, Rx(a) Ry(b) e_z].
    Singular at b = +-pi/2; choose frames so that targets stay away from it.
    """

    def __init__(self, frame: str, relative_to: str = WORLD, components: str = "xyz") -> None:
        self.frame, self.relative_to = frame, relative_to
        self.rows = _rows(components)
        self.dim = len(self.rows)
        self.periodic = np.ones(self.dim, dtype=bool)
        self.wraps = True
        self.name = f"orientation({frame}@{relative_to})"

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    @staticmethod
    def euler(rotation: np.ndarray) -> np.ndarray:
        """XYZ Euler angles (a, b, c), shape (3,), of R = Rx(a) Ry(b) Rz(c)."""
        r = rotation.tolist()
        return np.array(
            [
                math.atan2(-r[1][2], r[2][2]),
                math.asin(min(1.0, max(-1.0, r[0][2]))),
                math.atan2(-r[0][1], r[0][0]),
            ]
        )

    def _relative(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        r1 = tree.pose(self.relative_to)[:3, :3]
        return r1, r1.T @ tree.pose(self.frame)[:3, :3]

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        r1, rel = self._relative(tree)
        angles = self.euler(rel)
        a, b = float(angles[0]), float(angles[1])
        ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        rates = np.array(
            [
                [1.0, 0.0, sb],
                [0.0, ca, -sa * cb],
                [0.0, sa, ca * cb],
            ]
        )
        dw = r1.T @ _relative_angular(tree, self.frame, self.relative_to)
        return angles[self.rows], np.linalg.solve(rates, dw)[self.rows]


class Posture(Task):
    """Joint angles of the selected joints [rad]: x = q[joints], J = selection rows."""

    def __init__(self, joints: list[int], nv: int, name: str = "posture") -> None:
        self.joints = np.asarray(joints, dtype=int)
        self.dim = len(self.joints)
        self.periodic = np.zeros(self.dim, dtype=bool)
        self.name = name
        self._jacobian = np.zeros((self.dim, nv))
        self._jacobian[np.arange(self.dim), self.joints] = 1.0

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        return tree.q[self.joints], self._jacobian


class Gaze(Task):
    """2-D: where a target frame appears to a camera, in normalised image coordinates.

    With u the target's position in the camera's optical frame (z forward, x right,
    y down): x = (u_x / u_z, u_y / u_z). Zero means the camera axis passes through the
    target. Its Jacobian follows from the relative position Jacobian of eq. (12).
    """

    def __init__(self, camera_frame: str, target: str) -> None:
        self.camera_frame, self.target = camera_frame, target
        self._position = Position(target, relative_to=camera_frame)
        self.dim = 2
        self.periodic = np.zeros(2, dtype=bool)
        self.name = f"gaze({camera_frame}->{target})"

    def frames(self) -> tuple[str, ...]:
        return (self.camera_frame, self.target)

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        u, du = self._position.relative(tree)
        z = max(float(u[2]), 1e-6)
        return u[:2] / z, (du[:2] * z - np.outer(u[:2], du[2])) / z**2
