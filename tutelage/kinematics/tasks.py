"""Task descriptors: coordinates relating any frame of the kinematic tree to any other.

Each task maps the tree's state to a small vector x (its `value`) and gives the Jacobian
dx/dq, shape (dim, nv). Relative tasks follow eq. (11)-(12) of the paper: frame 2
expressed in frame 1, with the w1 x r12 term, so that both frames may move. Because
objects are nodes of the same tree, a task on an object moves whatever chain carries it.

Angles are in radians; components marked periodic are compared modulo 2 pi. A task
whose coordinates live on a group (`Orientation`, on the rotation group) takes its
differences and steps there (`difference`, `integrate`).

A task's identity is its `key`, a frozen dataclass of its kind, its frames and what
selects its coordinates: two tasks with equal keys are the same task (a controller
pursues it once), whatever their display `name`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tutelage.kinematics.tree import WORLD, KinematicTree, cross, skew

_AXES = {"x": 0, "y": 1, "z": 2}


def _unit(v: np.ndarray | tuple[float, float, float]) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _relative_angular(tree: KinematicTree, frame: str, relative_to: str) -> np.ndarray:
    """Angular Jacobian of `frame` relative to `relative_to`, (3, nv), in world coordinates."""
    dw = tree.jacobian(frame)[3:]
    return dw if relative_to == WORLD else dw - tree.jacobian(relative_to)[3:]


def _axis_key(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


@dataclass(frozen=True)
class TaskKey:
    """The identity of a task; each kind of task has its own subclass."""


@dataclass(frozen=True)
class PositionKey(TaskKey):
    """A `Position`: its frame, reference frame and selected components ("xyz", "xy", ...)."""

    frame: str
    relative_to: str
    components: str


@dataclass(frozen=True)
class InclinationKey(TaskKey):
    """An `Inclination`: its frame and unit axis, the reference frame and its unit axis."""

    frame: str
    axis: tuple[float, float, float]
    relative_to: str
    reference_axis: tuple[float, float, float]


@dataclass(frozen=True)
class TiltKey(TaskKey):
    """A `Tilt`: its frame and unit axis, and the reference frame."""

    frame: str
    axis: tuple[float, float, float]
    relative_to: str


@dataclass(frozen=True)
class ViewedAngleKey(TaskKey):
    """A `ViewedAngle`: its frame, reference frame and the world axis it is seen along."""

    frame: str
    relative_to: str
    view_axis: tuple[float, float, float]


@dataclass(frozen=True)
class PolarKey(TaskKey):
    """A `Polar` direction: its frame and unit axis, and the reference frame."""

    frame: str
    axis: tuple[float, float, float]
    relative_to: str


@dataclass(frozen=True)
class OrientationKey(TaskKey):
    """An `Orientation`: its frame and reference frame."""

    frame: str
    relative_to: str


@dataclass(frozen=True)
class PostureKey(TaskKey):
    """A `Posture`: the indices of its joints in the configuration vector."""

    joints: tuple[int, ...]


@dataclass(frozen=True)
class GazeKey(TaskKey):
    """A `Gaze`: the camera's optical frame and the frame it looks at."""

    camera_frame: str
    target: str


@dataclass(frozen=True)
class StackedKey(TaskKey):
    """A `Stacked` task: the keys of its parts, in order."""

    parts: tuple[TaskKey, ...]


def _rows(components: str) -> np.ndarray:
    if not components or any(c not in _AXES for c in components) or len(set(components)) != len(components):
        raise ValueError(f"components must be a selection of 'xyz' without repeats, got {components!r}")
    return np.array([_AXES[c] for c in components])


class Task(ABC):
    """A task descriptor x = f(tree) with Jacobian J = dx/dq.

    Subclasses implement `evaluate` (value and Jacobian together, sharing the work) and
    may override `value` where the value alone is cheaper.

    Attributes:
        key: the task's identity (see the module docstring).
        name: a readable name, e.g. "red.bottom@green.top".
        dim: number of coordinates.
        periodic: (dim,) bool, which coordinates are angles compared modulo 2 pi.
    """

    key: TaskKey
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

    def integrate(self, value: np.ndarray, step: np.ndarray) -> np.ndarray:
        """The coordinates, shape (dim,), reached from `value` by a step (dim,) in the sense of `difference`."""
        return value + step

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
        self.key = PositionKey(frame, relative_to, components)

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
        self.key = InclinationKey(frame, _axis_key(self.axis), relative_to, _axis_key(self.reference_axis))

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


class Tilt(Task):
    """2-D: how far an axis of `frame` leans, as its x and y components in `relative_to`'s frame.

    x = S R_ref^T a, with a the unit axis in world coordinates and S the selection of x
    and y; (0, 0) is upright (or upside down). J = -S R_ref^T [a]x (J_Ra - J_Rref). Unlike
    `Inclination`, whose angle is a cone at 0, it is smooth everywhere, so that a
    movement holding an object upright is a differentiable function of its targets
    (`tutelage.control.rollout`).
    """

    def __init__(self, frame: str, axis: tuple[float, float, float] = (0, 0, 1), relative_to: str = WORLD) -> None:
        self.frame, self.relative_to = frame, relative_to
        self.axis = _unit(axis)
        self.dim = 2
        self.periodic = np.zeros(2, dtype=bool)
        self.name = f"tilt({frame}~{relative_to})"
        self.key = TiltKey(frame, _axis_key(self.axis), relative_to)

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        a = tree.pose(self.frame)[:3, :3] @ self.axis
        to_ref = tree.pose(self.relative_to)[:3, :3].T
        dw = _relative_angular(tree, self.frame, self.relative_to)
        return (to_ref @ a)[:2], -(to_ref @ skew(a))[:2] @ dw


class ViewedAngle(Task):
    """1-D: the signed angle [rad] from `relative_to`'s up axis to `frame`'s, seen along a world axis.

    Both up axes (local z) are projected onto the plane normal to `view_axis` (the
    camera's viewing axis); x = atan2(a . (w x u), w . u) with u, w the projections of
    `frame`'s and `relative_to`'s up axes. It is the angle space `L1.angle@L2` of the
    task-space pool (`tutelage.learning.task_space_pool`): the tilt a camera sees, as
    when a bottle is tipped over a glass. With s, c the two arguments of atan2,
    J = [(c (a x w) - s w)^T J_u + (c (u x a) - s u)^T J_w] / (s^2 + c^2), where
    J_u = -P [z_f]x J_Rf and J_w = -P [z_r]x J_Rr, P = I - a a^T.
    """

    def __init__(self, frame: str, relative_to: str = WORLD, view_axis: tuple[float, float, float] = (1, 0, 0)) -> None:
        self.frame, self.relative_to = frame, relative_to
        self.view_axis = _unit(view_axis)
        self.dim = 1
        self.periodic = np.ones(1, dtype=bool)
        self.wraps = True
        self.name = f"{frame}.angle@{relative_to}"
        self.key = ViewedAngleKey(frame, relative_to, _axis_key(self.view_axis))

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        a = self.view_axis
        project = np.eye(3) - np.outer(a, a)
        up, reference_up = tree.pose(self.frame)[:3, 2], tree.pose(self.relative_to)[:3, 2]
        u, w = project @ up, project @ reference_up
        s, c = float(a @ cross(w, u)), float(w @ u)
        norm2 = s * s + c * c
        value = np.array([math.atan2(s, c)])
        if norm2 < 1e-12:  # an up axis along the view: the angle is undefined
            return value, np.zeros((1, tree.robot.nv))
        j_u = -project @ skew(up) @ tree.jacobian(self.frame)[3:]
        j_w = -project @ skew(reference_up) @ tree.jacobian(self.relative_to)[3:]
        row = ((c * cross(a, w) - s * w) @ j_u + (c * cross(u, a) - s * u) @ j_w) / norm2
        return value, row[None, :]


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
        self.key = PolarKey(frame, _axis_key(self.axis), relative_to)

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
    """3-D: the rotation of `frame` relative to `relative_to`, on the rotation group [rad].

    x = log(R_1^T R_2), the rotation vector (unit axis times angle, |x| <= pi) of frame 2
    in frame 1. Differences and steps are taken on the group, not on the coordinates:
    difference(x*, x) = log(R(x*) R(x)^T), the rotation that takes the current orientation
    to the target, expressed in frame 1; J = R_1^T (J_R2 - J_R1), the relative angular
    velocity in frame 1, is what that difference changes by to first order. Unlike Euler
    angles, this has no singular orientation.
    """

    def __init__(self, frame: str, relative_to: str = WORLD) -> None:
        self.frame, self.relative_to = frame, relative_to
        self.dim = 3
        self.periodic = np.zeros(3, dtype=bool)
        self.name = f"orientation({frame}@{relative_to})"
        self.key = OrientationKey(frame, relative_to)

    def frames(self) -> tuple[str, ...]:
        return (self.frame, self.relative_to)

    def _relative(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        r1 = tree.pose(self.relative_to)[:3, :3]
        return r1, r1.T @ tree.pose(self.frame)[:3, :3]

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        r1, rel = self._relative(tree)
        return pin.log3(rel), r1.T @ _relative_angular(tree, self.frame, self.relative_to)

    def value(self, tree: KinematicTree) -> np.ndarray:
        return pin.log3(self._relative(tree)[1])

    def difference(self, target: np.ndarray, value: np.ndarray) -> np.ndarray:
        """log(R(target) R(value)^T), shape (3,): the rotation from value to target, in frame 1."""
        return pin.log3(pin.exp3(np.asarray(target, dtype=float)) @ pin.exp3(np.asarray(value, dtype=float)).T)

    def integrate(self, value: np.ndarray, step: np.ndarray) -> np.ndarray:
        """log(exp(step) R(value)), shape (3,): `value` turned by the rotation vector `step` in frame 1."""
        return pin.log3(pin.exp3(np.asarray(step, dtype=float)) @ pin.exp3(np.asarray(value, dtype=float)))


class Posture(Task):
    """Joint angles of the selected joints [rad]: x = q[joints], J = selection rows."""

    def __init__(self, joints: list[int], nv: int, name: str = "posture") -> None:
        self.joints = np.asarray(joints, dtype=int)
        self.dim = len(self.joints)
        self.periodic = np.zeros(self.dim, dtype=bool)
        self.name = name
        self.key = PostureKey(tuple(int(j) for j in self.joints))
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
        self.key = GazeKey(camera_frame, target)

    def frames(self) -> tuple[str, ...]:
        return (self.camera_frame, self.target)

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        u, du = self._position.relative(tree)
        z = max(float(u[2]), 1e-6)
        return u[:2] / z, (du[:2] * z - np.outer(u[:2], du[2])) / z**2


class Stacked(Task):
    """Several tasks as one, their coordinates one after another (dim = the sum of theirs).

    For what one movement drives together, such as a pour's relative position (3,) and
    the bottle's viewed angle (1,): an attractor rollout then moves them as one vector.
    """

    def __init__(self, *tasks: Task) -> None:
        if len(tasks) < 2:
            raise ValueError(f"a stacked task needs at least two tasks, got {len(tasks)}")
        self.tasks = tasks
        self.dim = sum(task.dim for task in tasks)
        self.periodic = np.concatenate([task.periodic for task in tasks])
        self.wraps = any(task.wraps for task in tasks)
        self.name = " + ".join(task.name for task in tasks)
        self.key = StackedKey(tuple(task.key for task in tasks))
        self._splits = np.cumsum([task.dim for task in tasks])[:-1]

    def split(self, x: np.ndarray) -> list[np.ndarray]:
        """The coordinates (dim,) as each part's, shapes (dim_i,)."""
        return np.split(np.asarray(x, dtype=float), self._splits)

    def frames(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(frame for task in self.tasks for frame in task.frames()))

    def evaluate(self, tree: KinematicTree) -> tuple[np.ndarray, np.ndarray]:
        parts = [task.evaluate(tree) for task in self.tasks]
        return np.concatenate([value for value, _ in parts]), np.vstack([jacobian for _, jacobian in parts])

    def value(self, tree: KinematicTree) -> np.ndarray:
        return np.concatenate([task.value(tree) for task in self.tasks])

    def difference(self, target: np.ndarray, value: np.ndarray) -> np.ndarray:
        return np.concatenate([task.difference(a, b)
                               for task, a, b in zip(self.tasks, self.split(target), self.split(value), strict=True)])

    def integrate(self, value: np.ndarray, step: np.ndarray) -> np.ndarray:
        return np.concatenate([task.integrate(a, b)
                               for task, a, b in zip(self.tasks, self.split(value), self.split(step), strict=True)])
