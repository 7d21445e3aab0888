"""Test-wide set-up and the interactive sessions that tests of several rooms share.

`tutelage.rendering` is imported first so that MuJoCo's headless back-end is chosen
before any test module imports MuJoCo (a test module that did `import mujoco` first
would come before `tutelage.rendering` could set `MUJOCO_GL`).
"""

import tutelage.rendering  # noqa: F401, I001

import fcntl
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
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
from tutelage.scenarios.success import check_stacking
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


@dataclass(frozen=True)
class Reproduced:
    """What the tests read of an instructed session run to its outcome (`reproduce`), apart from the session.

    Attributes:
        top, bottom: the objects the instruction named (to stack `top` on `bottom`).
        outcome: the chart's outcome ("one_handed_done", ...), or None.
        roles: the linked objects' bindings, {"L1": object, ...}.
        stacked: the simulator sees `top` on `bottom` (`check_stacking(...).success`).
        chart: the chart recorder's entries, [{"t": s, "active": [state, ...]}, ...].
    """

    top: str
    bottom: str
    outcome: str | None
    roles: dict[str, str]
    stacked: bool
    chart: list[dict[str, Any]]

    @classmethod
    def of(cls, interactive: InteractiveSession, top: str, bottom: str) -> "Reproduced":
        return cls(top, bottom, interactive.chart.outcome, dict(interactive.roles),
                   bool(check_stacking(interactive.session.world, top, bottom).success),
                   [dict(entry) for entry in interactive.recorder.entries])


@pytest.fixture(scope="session")
def reproduced_facts():
    """`Reproduced.of(interactive, top, bottom)`, for tests that run a reproduction themselves."""
    return Reproduced.of


@pytest.fixture(scope="session")
def reproduced_one_handed(request, tmp_path_factory) -> tuple[Reproduced, RunRecord]:
    """Cyan onto magenta, one-handed, with a skill in the mirror space L2.top@L1.bottom; recorded at 20 Hz for the
    viewer. Run once for the suite (`once_per_suite`): what it did (through JSON) and its run record (its file)."""

    def produce(folder: Path) -> None:
        interactive = instructed_session("one")
        recorder = RunRecorder("stacking", {"hands": "one", "seed": 0})
        interactive.session.observers.append(recorder)
        reproduce(interactive, "L2.top@L1.bottom")
        recorder.finish(interactive.summary())
        recorder.record.save(folder / "run.npz")
        (folder / "reproduced.json").write_text(json.dumps(asdict(Reproduced.of(interactive, *NEW_OBJECTS["blocks"]))))

    folder = once_per_suite(request, tmp_path_factory, "reproduced_one_handed", produce)
    return Reproduced(**json.loads((folder / "reproduced.json").read_text())), load_run(folder / "run.npz")


@dataclass(frozen=True)
class LessonRun:
    """A learned session as a user runs it: its exit status, result and run file (loaded)."""

    status: int
    result: dict[str, Any]
    record: RunRecord


def once_per_suite(request, tmp_path_factory, name: str, produce: Callable[[Path], None]) -> Path:
    """A folder that `produce(folder)` filled once for the whole suite, however many xdist workers ask for it.

    Under xdist the workers share the session's temporary root: the first to ask takes a
    lock there (`fcntl.flock`, released by the OS if it dies), produces, and marks the
    folder done; the others wait on the lock and read what it produced ("Making
    session-scoped fixtures execute only once", pytest-xdist's documentation). Without
    xdist the folder is this session's own. A `produce` that raised is raised again, by
    the worker that ran it; the next to ask produces afresh.
    """
    if not hasattr(request.config, "workerinput"):  # not an xdist worker (-n 0, -p no:xdist)
        folder = tmp_path_factory.mktemp(name)
        produce(folder)
        return folder
    root = tmp_path_factory.getbasetemp().parent
    folder, done = root / name, root / f"{name}.done"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if not done.exists():
                folder.mkdir(exist_ok=True)
                produce(folder)
                done.touch()
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return folder


@pytest.fixture(scope="session")
def short_lesson(request, tmp_path_factory) -> LessonRun:
    """`tutelage run short_lesson.toml --learn stacking --result F --record R`: two demonstrations remembered,
    the robot asks for a third, then stacks cyan onto magenta one-handed (seed 0). Run once for the suite
    (`once_per_suite`); each worker reads the result and loads the run file."""

    def produce(folder: Path) -> None:
        status = cli.main(["run", "short_lesson.toml", "--learn", "stacking", "--quiet", "--result",
                           str(folder / "result.json"), "--record", str(folder / "lesson.run.npz")])
        (folder / "status").write_text(str(status))

    folder = once_per_suite(request, tmp_path_factory, "short_lesson", produce)
    return LessonRun(int((folder / "status").read_text()), json.loads((folder / "result.json").read_text()),
                     load_run(folder / "lesson.run.npz"))
