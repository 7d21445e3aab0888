"""The motion tracker: object poses from the simulator into the POM, like the paper's magnetic tracker.

This is the simplest of the robot's object sensors: it reads each tracked object's pose
from the world at the moment of sensing and reports it to the Persistent Object Memory.
"""

from __future__ import annotations

from tutelage.memory.pom import PersistentObjectMemory
from tutelage.scenarios.world import World


class MotionTracker:
    """Reports the world pose of every tracked object to the POM.

    Args:
        world: the simulated world it measures.
        pom: the memory it reports to.
        tracked: names of the objects carrying a tracker marker; all objects by default.
    """

    def __init__(self, world: World, pom: PersistentObjectMemory, tracked: list[str] | None = None) -> None:
        self.world = world
        self.pom = pom
        self.tracked = list(world.scene.objects) if tracked is None else list(tracked)
        for name in self.tracked:
            world.object_pose(name)

    def sense(self) -> None:
        """Measure every tracked object now and report it."""
        now = self.world.time
        for name in self.tracked:
            self.pom.observe(name, self.world.object_pose(name).matrix(), now)
