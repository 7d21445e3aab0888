"""Test-wide set-up and the interactive sessions that tests of several rooms share.

`tutelage.rendering` is imported first so that MuJoCo's headless back-end is chosen
before any test module imports MuJoCo (a test module that did `import mujoco` first
would come before `tutelage.rendering` could set `MUJOCO_GL`).
"""

import tutelage.rendering  # noqa: F401, I001

import json
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from tutelage import cli
from tutelage.architecture.interactive import InteractiveSession
from tutelage.architecture.learned_stacking import STACKING_SCRIPT, instruction, with_candle
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.learning import learn_skill, synthetic
from tutelage.memory.procedural import ProceduralMemory
from tutelage.scenarios.faults import make_fault
from tutelage.scenarios.tutor_script import load_script
from tutelage.viewer.recorder import RunRecorder
from tutelage.viewer.run_record import RunRecord, load_run

NEW_OBJECTS = {"blocks": ("cyan", "magenta"), "candle": ("candle", "holder")}
"""The objects the instruction names, top then bottom, by object set."""


def instructed_session(hands: str, objects: str = "blocks", seed: int = 0, optimise: bool = False,
                       fault: str = "none") -> InteractiveSession:
    """The teaching scene with only the final instruction played: cyan onto magenta, or the candle into its holder;
    the world injects `fault` (`tutelage.scenarios.faults`) while the robot carries the top one."""
    taught = load_script(STACKING_SCRIPT, seed)
    scene = with_candle(taught.scene, seed) if objects == "candle" else taught.scene
    return InteractiveSession(builtin_humanoid(), scene, builtin_tutor(), instruction(*NEW_OBJECTS[objects], hands),
                              ProceduralMemory.shipped("stacking"), "stacking", seed=seed, echo=None, optimise=optimise,
                              fault=make_fault(fault, *NEW_OBJECTS[objects], seed))


def reproduce(interactive: InteractiveSession, space: str) -> InteractiveSession:
    """Give the instructed session a skill learned from synthetic stackings in `space`, and run it to its outcome."""
    demonstrations = synthetic.stacking_demonstrations(5, np.random.default_rng(0))
    interactive.learner.skill = learn_skill(demonstrations, "stacking", task_space=space)
    try:
        interactive.run(60.0)
        interactive.session.settle(1.0)
    finally:
        interactive.close()
    return interactive


@pytest.fixture(scope="session")
def instructed():
    """`instructed_session(hands, objects="blocks", seed=0, optimise=False, fault="none")`, for tests that run one themselves."""
    return instructed_session


@pytest.fixture(scope="session")
def reproduced():
    """`reproduce(interactive, space)`, for tests that run one themselves."""
    return reproduce


@pytest.fixture(scope="session")
def reproduced_one_handed() -> tuple[InteractiveSession, RunRecorder]:
    """Cyan onto magenta, one-handed, with a skill in the mirror space L2.top@L1.bottom; recorded at 20 Hz for the viewer."""
    interactive = instructed_session("one")
    recorder = RunRecorder("stacking", {"hands": "one", "seed": 0})
    interactive.session.observers.append(recorder)
    reproduce(interactive, "L2.top@L1.bottom")
    recorder.finish(interactive.summary())
    return interactive, recorder


@dataclass(frozen=True)
class LessonRun:
    """A learned session as a user runs it: its exit status, result and run file (loaded)."""

    status: int
    result: dict[str, Any]
    record: RunRecord


@pytest.fixture(scope="session")
def short_lesson(tmp_path_factory) -> LessonRun:
    """`tutelage run short_lesson.toml --learn stacking --result F --record R`: two demonstrations remembered,
    the robot asks for a third, then stacks cyan onto magenta one-handed (seed 0)."""
    folder = tmp_path_factory.mktemp("short_lesson")
    result_file, run_file = folder / "result.json", folder / "lesson.run.npz"
    status = cli.main(["run", "short_lesson.toml", "--learn", "stacking", "--quiet", "--result", str(result_file),
                       "--record", str(run_file)])
    return LessonRun(status, json.loads(result_file.read_text()), load_run(run_file))
