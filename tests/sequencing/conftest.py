"""The sequencing tests' kinematic rig: the built-in humanoid on perfect servos with two cylinders.

The robot's memory is a Persistent Object Memory with red and green observed upright on
the table, each in a stacking region one hand reaches (a `KinematicRobot`); a skill
is learned from synthetic stacking demonstrations in a forced task space.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from tutelage.description.objects import cylinder
from tutelage.description.robot import builtin_humanoid
from tutelage.learning.skill import LearnedSkill
from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import stacking_demonstrations
from tutelage.scenarios.scene import GREEN, RED, Table
from tutelage.sequencing.kinematic import KinematicRobot
from tutelage.sequencing.primitive import Sequence, Status
from tutelage.sequencing.scripted import Grasp, Lift, ReachPreGrasp

ROBOT = builtin_humanoid()
TABLE = Table().height
OBJECTS = {
    "red": cylinder("red", radius=0.028, height=0.08, rgba=RED),
    "green": cylinder("green", radius=0.032, height=0.10, rgba=GREEN),
}
PLACES = {"red": (0.42, 0.20), "green": (0.44, -0.14)}  # table points each hand reaches (the stacking regions)


class Rig(KinematicRobot):
    """The robot on perfect servos, with red and green observed upright at `PLACES`."""

    def __init__(self) -> None:
        poses = {name: np.eye(4) for name in PLACES}
        for name, (x, y) in PLACES.items():
            poses[name][:3, 3] = [x, y, TABLE]
        super().__init__(ROBOT, OBJECTS, poses)

    def pick_up(self, obj: str) -> None:
        """Reach, grasp and lift `obj` with the left hand, as the one-handed sequence does before its skill."""
        pick = Sequence(f"pick up {obj}", [ReachPreGrasp("left", obj), Grasp("left", obj), Lift(obj)])
        status = self.run(pick, max_time=20.0)
        assert status is Status.DONE, pick.failure
        assert self.pom.holder(obj) == "left"


@functools.cache
def skill_in(space: str) -> LearnedSkill:
    """A stacking skill learned from five synthetic demonstrations, forced into `space`."""
    return learn_skill(stacking_demonstrations(5, np.random.default_rng(0)), name="stacking", task_space=space)



@pytest.fixture(scope="session")
def make_rig() -> type[Rig]:
    """`Rig`: make one with `make_rig()`."""
    return Rig


@pytest.fixture(scope="session")
def stacking_skill():
    """`skill_in(space)`: the synthetic stacking skill in a forced space (cached)."""
    return skill_in
