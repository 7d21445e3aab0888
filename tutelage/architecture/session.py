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
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.control.controller import TaskController
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import NullSpaceIK
from tutelage.kinematics.limits import standard_limits
from tutelage.kinematics.tasks import Gaze
from tutelage.description.objects import Part
from tutelage.description.shapes import Box
from tutelage.description.robot import RobotDescription
from tutelage.description.tutor import TutorDescription
from tutelage.kinematics.tree import WORLD
from tutelage.memory.pom import PersistentObjectMemory, StaticElement
from tutelage.memory.short_term import ShortTermMemory
from tutelage.perception.attention import Attention
from tutelage.perception.head_camera import HeadCamera
from tutelage.perception.motion_tracker import MotionTracker, TrackerSettings
from tutelage.perception.postures import PostureRecognizer
from tutelage.perception.proprioception import HandTouch, JointEncoders
from tutelage.perception.saliency import Saliency
from tutelage.perception.tutor_model import TutorModel
from tutelage.scenarios.faults import Fault
from tutelage.scenarios.gestures import Gesture
from tutelage.scenarios.scene import SceneDescription, Table
from tutelage.scenarios.tutor import ScriptedTutor
from tutelage.scenarios.world import World
from tutelage.sequencing.primitive import Primitive, RobotContext, Status


def table_element(table: Table) -> StaticElement:
    """The table as a predefined static element of the POM (known, not sensed)."""
    pose = np.eye(4)
    pose[:3, 3] = [table.center[0], table.center[1], table.height / 2.0]
    return StaticElement("table", Part(Box((table.size[0] / 2.0, table.size[1] / 2.0, table.height / 2.0))), pose)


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


@dataclass
class Perception:
    """The robot's senses and their interpretation, updated after every control period.

    Attributes:
        objects: the object sensor (motion tracker or head camera), or None.
        tutor_model: the model fitted to the sensed tutor, or None without a tutor.
        postures: posture recognition from the tutor model.
        saliency: saliency, the saliency list and the linked objects.
        attention: the gaze point.
        short_term: the short-term memory.
    """

    objects: ObjectSensor
    tutor_model: TutorModel | None
    postures: PostureRecognizer
    saliency: Saliency
    attention: Attention
    short_term: ShortTermMemory


class ObjectSensor(Protocol):
    def sense(self) -> object: ...


SENSORS = ("tracker", "camera")
GAZE_NODE = "gaze.point"


class Session:
    """One run of the robot in a simulated scene, with or without a tutor.

    Args:
        robot: the robot's description.
        scene: the scene (table and objects with their placements).
        echo: called with every progress line (e.g. `print`); None keeps them quiet.
        tutor: the tutor standing across the table, or None.
        gestures: what the scripted tutor does (needs `tutor`).
        sensor: how the robot sees objects (and the tutor): "tracker" or "camera".
        tracker: the tracker's noise, latency and dropouts.
        seed: seeds the sensors' noise and the tutor's variability.
        fault: a fault the world injects (`tutelage.scenarios.faults`), stepped after the
            world every control period, before the sensors report; or None.

    Observers (callables taking the session, e.g. a run recorder) are called after
    every control period, once the sensors have reported.
    """

    def __init__(
        self,
        robot: RobotDescription,
        scene: SceneDescription,
        echo: Callable[[str], None] | None = print,
        tutor: TutorDescription | None = None,
        gestures: list[Gesture] | None = None,
        sensor: str = "tracker",
        tracker: TrackerSettings = TrackerSettings(),
        seed: int = 0,
        fault: Fault | None = None,
    ) -> None:
        if sensor not in SENSORS:
            raise ValueError(f"sensor must be one of {SENSORS}, got {sensor!r}")
        if gestures and tutor is None:
            raise ValueError("a tutor script needs a tutor")
        self.world = World(robot, scene, tutor=tutor)
        self.fault = fault
        self.pom = PersistentObjectMemory(robot, known_objects=scene.objects, static=[table_element(scene.table)])
        self.encoders = JointEncoders(self.world, self.pom)
        self.tutor = ScriptedTutor(self.world, gestures, seed, say=lambda message: self.ctx.say(message)) if gestures else None
        dt = self.world.substeps * self.world.model.opt.timestep
        self.encoders.sense()
        head = robot.head
        if sensor == "tracker":
            objects: ObjectSensor = MotionTracker(self.world, self.pom, tracker, seed=seed)
        else:
            objects = HeadCamera(self.world, self.pom)
        saliency = Saliency(self.pom)
        self.perception = Perception(
            objects=objects,
            tutor_model=TutorModel(self.pom, tutor, dt) if tutor is not None else None,
            postures=PostureRecognizer(),
            saliency=saliency,
            attention=Attention(self.pom, saliency, head.optical_frame, head.fovy_deg),
            short_term=ShortTermMemory(),
        )
        self.sense()
        self.collision = CollisionAvoidance(self.pom)
        commanded = Configuration.mirroring(self.pom.tree)
        ik = NullSpaceIK(dt, [*standard_limits(commanded.tree.robot, robot.max_joint_speed), self.collision])
        self.controller = TaskController(ik, commanded, memory=self.pom.tree)
        self.ctx = RobotContext(self.pom, self.controller, self.collision, WorldHands(self.world))
        self.echo = echo
        self.wall_time = 0.0
        self.observers: list[Callable[[Session], None]] = []
        self.active_states: list[str] | None = None
        """The active configuration of the state chart driving this session (state ids, root to leaf), if one does."""
        self.interactive: Any = None
        """The `InteractiveSession` driving this session, if one does: observers read its chart and learning."""
        self._printed = 0

    @property
    def attention(self) -> Attention:
        return self.perception.attention

    @property
    def postures(self) -> list[tuple[float, str]]:
        """(time, posture) of every posture event so far."""
        return self.perception.postures.events

    def follow_attention(self, weight: float = 0.5) -> None:
        """Let the head follow the gaze point of the attention system (a gaze task on it)."""
        if not self.pom.tree.has(GAZE_NODE):
            self.pom.tree.add(GAZE_NODE, WORLD, np.eye(4))
        camera = self.pom.robot.description.head.optical_frame
        self.controller.pursue(Gaze(camera, GAZE_NODE), np.zeros(2), weight=weight, tolerance=0.05, max_speed=1.5)

    def sense(self) -> None:
        """Every sensor reports to the POM, then perception interprets what they reported."""
        self.encoders.sense()
        perception = self.perception
        perception.objects.sense()
        now = self.world.time
        if perception.tutor_model is not None:
            perception.postures.update(perception.tutor_model.update(now), now)
        perception.saliency.update(now)
        gaze = perception.attention.update()
        if self.pom.tree.has(GAZE_NODE):
            pose = np.eye(4)
            pose[:3, 3] = gaze
            self.pom.tree.set_world_pose(GAZE_NODE, pose)
        perception.short_term.record(self.pom)

    def tick(self) -> None:
        """One control period after the primitive has decided: solve the IK, move the world, sense."""
        if self.tutor is not None:
            self.tutor.step(self.world.time)
        self.controller.step()
        self.world.step(self.encoders.to_world_order(self.controller.q))
        if self.fault is not None:
            self.fault.step(self.world, self.tutor)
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
        self.run_until(lambda: False, seconds)

    def run_until(self, done: Callable[[], bool], max_time: float) -> bool:
        """Tick until `done()` or `max_time` simulated seconds have passed; returns whether done."""
        started = wallclock.perf_counter()
        end = self.world.time + max_time
        finished = done()
        while not finished and self.world.time < end:
            self.tick()
            finished = done()
        self.wall_time += wallclock.perf_counter() - started
        return finished

    def _flush(self) -> None:
        if self.echo is not None:
            for line in self.ctx.log[self._printed :]:
                self.echo(line)
        self._printed = len(self.ctx.log)
