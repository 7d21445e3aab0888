"""Primitives without physics: the real controller, IK and kinematic tree, with perfect servos.

A `KinematicRobot` is the robot's mind (a Persistent Object Memory, the task
controller, a primitive context) on a body that does exactly what it is told: the
servos reach the commanded joint angles within the control period and the encoders
report them back. A closing hand takes hold of an object only where the object really
is (`truth`, which the memory may have wrong): when the grasp frame is within
`GRASP_REACH` of where a side grasp of it puts the grasp frame. It runs primitives as
the session does, period by period, with no simulator: for tests of primitives and
for looking at what a movement does before the robot makes it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from tutelage.control.controller import TaskController
from tutelage.description.objects import ObjectDescription
from tutelage.description.robot import RobotDescription
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import NullSpaceIK
from tutelage.kinematics.limits import standard_limits
from tutelage.kinematics.tasks import Position
from tutelage.memory.pom import PersistentObjectMemory, StaticElement
from tutelage.sequencing.primitive import Primitive, RobotContext, Status

GRASP_REACH = 0.01
"""[m] a closing hand takes hold of an object whose grasp point is this near where its grasp frame needs to be."""


class KinematicHands:
    """Hands that take hold of the object whose true grasp point is within `GRASP_REACH` of their grasp frame."""

    def __init__(self, robot: KinematicRobot) -> None:
        self.robot = robot
        self.held: dict[str, str | None] = dict.fromkeys(robot.description.hands)
        self.closed: dict[str, bool] = dict.fromkeys(robot.description.hands, False)

    def close(self, side: str) -> None:
        self.closed[side] = True
        self.held[side] = next((name for name in self.robot.truth if self._in_grasp(side, name)), None)

    def open(self, side: str) -> None:
        self.closed[side] = False
        self.held[side] = None

    def holding(self, side: str) -> str | None:
        return self.held[side]

    def _in_grasp(self, side: str, name: str) -> bool:
        """Whether the grasp frame (as the encoders put it) is where a side grasp of the real object needs it."""
        grasp, hand = self.robot.objects[name].grasp, self.robot.description.hand(side)
        if grasp is None:
            return False
        truth = self.robot.truth[name]
        axis = truth[:3, 2]
        offset = self.robot.pom.pose(hand.grasp_frame)[:3, 3] - (truth[:3, :3] @ [0.0, 0.0, grasp.height] + truth[:3, 3])
        along = offset @ axis
        across = np.linalg.norm(offset - along * axis)
        return abs(along) < GRASP_REACH and abs(across - grasp.radius - hand.palm_clearance) < GRASP_REACH


class KinematicRobot:
    """The robot's memory, controller and primitive context on perfect servos, with objects seen at `seen`.

    Args:
        description: the robot.
        objects: the objects it may see, by name.
        seen: world poses (4, 4) at which the memory observes objects at time 0.
        truth: where the objects really are, world poses (4, 4); `seen` if None.
        dt: the control period [s].
        static: fixed elements the memory knows, such as the table.
    """

    def __init__(
        self,
        description: RobotDescription,
        objects: Mapping[str, ObjectDescription],
        seen: Mapping[str, np.ndarray],
        truth: Mapping[str, np.ndarray] | None = None,
        dt: float = 0.01,
        static: Sequence[StaticElement] = (),
    ) -> None:
        self.description, self.objects, self.dt = description, dict(objects), dt
        self.pom = PersistentObjectMemory(description, known_objects=self.objects, static=list(static))
        for name, pose in seen.items():
            self.pom.observe(name, pose, 0.0)
        self.truth = {name: np.asarray(pose, dtype=float) for name, pose in (seen if truth is None else truth).items()}
        commanded = Configuration.mirroring(self.pom.tree)
        ik = NullSpaceIK(dt, standard_limits(commanded.tree.robot, description.max_joint_speed))
        self.controller = TaskController(ik, commanded, memory=self.pom.tree)
        self.hands = KinematicHands(self)
        self.ctx = RobotContext(self.pom, self.controller, None, self.hands)

    def run(self, primitive: Primitive, max_time: float, each: Callable[[], None] = lambda: None) -> Status:
        """Start `primitive` and tick it period by period until it ends or `max_time` [s] more have passed.

        `each` is called after every control period. The loop stops at the tick that
        ends the primitive, so the commanded configuration is the one it ended in.
        """
        primitive.start(self.ctx)
        end = self.ctx.time + max_time
        while (status := primitive.tick(self.ctx)) is Status.RUNNING and self.ctx.time < end:
            self.step()
            each()
        return status

    def step(self) -> None:
        """One control period: the IK moves the commanded angles, the servos reach them, the encoders report."""
        self.controller.step()
        self.ctx.time += self.dt
        self.pom.set_joint_positions(self.controller.q, self.ctx.time)

    def hold(self, obj: str, side: str) -> None:
        """Put `obj` in the hand on `side`, as a successful grasp leaves it."""
        self.hands.held[side] = obj
        self.hands.closed[side] = True
        self.pom.attach(obj, to=side)

    def relative(self, point: str, frame: str) -> np.ndarray:
        """Position (3,) of frame `point` in frame `frame`, at the controller's commanded configuration."""
        return Position(point, relative_to=frame).value(self.controller.configuration.tree)
