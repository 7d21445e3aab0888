"""One kinematic tree for the robot and everything it knows about.

The robot's links come from Pinocchio, built from the robot's one model file. Every
other frame (an object, a feature point of an object, a grasp target) is a rigid *node*
with a parent (the world, a robot frame or another node) and a fixed placement in that
parent. Re-parenting a node is an explicit operation that keeps its world pose: this is
how a grasped object becomes part of the robot's body (the paper's body schema, Sect.
5.4), and then any task on the object moves whatever chain carries it.

A tree can *mirror* another: take over its nodes (names, parents, local placements)
while keeping its own robot configuration. This is how the IK's configuration follows
the robot's memory: the same objects in the same places, the robot at its commanded
joint angles rather than the sensed ones.

Conventions: poses are homogeneous transforms, shape (4, 4), of a frame in the world;
Jacobians are (6, nv) with the linear velocity of the frame's origin in rows 0-2 and
the angular velocity in rows 3-5, both in world coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tutelage.description.robot import RobotDescription
from tutelage.description.tutor import TutorDescription

WORLD = "world"
_IDENTITY = np.eye(4)
_IDENTITY.flags.writeable = False


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v]x, shape (3, 3), of a vector v, shape (3,)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for two vectors of shape (3,) (numpy's general np.cross is ten times slower)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def inverse(pose: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform, shape (4, 4)."""
    out = np.empty((4, 4))
    rt = pose[:3, :3].T
    out[:3, :3] = rt
    out[:3, 3] = -rt @ pose[:3, 3]
    out[3] = (0.0, 0.0, 0.0, 1.0)
    return out


class RobotKinematics:
    """A body's Pinocchio model and collision geometry, built from its description file.

    The description is the robot's (`RobotDescription`) or, for the tutor's body,
    a `TutorDescription`: anything with `mjcf_path`, `rest_vector` and `named_frames`.
    """

    def __init__(self, description: RobotDescription | TutorDescription) -> None:
        path = str(description.mjcf_path)
        self.description = description
        self.model = pin.buildModelFromMJCF(path)
        self.data = self.model.createData()
        self.geometry = pin.buildGeomFromMJCF(self.model, path, pin.GeometryType.COLLISION)
        self.joint_names: list[str] = list(self.model.names)[1:]
        self.nv: int = self.model.nv
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self._frame_ids = {f.name: i for i, f in enumerate(self.model.frames)}
        self._joint_index = {name: i for i, name in enumerate(self.joint_names)}
        for frame in description.named_frames():
            self.frame_id(frame)

    def frame_id(self, name: str) -> int:
        """Pinocchio frame index of a named body, joint or site of the robot."""
        try:
            return self._frame_ids[name]
        except KeyError:
            raise KeyError(f"robot {self.model.name!r} has no frame {name!r}") from None

    def has_frame(self, name: str) -> bool:
        return name in self._frame_ids

    def joint_index(self, name: str) -> int:
        """Index of a joint in the configuration vector."""
        try:
            return self._joint_index[name]
        except KeyError:
            raise KeyError(f"robot {self.model.name!r} has no joint {name!r}") from None


@dataclass
class Node:
    """A rigid frame of the tree that is not a robot link.

    Attributes:
        parent: WORLD, a robot frame name or another node's name.
        local: placement in the parent frame, shape (4, 4).
        frame_id: the Pinocchio frame that mirrors this node (see `KinematicTree`).
        revision: the tree's revision at this node's last change of parent or placement.
    """

    parent: str
    local: np.ndarray
    frame_id: int
    revision: int


class KinematicTree:
    """Robot links and rigid nodes in one tree; poses and Jacobians of any frame.

    The logical tree is `nodes` (each with a parent and a local placement). Every node
    is mirrored by an operational frame of the robot's Pinocchio model, attached to the
    joint its chain hangs from (joint 0 for the world) at the chain's composed
    placement, so that Pinocchio computes the poses and Jacobians of robot links and
    nodes alike in one pass. A change of a node marks it and the nodes below it stale;
    a stale node's frame is re-flattened when it is next read (`frame_id`, `pose`,
    `jacobian`), so the many nodes nobody reads in a control period (most feature
    points) cost nothing when their object moves.

    Call `update(q)` after the robot's configuration changes.

    Attributes:
        revision: counts changes to the nodes (added, removed, moved, re-parented).
    """

    def __init__(self, robot: RobotKinematics) -> None:
        self.robot = robot
        self.nodes: dict[str, Node] = {}
        self.q = robot.description.rest_vector(robot.joint_names)
        self.revision = 0
        self._children: dict[str, list[str]] = {}
        self._spare_frames: list[int] = []
        self._pose_cache: dict[str, np.ndarray] = {WORLD: _IDENTITY}
        self._stale: set[str] = set()  # nodes whose Pinocchio frame is out of date; with a node, all below it
        self._mirrored: tuple[int, int] | None = None
        self._copied: dict[str, int] = {}
        self.update(self.q)

    # -- structure -----------------------------------------------------------------------

    def has(self, name: str) -> bool:
        """Whether `name` is a frame of the tree (world, robot frame or node)."""
        return name == WORLD or name in self.nodes or self.robot.has_frame(name)

    def add(self, name: str, parent: str, local: np.ndarray) -> None:
        """Add a node `name` under `parent` at placement `local`, shape (4, 4)."""
        if self.has(name):
            raise ValueError(f"frame {name!r} is already in the tree")
        self._require(parent)
        if self._spare_frames:
            frame_id = self._spare_frames.pop()
        else:
            model = self.robot.model
            frame_id = model.addFrame(pin.Frame(f"node:{len(model.frames)}", 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
            self.robot.data = model.createData()
            self.update(self.q)
        self.revision += 1
        self.nodes[name] = Node(parent, np.array(local, dtype=float), frame_id, self.revision)
        self._children.setdefault(parent, []).append(name)
        self._stale.add(name)

    def remove(self, name: str) -> None:
        """Remove node `name` and every node below it."""
        node = self._node(name)
        for child in self.children(name):
            self.remove(child)
        del self.nodes[name]
        self._children[node.parent].remove(name)
        self._children.pop(name, None)
        self._spare_frames.append(node.frame_id)
        self._pose_cache.pop(name, None)
        self._stale.discard(name)
        self.revision += 1

    def reparent(self, name: str, parent: str) -> None:
        """Make `parent` the parent of node `name`, keeping the node's world pose."""
        node = self._node(name)
        self._require(parent)
        ancestor = parent
        while ancestor in self.nodes:
            if ancestor == name:
                raise ValueError(f"cannot put {name!r} under {parent!r}: {parent!r} hangs below {name!r}")
            ancestor = self.nodes[ancestor].parent
        world_pose = self.pose(name)
        self._place(name, parent, inverse(self.pose(parent)) @ world_pose)

    def set_world_pose(self, name: str, pose: np.ndarray) -> None:
        """Place node `name` so that its world pose is `pose`, shape (4, 4); its parent stays."""
        node = self._node(name)
        self._place(name, node.parent, np.array(pose, dtype=float) if node.parent == WORLD else inverse(self.pose(node.parent)) @ pose)

    def put_at(self, name: str, parent: str, pose: np.ndarray) -> None:
        """Hang node `name` under `parent` at world pose `pose`, shape (4, 4), adding it or moving it there."""
        if name in self.nodes:
            self.remove(name)
        self.add(name, parent, inverse(self.pose(parent)) @ pose)

    def mirror(self, source: KinematicTree) -> None:
        """Give this tree the nodes of `source`: the same names, parents and local placements.

        The robot configuration stays this tree's own, so a node carried by a robot link
        (a grasped object) sits where this tree's link is. Robot frames must be the same
        in both (trees of one robot description). Only the nodes changed since the last
        mirror of `source` are placed again (by their revisions), so calling it every
        control period costs little.
        """
        key = (id(source), source.revision)
        if self._mirrored == key:
            return
        if self._mirrored is None or self._mirrored[0] != id(source):
            self._copied = {}
        placed: set[str] = set()

        def place(name: str) -> None:
            node = source.nodes[name]
            if node.parent in source.nodes and node.parent not in placed:
                place(node.parent)
            placed.add(name)
            if self._copied.get(name) == node.revision:
                return
            if name in self.nodes:
                self._place(name, node.parent, node.local.copy())
            else:
                self.add(name, node.parent, node.local)
            self._copied[name] = node.revision

        for name in source.nodes:
            if name not in placed:
                place(name)
        for name in [n for n in self.nodes if n not in source.nodes]:
            if name in self.nodes:
                self.remove(name)
        self._copied = {name: revision for name, revision in self._copied.items() if name in self.nodes}
        self._mirrored = key

    def parent(self, name: str) -> str:
        return self._node(name).parent

    def children(self, name: str) -> list[str]:
        """The nodes directly below `name`."""
        return list(self._children.get(name, ()))

    def root(self, name: str) -> str:
        """The robot frame or WORLD from which the chain of `name` hangs."""
        while name in self.nodes:
            name = self.nodes[name].parent
        return name

    # -- kinematics ----------------------------------------------------------------------

    def update(self, q: np.ndarray) -> None:
        """Set the robot's configuration, shape (nv,), and recompute all frames."""
        self.q = np.asarray(q, dtype=float)
        model, data = self.robot.model, self.robot.data
        pin.computeJointJacobians(model, data, self.q)
        pin.updateFramePlacements(model, data)
        self._pose_cache = {WORLD: _IDENTITY}

    def frame_id(self, name: str) -> int:
        """The Pinocchio frame of a robot frame or node (not of WORLD), brought up to date."""
        node = self.nodes.get(name)
        if node is not None:
            if name in self._stale:
                self._flatten(name)
            return node.frame_id
        if not self.robot.has_frame(name):
            raise KeyError(f"no frame {name!r} in the kinematic tree (robot links, objects, feature points)")
        return self.robot.frame_id(name)

    def pose(self, name: str) -> np.ndarray:
        """World pose of frame `name`, shape (4, 4)."""
        cached = self._pose_cache.get(name)
        if cached is None:
            cached = self.robot.data.oMf[self.frame_id(name)].homogeneous
            self._pose_cache[name] = cached
        return cached

    def poses(self, names: list[str]) -> np.ndarray:
        """World poses of several frames (robot frames or nodes, not WORLD), shape (n, 4, 4)."""
        placements = self.robot.data.oMf
        return np.array([placements[self.frame_id(name)].homogeneous for name in names])

    def position(self, name: str) -> np.ndarray:
        """World position of frame `name`'s origin, shape (3,)."""
        return self.pose(name)[:3, 3]

    def jacobian(self, name: str) -> np.ndarray:
        """Jacobian of frame `name`, shape (6, nv): origin velocity and angular velocity in world."""
        if name == WORLD:
            return np.zeros((6, self.robot.nv))
        return pin.getFrameJacobian(self.robot.model, self.robot.data, self.frame_id(name), pin.LOCAL_WORLD_ALIGNED)

    def point_jacobian(self, name: str, point: np.ndarray) -> np.ndarray:
        """Translational Jacobian, shape (3, nv), of a world point (3,) rigidly moving with frame `name`."""
        jac = self.jacobian(name)
        return jac[:3] - skew(point - self.position(name)) @ jac[3:]

    # -- internals -----------------------------------------------------------------------

    def _place(self, name: str, parent: str, local: np.ndarray) -> None:
        """Put node `name` under `parent` at placement `local`, shape (4, 4) (the caller checked for cycles)."""
        node = self.nodes[name]
        if node.parent != parent:
            self._children[node.parent].remove(name)
            self._children.setdefault(parent, []).append(name)
            node.parent = parent
        node.local = local
        self.revision += 1
        node.revision = self.revision
        self._mark_stale(name)

    def _mark_stale(self, name: str) -> None:
        """Mark node `name` and every node below it as out of date in Pinocchio."""
        pending = [name]
        while pending:
            stale = pending.pop()
            if stale in self._stale:
                continue  # and so is everything below it
            self._stale.add(stale)
            self._pose_cache.pop(stale, None)
            pending.extend(self._children.get(stale, ()))

    def _flatten(self, name: str) -> None:
        """Mirror stale node `name` as a frame on the joint its chain hangs from (its stale parents first)."""
        node = self.nodes[name]
        model = self.robot.model
        if node.parent == WORLD:
            joint, placement, parent_frame = 0, pin.SE3(node.local), 0
        else:
            parent_frame = self.frame_id(node.parent)
            carrier = model.frames[parent_frame]
            joint, placement = carrier.parentJoint, carrier.placement * pin.SE3(node.local)
        frame = model.frames[node.frame_id]
        frame.parentJoint, frame.parentFrame, frame.placement = joint, parent_frame, placement
        pin.updateFramePlacement(model, self.robot.data, node.frame_id)
        self._stale.discard(name)

    def _node(self, name: str) -> Node:
        try:
            return self.nodes[name]
        except KeyError:
            if self.robot.has_frame(name) or name == WORLD:
                raise ValueError(f"{name!r} is a fixed frame of the robot or world, not a movable node") from None
            raise KeyError(f"no frame {name!r} in the tree") from None

    def _require(self, name: str) -> None:
        if not self.has(name):
            raise KeyError(f"no frame {name!r} in the tree")
