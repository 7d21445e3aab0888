"""Proprioception: the robot's joint encoders and the touch sensors of its hands."""

from __future__ import annotations

import numpy as np

from tutelage.memory.pom import PersistentObjectMemory
from tutelage.scenarios.world import World


class JointEncoders:
    """Reports the robot's measured joint angles to the POM, in the POM's joint order."""

    def __init__(self, world: World, pom: PersistentObjectMemory) -> None:
        self.world = world
        self.pom = pom
        names = pom.robot.joint_names
        missing = sorted(set(names) - set(world.joint_names))
        if missing:
            raise ValueError(f"the simulated robot lacks joints {missing} of the robot model")
        self._order = np.array([world.joint_names.index(n) for n in names])

    def sense(self) -> None:
        self.pom.set_joint_positions(self.world.joint_positions()[self._order], self.world.time)

    def to_world_order(self, q: np.ndarray) -> np.ndarray:
        """Joint targets in the POM's order, shape (nv,), re-ordered for the world's servos."""
        out = np.empty_like(q)
        out[self._order] = q
        return out


class HandTouch:
    """Touch sensing of a hand: which object, if any, the closed hand feels in its grip."""

    def __init__(self, world: World) -> None:
        self.world = world

    def holding(self, side: str) -> str | None:
        return self.world.held_object(side)
