"""Collision avoidance as a null-space cost: distances between the robot's links, the
table, the objects and the two arms, computed with coal.

Every shape hangs from a frame of the kinematic tree: robot links use the collision
geometry Pinocchio reads from the robot's model file, objects use their description's
convex proxy, the static elements (the table) their part. A pair closer than the
activation distance d_a adds

    H = 1/2 sum (d_a - d)^2 / d_a,   dH/dq = -sum (d_a - d) / d_a * n^T (J_pa - J_pb),

with p_a, p_b the closest points and n the unit vector from p_b to p_a. It is one of the
IK's limits, a `NullSpaceCost`: the solver projects -dH/dq into the null space of its
tasks (eq. 13), so avoidance never disturbs the task itself. The scene (which shapes,
which pairs) is the POM's; distances are measured on whatever tree is asked, usually
the IK's configuration at the commanded joint angles.

Which arm a robot shape belongs to comes from the kinematic tree: the joint chain from
its link towards the base passes through one of that arm's joints.

Broad phase: every shape is bounded by a capsule (a segment and a radius). All pairs
are first compared in one vectorised step, the longer shape of a pair as its capsule
and the shorter as the sphere around its capsule (the table, a static box, as the box
itself); coal then measures only the pairs this finds within the activation distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from tutelage.description.robot import HandDescription
from tutelage.description.shapes import Box, from_coal, to_coal
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.tree import KinematicTree
from tutelage.memory.pom import PersistentObjectMemory


@dataclass
class Shape:
    """A convex collision shape carried by a tree frame.

    Attributes:
        name: e.g. "l_forearm", "red", "table".
        owner: what the shape belongs to: "left_shoulder", "left_arm", "left_hand",
            the same for "right_...", "body" (other robot links), an object's name or a
            static element's name.
        side: the arm ("left", "right") whose chain carries a robot shape, else None.
        part: "shoulder", "arm" or "hand" on an arm, "body" for other robot links,
            "object" or "static".
        frame: the tree frame that carries it.
        geometry: the coal shape.
        local: placement of the shape's origin in `frame`, shape (4, 4).
        axis: unit axis (3,) of its bounding capsule, in the shape's own frame.
        half_length: half length [m] of the bounding capsule's segment.
        radius: radius [m] of the bounding capsule.
        transform: scratch coal transform, reused at every query.
    """

    name: str
    owner: str
    side: str | None
    part: str
    frame: str
    geometry: coal.ShapeBase
    local: np.ndarray
    axis: np.ndarray
    half_length: float
    radius: float
    transform: coal.Transform3s

    @property
    def ball(self) -> float:
        """Radius [m] of the sphere about the shape's origin that bounds its capsule."""
        return self.half_length + self.radius


@dataclass(frozen=True)
class Proximity:
    """Two shapes closer than the activation distance.

    Attributes:
        a, b: the shapes.
        distance: signed distance [m], negative when they interpenetrate.
        point_a, point_b: the closest points in world coordinates, shape (3,) each.
        normal: unit vector, shape (3,), along which `distance` grows when a moves.
        activation: [m] the pair's activation distance.
    """

    a: Shape
    b: Shape
    distance: float
    point_a: np.ndarray
    point_b: np.ndarray
    normal: np.ndarray
    activation: float


class CollisionAvoidance:
    """Distances and the avoidance gradient for the robot in the POM's current scene.

    Pairs that are checked: the two arms against each other; an arm's elbow, forearm
    and hand against the torso, pedestal and head; an arm against the static elements
    and against every object it does not hold; a held object against everything else
    that is not its holding arm. Pairs between owners passed to `ignore` are skipped;
    pairs passed to `keep_apart` are avoided within a shorter distance of their own.

    Args:
        pom: the memory that knows the scene: the robot, the static elements, the objects
            and who holds them.
        activation: pairs closer than this [m] contribute to the cost.
        gain: alpha of the cost in eq. (13).

    Attributes:
        closest: the smallest distance [m] among the near pairs at the last `gradient`
            (inf if none was near).
    """

    def __init__(self, pom: PersistentObjectMemory, activation: float = 0.05, gain: float = 0.2) -> None:
        self.pom = pom
        self.activation = activation
        self.gain = gain
        self.closest = np.inf
        self.shapes: list[Shape] = self._robot_shapes()
        for element in pom.static.values():
            geometry = to_coal(element.part.shape)
            self.shapes.append(_shape(element.name, element.name, None, "static", element.name, geometry, np.eye(4)))
        self._ignored: set[frozenset[str]] = set()
        self._within: dict[frozenset[str], float] = {}
        self._request = coal.DistanceRequest()
        self._result = coal.DistanceResult()
        self._pairs: list[tuple[Shape, Shape, coal.ComputeDistance]] = []
        self.refresh()

    # -- configuration -------------------------------------------------------------------

    def ignore(self, a: str, b: str) -> None:
        """Stop avoiding contact between owners `a` and `b` (e.g. "left_hand" and "red" to grasp it)."""
        self._ignored.add(frozenset((a, b)))
        self.refresh()

    def keep_apart(self, a: str, b: str, within: float) -> None:
        """Avoid contact between owners `a` and `b` only closer than `within` [m] (at most the activation).

        For two objects that come near each other by design but must not touch: a
        bottle's mouth poured from just above a glass's rim.
        """
        if not 0.0 < within <= self.activation:
            raise ValueError(f"within must be in (0, {self.activation}] m, got {within}")
        self._ignored.discard(frozenset((a, b)))
        self._within[frozenset((a, b))] = within
        self.refresh()

    def unignore(self, a: str, b: str) -> None:
        """Avoid contact between owners `a` and `b` again."""
        self._ignored.discard(frozenset((a, b)))
        self.refresh()

    def avoided_within(self, a: str, b: str) -> float | None:
        """[m] how close owners `a` and `b` are avoided: the activation, a `keep_apart` distance, or None if ignored."""
        pair = frozenset((a, b))
        return None if pair in self._ignored else self._within.get(pair, self.activation)

    def refresh(self) -> None:
        """Re-read the POM's objects and rebuild the pairs (after objects appear, are grasped or released)."""
        known = {shape.owner for shape in self.shapes}
        for name in self.pom.objects:
            if name not in known:
                proxy = self.pom.description(name).proxy
                self.shapes.append(_shape(name, name, None, "object", name, to_coal(proxy.shape), proxy.pose()))
        self._pairs = [
            (a, b, coal.ComputeDistance(a.geometry, b.geometry))
            for i, a in enumerate(self.shapes)
            for b in self.shapes[i + 1 :]
            if self._checked(a, b)
        ]
        frames = sorted({shape.frame for shape in self.shapes})
        self._frames = frames
        frame_index = {frame: k for k, frame in enumerate(frames)}
        index = {id(shape): k for k, shape in enumerate(self.shapes)}
        self._shape_frame = np.array([frame_index[shape.frame] for shape in self.shapes])
        self._locals = np.array([shape.local for shape in self.shapes])
        # Half segment of every shape's bounding capsule, in the shape's own frame.
        self._half_segment = np.array([shape.half_length * shape.axis for shape in self.shapes])
        pair_index = np.array([(index[id(a)], index[id(b)]) for a, b, _ in self._pairs], dtype=int).reshape(-1, 2)
        self._pair_a, self._pair_b = pair_index[:, 0], pair_index[:, 1]
        radius = np.array([shape.radius for shape in self.shapes])
        ball = np.array([shape.ball for shape in self.shapes])
        # A static box (the table) is compared as the box itself against the other's ball.
        boxes = {name: e for name, e in self.pom.static.items() if isinstance(e.part.shape, Box)}
        in_box = [k for k, (a, b, _) in enumerate(self._pairs) if a.owner in boxes or b.owner in boxes]
        box_of = [boxes.get(self._pairs[k][0].owner) or boxes[self._pairs[k][1].owner] for k in in_box]
        self._box_pairs = np.array(in_box, dtype=int)
        self._box_other = np.array(
            [pair_index[k, 1] if self._pairs[k][0].owner in boxes else pair_index[k, 0] for k in in_box], dtype=int
        )
        self._box_rotation = np.array([e.pose[:3, :3] for e in box_of]).reshape(-1, 3, 3)
        self._box_origin = np.array([e.pose[:3, 3] for e in box_of]).reshape(-1, 3)
        self._box_half = np.array([e.part.shape.half_extents for e in box_of]).reshape(-1, 3)
        self._box_reach2 = (ball[self._box_other] + self.activation) ** 2
        # Every other pair: the shape with the longer capsule as a segment, the other as a ball.
        general = np.setdiff1d(np.arange(len(self._pairs)), self._box_pairs)
        longer = np.array([self.shapes[a].half_length >= self.shapes[b].half_length for a, b in pair_index[general]], dtype=bool)
        self._general = general
        self._segment = np.where(longer, self._pair_a[general], self._pair_b[general])
        self._ball = np.where(longer, self._pair_b[general], self._pair_a[general])
        self._inverse_length2 = 1.0 / np.maximum(np.array([self.shapes[i].half_length for i in self._segment]) ** 2, 1e-12)
        self._reach2 = (radius[self._segment] + ball[self._ball] + self.activation) ** 2

    # -- queries -------------------------------------------------------------------------

    def candidates(self, tree: KinematicTree) -> np.ndarray:
        """Indices of the pairs whose bounds are within the activation distance on `tree`, shape (k,).

        Also leaves the world pose of every shape, shape (n, 4, 4), in `self.world_poses`.
        """
        frames = tree.poses(self._frames)
        world = np.matmul(frames[self._shape_frame], self._locals)
        self.world_poses = world
        center = world[:, :3, 3]
        half = np.einsum("sij,sj->si", world[:, :3, :3], self._half_segment)
        seg_center, seg_half = center[self._segment], half[self._segment]
        rel = center[self._ball] - seg_center
        along = np.einsum("ki,ki->k", rel, seg_half) * self._inverse_length2
        rel -= np.minimum(np.maximum(along, -1.0), 1.0)[:, None] * seg_half
        near = self._general[np.einsum("ki,ki->k", rel, rel) < self._reach2]
        if not len(self._box_pairs):
            return near
        local = np.einsum("kij,ki->kj", self._box_rotation, center[self._box_other] - self._box_origin)
        outside = np.maximum(np.abs(local) - self._box_half, 0.0)
        near_box = self._box_pairs[np.einsum("ki,ki->k", outside, outside) < self._box_reach2]
        return np.concatenate([near, near_box])

    def proximities(self, tree: KinematicTree) -> list[Proximity]:
        """All checked pairs closer than the activation distance, at `tree`'s current state."""
        found = []
        candidates = self.candidates(tree)
        world = self.world_poses
        for k in candidates:
            a, b, compute = self._pairs[k]
            pose_a, pose_b = world[self._pair_a[k]], world[self._pair_b[k]]
            a.transform.setRotation(pose_a[:3, :3])
            a.transform.setTranslation(pose_a[:3, 3])
            b.transform.setRotation(pose_b[:3, :3])
            b.transform.setTranslation(pose_b[:3, 3])
            result = self._result
            result.clear()
            distance = compute(a.transform, b.transform, self._request, result)
            activation = self._within.get(frozenset((a.owner, b.owner)), self.activation)
            if distance < activation:
                found.append(Proximity(a, b, distance, result.getNearestPoint1(), result.getNearestPoint2(),
                                       -result.normal, activation))
        return found

    def gradient(self, configuration: Configuration) -> np.ndarray:
        """dH/dq, shape (nv,), of the avoidance cost at the configuration; sets `closest`."""
        return self.value_and_gradient(configuration)[1]

    def value_and_gradient(self, configuration: Configuration) -> tuple[float, np.ndarray]:
        """H and dH/dq, shape (nv,), of the avoidance cost at the configuration; sets `closest`."""
        tree = configuration.tree
        value, grad = 0.0, np.zeros(tree.robot.nv)
        closest = np.inf
        for p in self.proximities(tree):
            closest = min(closest, p.distance)
            depth = (p.activation - p.distance) / p.activation
            value += 0.5 * depth * (p.activation - p.distance)
            jacobian = tree.point_jacobian(p.a.frame, p.point_a) - tree.point_jacobian(p.b.frame, p.point_b)
            grad -= depth * (p.normal @ jacobian)
        self.closest = closest
        return value, grad

    # -- internals -----------------------------------------------------------------------

    def _robot_shapes(self) -> list[Shape]:
        """The robot's collision geometry from its model file, each with its arm and part."""
        robot = self.pom.robot
        shapes = []
        for geom in robot.geometry.geometryObjects:
            frame = robot.model.frames[geom.parentFrame]
            local = (frame.placement.inverse() * geom.placement).homogeneous
            side, part = arm_part(robot.model, robot.description.hands, geom.parentJoint)
            owner = "body" if side is None else f"{side}_{part}"
            shapes.append(_shape(geom.name, owner, side, part, frame.name, geom.geometry, local))
        return shapes

    def _checked(self, a: Shape, b: Shape) -> bool:
        """Whether the pair (a, b) is avoided (see the class docstring)."""
        if frozenset((a.owner, b.owner)) in self._ignored:
            return False
        if a.side is None and b.side is None:
            robot_free = "body" in (a.part, b.part)
            return not robot_free and (self._held(a) is not None or self._held(b) is not None)
        if a.side is None:
            a, b = b, a
        if b.side is not None:
            return a.side != b.side
        if b.part == "body":
            return a.part != "shoulder"
        return self._held(b) != a.side

    def _held(self, shape: Shape) -> str | None:
        """The side holding the object `shape` belongs to, or None (also for non-objects)."""
        return self.pom.holder(shape.owner) if shape.part == "object" else None


def arm_part(model: pin.Model, hands: dict[str, HandDescription], joint: int) -> tuple[str | None, str]:
    """(side, part) of a robot link moved by Pinocchio joint `joint`, from the joint tree.

    Walks from `joint` towards the base; the first joint of an arm it meets names the
    part: the arm's last joint (the wrist, also for any joint below it) "hand", its
    first three "shoulder", the others "arm". A link that no arm joint moves is
    (None, "body").
    """
    arms = {side: [model.getJointId(j) for j in hand.arm_joints] for side, hand in hands.items()}
    while joint != 0:
        for side, joints in arms.items():
            if joint in joints:
                k = joints.index(joint)
                return side, "hand" if k == len(joints) - 1 else ("shoulder" if k < 3 else "arm")
        joint = model.parents[joint]
    return None, "body"


def _shape(
    name: str, owner: str, side: str | None, part: str, frame: str, geometry: coal.ShapeBase, local: np.ndarray
) -> Shape:
    axis, half_length, radius = from_coal(geometry).bounding_capsule()
    return Shape(name, owner, side, part, frame, geometry, local, axis, half_length, radius, coal.Transform3s())
