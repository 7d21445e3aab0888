"""The loop that wires the layers for one run: sense, decide, act, once per control period.

    world (physics)  ->  sensors  ->  Persistent Object Memory
                                          |
    joint targets   <-  controller  <-  primitive (sequencing)

The robot's mind (memory, control, sequencing) sees the world only through the
sensors built here; the world sees the mind only through joint targets and hand
commands.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.controller import TaskController
from tutelage.control.ik import NullSpaceIK
from tutelage.description.objects import Part
from tutelage.description.robot import RobotDescription
from tutelage.memory.pom import PersistentObjectMemory, StaticElement
from tutelage.perception.motion_tracker import MotionTracker
from tutelage.perception.proprioception import HandTouch, JointEncoders
from tutelage.scenarios.scene import SceneDescription, Table
from tutelage.scenarios.world import World
from tutelage.sequencing.primitive import Primitive, RobotContext, Status


def table_element(table: Table) -> StaticElement:
    """The table as a predefined static element of the POM (known, not sensed)."""
    pose = np.eye(4)
    pose[:3, 3] = [table.center[0], table.center[1], table.height / 2.0]
    return StaticElement("table", Part("box", (table.size[0] / 2.0, table.size[1] / 2.0, table.height / 2.0)), pose)


class WorldHands:
    """The robot's hand commands go to the world; what a hand holds comes back through touch."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.touch = HandTouch(world)

    def close(self, side: str) -> None:
        self.world.close_hand(side)

    def open(self, side: str) -> None:
        self.world.open_hand(side)

    def holding(self, side: str) -> str | None:
        return self.touch.holding(side)


class Session:
    """One run of the robot in a simulated scene.

    Args:
        robot: the robot's description.
        scene: the scene (table and objects with their placements).
        echo: called with every progress line (e.g. `print`); None keeps them quiet.

    Observers (callables taking the session, e.g. a run recorder) are called after
    every control period, once the sensors have reported.
    """

    def __init__(self, robot: RobotDescription, scene: SceneDescription, echo: Callable[[str], None] | None = print) -> None:
        self.world = World(robot, scene)
        self.pom = PersistentObjectMemory(robot, known_objects=scene.objects, static=[table_element(scene.table)])
        self.encoders = JointEncoders(self.world, self.pom)
        self.tracker = MotionTracker(self.world, self.pom)
        self.sense()
        self.collision = CollisionAvoidance(self.pom)
        dt = self.world.substeps * self.world.model.opt.timestep
        ik = NullSpaceIK(self.pom.tree, dt, max_speed=robot.max_joint_speed, collision=self.collision)
        self.controller = TaskController(ik, self.pom.tree.q)
        self.ctx = RobotContext(self.pom, self.controller, self.collision, WorldHands(self.world))
        self.echo = echo
        self.wall_time = 0.0
        self.observers: list[Callable[[Session], None]] = []
        self._printed = 0

    def sense(self) -> None:
        """Every sensor reports to the POM."""
        self.encoders.sense()
        self.tracker.sense()

    def tick(self) -> None:
        """One control period after the primitive has decided: solve the IK, move the world, sense."""
        self.controller.step()
        self.world.step(self.encoders.to_world_order(self.controller.q))
        self.sense()
        self.ctx.time = self.world.time
        for observe in self.observers:
            observe(self)
        self._flush()

    def run(self, primitive: Primitive, max_time: float) -> Status:
        """Run `primitive` until it ends or `max_time` simulated seconds have passed."""
        started = wallclock.perf_counter()
        deadline = self.world.time + max_time
        self.ctx.time = self.world.time
        primitive.start(self.ctx)
        status = Status.RUNNING
        while self.world.time < deadline:
            status = primitive.tick(self.ctx)
            if status is not Status.RUNNING:
                break
            self.tick()
        else:
            primitive.failure = f"{primitive.name}: not finished after {max_time:.0f} s"
            status = Status.FAILED
        self._flush()
        self.wall_time += wallclock.perf_counter() - started
        return status

    def settle(self, seconds: float) -> None:
        """Let the world run for `seconds` with the robot holding its commanded posture."""
        started = wallclock.perf_counter()
        end = self.world.time + seconds
        while self.world.time < end:
            self.tick()
        self.wall_time += wallclock.perf_counter() - started

    def _flush(self) -> None:
        if self.echo is not None:
            for line in self.ctx.log[self._printed :]:
                self.echo(line)
        self._printed = len(self.ctx.log)
