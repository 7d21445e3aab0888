"""The configuration the IK solves on: joint angles and a kinematic tree evaluated at them.

Like mink's `Configuration` (or a Pinocchio model and data with its own q), it belongs to
its solver. The robot's controller keeps one for the *commanded* joint angles while the
Persistent Object Memory keeps the *sensed* ones: the configuration mirrors the memory's
nodes (objects, feature points, grasp targets, the tutor) and keeps its own q.
"""

from __future__ import annotations

import numpy as np

from tutelage.kinematics.tree import KinematicTree, RobotKinematics


class Configuration:
    """Joint angles q, shape (nv,), and the tree evaluated at q; tasks read `tree`.

    Args:
        tree: the tree this configuration owns and evaluates; nobody else updates it.
        q: the initial joint angles [rad], shape (nv,); the tree's own q if None.
    """

    def __init__(self, tree: KinematicTree, q: np.ndarray | None = None) -> None:
        self.tree = tree
        self._q = np.empty(0)
        self.update(tree.q if q is None else q)

    @classmethod
    def mirroring(cls, source: KinematicTree, q: np.ndarray | None = None) -> Configuration:
        """A configuration with a tree of its own, built from `source`'s robot, carrying `source`'s nodes.

        Args:
            source: the tree to copy (e.g. the memory's); it is not changed, now or later.
            q: the initial joint angles [rad], shape (nv,); `source`'s q if None.
        """
        tree = KinematicTree(RobotKinematics(source.robot.description))
        tree.mirror(source)
        return cls(tree, source.q if q is None else q)

    @property
    def q(self) -> np.ndarray:
        """The joint angles [rad], shape (nv,), read-only (change them with `update`)."""
        return self._q

    @property
    def nv(self) -> int:
        return self.tree.robot.nv

    def update(self, q: np.ndarray) -> None:
        """Set the joint angles [rad], shape (nv,), and evaluate the tree at them."""
        q = np.array(q, dtype=float)
        if q.shape != (self.nv,):
            raise ValueError(f"configuration of {self.tree.robot.model.name!r} needs q of shape ({self.nv},), got {q.shape}")
        q.flags.writeable = False
        self._q = q
        self.tree.update(q)

    def mirror(self, source: KinematicTree) -> None:
        """Take over `source`'s nodes (names, parents, placements), keeping this configuration's q."""
        self.tree.mirror(source)
