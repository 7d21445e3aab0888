"""Bad input, fuzzed: tutor scripts, scene descriptions, skill files and run files.

Property-based tests (hypothesis) start from real valid inputs (the shipped tutor
scripts, the scene of one, skills learned from synthesised demonstrations, a small
recorded run) and feed their loaders

- structured mutations of the parsed document (TOML or JSON, and a run file's ZIP
  members and numpy arrays): a key deleted or renamed, a value of another type (string,
  number, list, table, null, bool, NaN, inf, huge, negative), a list duplicated or
  shrunk, an array of another shape or dtype;
- byte-level mutations of the file (bits flipped, bytes inserted or deleted, truncated);
- random bytes.

The property of every case: the loader returns a valid object (a mutation may keep
the input valid), or raises the error type it documents, with a message that names the
file and, for a structured mutation, the field involved; never another exception, never
a hang; and it writes nothing (the folder's files and their times stay as they were).
A few mutated scripts go through the command line too: one `error:` line, no traceback.

Every property is bounded (`max_examples`, a `deadline`, a hard time limit) and
deterministic (`derandomize`, no example database). Bugs these found, each fixed in its
loader, are pinned by the plain tests beside the properties where the search finds them
only rarely.
"""

from __future__ import annotations

import copy
import io
import json
import math
import os
import signal
import tempfile
import tomllib
import zipfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from tutelage import cli
from tutelage.learning import learn_skill, synthetic
from tutelage.learning.skill import LearnedSkill
from tutelage.memory.skill_memory import SkillFileError, SkillMemory, load_skill
from tutelage.scenarios.gestures import Gesture
from tutelage.scenarios.scene import SceneDescription, scene_from_dict
from tutelage.scenarios.tutor_script import SHIPPED_SCRIPTS, ScriptError, TutorScript, load_script
from tutelage.viewer.run_record import RecordedFrame, RunFileError, RunRecord, load_run

SEED = 0
"""The seed the scenes are placed with."""

HANG_S = 5.0
"""A load that takes this long is a hang (the deadline catches merely slow ones)."""

SCALE = int(os.environ.get("TUTELAGE_FUZZ_SCALE", "1"))
"""Examples per property, as a multiple of the bounded default: TUTELAGE_FUZZ_SCALE=20 searches longer."""


def bounded(examples: int, **extra: Any) -> settings:
    """Settings of one property: `examples` examples, the same examples on every run.

    No example database: the tests must not write into the work tree (and derandomised
    runs would not use it anyway). One failure is reported per property, shrunk. No
    deadline and no "too slow" health check: how long an example takes depends on how
    busy the machine is (the suite runs one worker per core); a hang is caught by the
    5 s alarm of `assert_loads_or_refuses` instead.
    """
    checks = [*extra.pop("suppress_health_check", ()), HealthCheck.too_slow]
    return settings(max_examples=examples * SCALE, deadline=None, derandomize=True, database=None,
                    report_multiple_bugs=False, suppress_health_check=checks, **extra)


# -- the valid inputs ---------------------------------------------------------------------

SCRIPTS = sorted(SHIPPED_SCRIPTS.glob("*.toml"))


@cache
def script_document(name: str) -> dict[str, Any]:
    """The parsed tables of the shipped script `name`."""
    return tomllib.loads((SHIPPED_SCRIPTS / name).read_text(encoding="utf-8"))


def scene_document() -> dict[str, Any]:
    """A scene of objects of its own: stacking.toml's [scene] without its contents."""
    scene = dict(script_document("stacking.toml")["scene"])
    scene.pop("contents", None)
    return scene


@cache
def skill_text(task: str) -> str:
    """A real skill file: `task` (stacking, or pouring with its angle space) learned from 5 synthesised
    demonstrations."""
    make = synthetic.stacking_demonstrations if task == "stacking" else synthetic.pouring_demonstrations
    skill = learn_skill(make(5, np.random.default_rng(0)), task, include_angle=task == "pouring")
    with tempfile.TemporaryDirectory() as folder:
        return SkillMemory(folder).store(skill).read_text(encoding="utf-8")


@cache
def run_bytes() -> bytes:
    """A small real run file: 3 samples of 2 frames (one appearing late), 2 camera frames."""
    import cv2

    record = RunRecord("stacking", {"hands": "one", "seed": 0}, 10.0)
    record.header["log"] = ["[  0.00 s] start", "[  0.10 s] grasp red"]
    record.header["objects"] = {"red": {"kind": "cylinder", "parts": [], "rgba": [0.85, 0.1, 0.1, 1.0],
                                        "feature_points": {"top": [0.0, 0.0, 0.04]}}}
    pose = np.eye(4)
    for n in range(3):
        pose[:3, 3] = [0.4, 0.1 * n, 0.8]
        frames = ["robot.base", "red"] if n else ["robot.base"]
        record.add_sample(0.1 * n, frames, np.stack([pose] * len(frames)),
                          {"held": {"left": None, "right": None}, "tasks": ["gaze"], "gaze": "red", "log": min(n, 2),
                           "confidence": {"red": 0.5 + 0.2 * n}})
    for m in range(2):
        ok, jpeg = cv2.imencode(".jpg", np.full((4, 4, 3), 40 * m, dtype=np.uint8))
        assert ok
        record.add_camera(RecordedFrame(0.1 * m, jpeg.tobytes(), [{"label": "red", "bbox": [0, 0, 2, 2],
                                                                   "centroid": [1, 1]}]))
    with tempfile.TemporaryDirectory() as folder:
        return record.save(Path(folder) / "valid.run.npz").read_bytes()


def run_members() -> dict[str, bytes]:
    """The members of the valid run file, by name, in archive order."""
    with zipfile.ZipFile(io.BytesIO(run_bytes())) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


# -- the loaders under test, each with the error it documents and what a valid result is ---


def check_script(script: TutorScript) -> None:
    """A loaded script is usable: its scene is valid, its steps are gestures with finite numbers."""
    check_scene(script.scene)
    assert script.steps and all(isinstance(step, Gesture) for step in script.steps)
    for step in script.steps:
        for name, value in vars(step).items():
            assert_finite(value, f"step {step.kind} field {name}")


def check_scene(scene: SceneDescription) -> None:
    """A loaded scene is usable: a table of finite positive size and height, every object placed at finite x, y."""
    assert isinstance(scene, SceneDescription)
    table = scene.table
    assert len(table.center) == 2 and len(table.size) == 2, table
    assert_finite([*table.center, *table.size, table.height], "table")
    assert min(table.size) > 0 and table.height > 0, table
    assert scene.objects and set(scene.placements) == set(scene.objects)
    for placement in scene.placements.values():
        assert_finite([placement.x, placement.y, placement.yaw], "placement")


def check_skill(skill: LearnedSkill) -> None:
    """A loaded skill is a `LearnedSkill` (its constructor checks the models)."""
    assert isinstance(skill, LearnedSkill)


def check_run(record: RunRecord) -> None:
    """A loaded run answers every reader the viewer uses: each sample, each frame's series, the log, the camera;
    the player can step it (by 1 / rate_hz)."""
    assert isinstance(record, RunRecord)
    rate = record.header["rate_hz"]
    assert_finite(rate, "rate_hz")
    assert rate > 0, rate
    for index in range(len(record)):
        sample = record.sample(index)
        assert_finite(sample.time, "sample time")
        assert isinstance(record.log_until(index), list)
        record.camera_at(sample.time)
    for frame in record.header["frames"]:
        assert record.series(frame).shape == (len(record), 7)
    for frame in record.camera:
        assert isinstance(frame.detections, list), frame.detections


def assert_finite(value: Any, what: str) -> None:
    """Every number in `value` (a number, or nested lists/tuples of them; other values pass) is finite."""
    if isinstance(value, (list, tuple)):
        for item in value:
            assert_finite(item, what)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            finite = math.isfinite(value)
        except OverflowError:  # an integer too large for a float
            finite = False
        assert finite, f"{what}: {value!r} is not finite"


@dataclass(frozen=True)
class Loader:
    """How one kind of input is read: `load(path)` returns a valid object (`check` tells) or raises `error`."""

    suffix: str
    load: Callable[[Path], Any]
    error: type[Exception]
    check: Callable[[Any], None]


SCRIPT = Loader(".toml", lambda path: load_script(path, SEED), ScriptError, check_script)
SKILL = Loader(".skill.json", load_skill, SkillFileError, check_skill)
RUN = Loader(".run.npz", load_run, RunFileError, check_run)


def load_scene_file(path: Path) -> SceneDescription:
    """A scene description as a file would hold it (JSON here), read with `scene_from_dict` naming the file."""
    return scene_from_dict(json.loads(path.read_text(encoding="utf-8")), SEED, str(path))


SCENE = Loader(".scene.json", load_scene_file, ValueError, check_scene)


# -- the property -------------------------------------------------------------------------


class Hang(Exception):
    """A load ran past `HANG_S`."""


@contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise `Hang` in the block if it runs past `seconds` (a real timer, as the deadline only measures)."""

    def expire(signum, frame):
        raise Hang(f"still loading after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def listing(folder: Path) -> dict[str, tuple[int, int]]:
    """Every entry under `folder` with its size and modification time [ns]."""
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(folder.rglob("*"))}


def assert_loads_or_refuses(loader: Loader, content: bytes, involved: tuple[str, ...] = ()) -> Exception | None:
    """The property: loading `content` from a file gives a valid object, or `loader.error` naming the file
    (and one of the `involved` fields, if any); nothing else is raised and nothing written.

    Returns the error raised, or None when the file loaded.
    """
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        path = folder / f"fuzzed{loader.suffix}"
        path.write_bytes(content)
        before = listing(folder)
        try:
            with time_limit(HANG_S):
                loaded = loader.load(path)
        except loader.error as error:
            message = str(error)
            assert str(path) in message, f"the error does not name the file: {message}"
            assert "\n" not in message.strip(), f"the error is not one line: {message!r}"
            if involved:
                assert any(name in message for name in involved), f"the error names none of {involved}: {message}"
            refused: Exception | None = error
        else:
            loader.check(loaded)
            refused = None
        assert listing(folder) == before, "loading wrote or changed a file"
    return refused


# -- structured mutations of a parsed document (shared by every kind of input) -------------

Key = str | int
NAN, INF = float("nan"), float("inf")
ODD_VALUES = [True, False, 0, -1, 1, 0.5, -0.5, 1e-300, 1e300, 10**30, -(10**30), 2**64, 10**400, NAN, INF, -INF,
              "", "x", "red", "L1.top@L2.top", [], [0], [1.0, 2.0], [[0.4, 0.5], [0.1, 0.2]], ["a", 1], {}, {"x": 1}]
"""Values of every type and of awkward sizes, put where another value was."""


def odd_values(null: bool) -> st.SearchStrategy[Any]:
    """A value of another type or an awkward size; null (JSON only, TOML has none) if `null`."""
    fixed = [*ODD_VALUES, None] if null else ODD_VALUES
    return st.one_of(st.sampled_from(fixed), st.integers(), st.floats(), st.text(max_size=6),
                     st.lists(st.floats(allow_nan=False, allow_infinity=False, width=32), max_size=4))


def children(node: Any) -> list[Key]:
    """The keys (table) or indices (list) of a container; [] for anything else."""
    if isinstance(node, dict):
        return list(node)
    return list(range(len(node))) if isinstance(node, list) else []


@st.composite
def node_paths(draw, document: dict | list) -> tuple[Key, ...]:
    """A path to a node of `document`: from the root down, a child at each level, stopping at random or at a leaf.

    Walking down (not picking among all nodes) keeps top-level fields as likely as the
    numbers deep inside an array.
    """
    path: tuple[Key, ...] = ()
    node: Any = document
    while True:
        key = draw(st.sampled_from(children(node)))
        path, node = (*path, key), node[key]
        if not children(node) or draw(st.booleans()):
            return path


def parent_of(document: dict | list, path: tuple[Key, ...]) -> Any:
    """The container holding the node at `path`."""
    node = document
    for key in path[:-1]:
        node = node[key]
    return node


@st.composite
def mutated_documents(draw, document: dict | list, null: bool = True, most: int = 2) -> tuple[Any, tuple[str, ...]]:
    """`document` with 1 to `most` structured mutations, and the fields involved (for the error to name).

    A mutation deletes a key or a list item, renames a key, puts an odd value in place of
    a value, duplicates or shrinks a list, or changes a list's shape (each item wrapped in
    a list, nested lists flattened). The fields involved are the keys along the mutated
    path, a renamed key's new name, and the items of the lists on the way (`describe`).
    """
    document = copy.deepcopy(document)
    involved: list[str] = []
    for _ in range(draw(st.integers(1, most))):
        if not children(document):
            break
        path = draw(node_paths(document))
        parent, key = parent_of(document, path), path[-1]
        value = parent[key]
        kinds = ["delete", "retype"] + (["rename"] if isinstance(parent, dict) else [])
        kinds += ["duplicate", "shrink", "wrap", "flatten"] if isinstance(value, list) and value else []
        kind = draw(st.sampled_from(kinds))
        involved += describe(path)
        if kind == "delete":
            del parent[key]
        elif kind == "retype":
            parent[key] = copy.deepcopy(draw(odd_values(null)))  # a copy: a later edit must not change ODD_VALUES
        elif kind == "rename":
            new = draw(st.sampled_from([f"{key}x", key.upper(), "", "do", "name", "kind"]) | st.text(max_size=5))
            parent[new] = parent.pop(key)
            involved.append(new)
        elif kind == "duplicate":
            value.extend(copy.deepcopy(value[: draw(st.integers(1, len(value)))]))
        elif kind == "shrink":
            del value[draw(st.integers(0, len(value) - 1)):]
        elif kind == "wrap":
            parent[key] = [[item] for item in value]
        else:
            parent[key] = [inner for item in value for inner in (item if isinstance(item, list) else [item])]
    return document, tuple(dict.fromkeys(involved))


def describe(path: tuple[Key, ...]) -> list[str]:
    """How a message may name the node at `path`: its keys, and an item of a list on the way ("step ", "objects[").

    Any item counts, not only the one at the path's index: an edit may spoil another
    item (a deleted hide makes a later show fail) or shift them (a deleted step).
    """
    names = [key for key in path if isinstance(key, str)]
    lists = [key for key, index in zip(path, (*path[1:], None)) if isinstance(index, int) or key == path[-1]]
    names += ["step " if key == "steps" else f"{key}[" for key in lists if isinstance(key, str)]
    return names


# -- byte-level mutations (shared) --------------------------------------------------------


@st.composite
def mutated_bytes(draw, content: bytes, most: int = 4) -> bytes:
    """`content` with 1 to `most` byte edits: a bit flipped, bytes inserted, a run deleted, or cut short."""
    data = bytearray(content)
    for _ in range(draw(st.integers(1, most))):
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        edit = draw(st.sampled_from(["flip", "insert", "delete", "truncate"]))
        if edit == "flip" and data:
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif edit == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        elif edit == "delete":
            del data[at : at + draw(st.integers(1, 16))]
        else:
            del data[at:]
    return bytes(data)


RANDOM_BYTES = st.binary(max_size=512)
"""Random bytes: anything a file might hold."""


# -- serialisation of mutated documents -----------------------------------------------------


def json_bytes(document: Any) -> bytes:
    """JSON as Python writes it, NaN and Infinity included (json.loads reads them back)."""
    return json.dumps(document).encode("utf-8")


def toml_bytes(document: dict) -> bytes:
    """TOML for any parsed TOML document: `key = value` lines with inline tables and arrays."""
    return "".join(f"{_toml_string(k)} = {_toml_value(v)}\n" for k, v in document.items()).encode("utf-8")


def _toml_string(text: str) -> str:
    """A TOML basic string (also a quoted key): printable ASCII as it is, anything else escaped."""
    plain = (c if " " <= c <= "~" and c not in '"\\' else f"\\U{ord(c):08X}" for c in text)
    return '"' + "".join(plain) + '"'


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{_toml_string(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda path: path.name)
def test_the_toml_writer_round_trips_the_shipped_scripts(script):
    document = script_document(script.name)
    assert tomllib.loads(toml_bytes(document).decode("utf-8")) == document


def test_the_valid_inputs_load():
    for script in SCRIPTS:
        assert assert_loads_or_refuses(SCRIPT, script.read_bytes()) is None
    assert assert_loads_or_refuses(SCENE, json_bytes(scene_document())) is None
    for task in ("stacking", "pouring"):
        assert assert_loads_or_refuses(SKILL, skill_text(task).encode("utf-8")) is None
    assert assert_loads_or_refuses(RUN, run_bytes()) is None


# -- tutor scripts ------------------------------------------------------------------------

SCRIPT_NAMES = st.sampled_from([path.name for path in SCRIPTS])


@st.composite
def mutated_scripts(draw) -> tuple[bytes, tuple[str, ...]]:
    """A shipped script's tables, mutated, written as TOML; with the fields involved."""
    document, involved = draw(mutated_documents(script_document(draw(SCRIPT_NAMES)), null=False))
    return toml_bytes(document), involved


@bounded(150)
@given(mutated_scripts())
def test_a_mutated_script_loads_or_names_the_file_and_field(case):
    assert_loads_or_refuses(SCRIPT, *case)


@bounded(100)
@given(SCRIPT_NAMES.flatmap(lambda name: mutated_bytes((SHIPPED_SCRIPTS / name).read_bytes())))
def test_a_script_with_bytes_mutated_loads_or_names_the_file(content):
    assert_loads_or_refuses(SCRIPT, content)


@bounded(50)
@given(RANDOM_BYTES)
def test_random_bytes_as_a_script_name_the_file(content):
    assert_loads_or_refuses(SCRIPT, content)


@bounded(15, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=mutated_scripts())
def test_the_command_line_refuses_a_mutated_script_in_one_line(case, capsys):
    """`tutelage run BAD.toml`: exit status 2, one `error:` line naming the file, no traceback.

    capsys is shared by the examples (hence the health check off): each reads and
    clears what the one before left. Only scripts the loader refuses are run, so that
    no example plays a whole script.
    """
    content, _ = case
    assume(assert_loads_or_refuses(SCRIPT, content) is not None)
    capsys.readouterr()
    with tempfile.TemporaryDirectory() as folder:
        script = Path(folder) / "teach.toml"
        script.write_bytes(content)
        with time_limit(HANG_S):
            status = cli.main(["run", str(script)])
        out, err = capsys.readouterr()
        assert status == 2, (out, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("tutelage run: error: "), err
        assert str(script) in lines[0] and "Traceback" not in err, err
        assert [p.name for p in Path(folder).iterdir()] == ["teach.toml"]


# -- scene descriptions -------------------------------------------------------------------


@bounded(150)
@given(mutated_documents(scene_document()))
def test_a_mutated_scene_loads_or_names_the_file_and_field(case):
    document, involved = case
    assert_loads_or_refuses(SCENE, json_bytes(document), involved)


@pytest.mark.parametrize("region, loads", [([[0.0, -0.0], [0.1, 0.2]], True), ([[-1e308, 1e308], [0.1, 0.2]], False)],
                         ids=["-0.0", "huge span"])
def test_a_region_numpy_cannot_draw_from_loads_or_is_named(region, loads):
    """Regions numpy's uniform refused (ValueError, OverflowError, naming no file), though x0 <= x1, both finite:
    [0.0, -0.0] is the point 0.0; a span past the largest float is an error."""
    document = scene_document()
    document["objects"][0]["region"] = region
    error = assert_loads_or_refuses(SCENE, json_bytes(document), ("objects[0]: field 'region'",))
    assert (error is None) == loads, error


# -- skill files --------------------------------------------------------------------------

SKILL_TASKS = st.sampled_from(["stacking", "pouring"])


@bounded(200)
@given(SKILL_TASKS.flatmap(lambda task: mutated_documents(json.loads(skill_text(task)))))
def test_a_mutated_skill_file_loads_or_names_the_file_and_field(case):
    document, involved = case
    assert_loads_or_refuses(SKILL, json_bytes(document), involved)


@pytest.mark.parametrize("array", ["weights", "means", "covariances", "responsibility_sums"])
def test_an_integer_too_large_for_a_float_in_a_skill_model_is_named(array):
    """The mutation the walk rarely makes: one number deep in an array, 10**400 (it raised OverflowError)."""
    document = json.loads(skill_text("stacking"))
    row = document["position"][array]
    while isinstance(row[0], list):
        row = row[0]
    row[0] = 10**400
    error = assert_loads_or_refuses(SKILL, json_bytes(document), (f"position.{array}",))
    assert error is not None


@bounded(100)
@given(SKILL_TASKS.flatmap(lambda task: mutated_bytes(skill_text(task).encode("utf-8"))))
def test_a_skill_file_with_bytes_mutated_loads_or_names_the_file(content):
    assert_loads_or_refuses(SKILL, content)


@bounded(50)
@given(RANDOM_BYTES)
def test_random_bytes_as_a_skill_file_name_the_file(content):
    assert_loads_or_refuses(SKILL, content)


# -- run files ----------------------------------------------------------------------------

JSON_MEMBERS = ("header.json", "states.json", "camera.json")
ARRAY_MEMBERS = ("times.npy", "poses.npy", "camera_times.npy", "camera_offsets.npy", "camera_jpeg.npy")


def zipped(members: dict[str, bytes], stored: bool = False) -> bytes:
    """A ZIP archive of `members` (deflated as `RunRecord.save` writes, or stored)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_STORED if stored else zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def npy_bytes(array: np.ndarray) -> bytes:
    """`array` in the .npy format, as `RunRecord.save` writes its arrays."""
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, array, allow_pickle=False)
    return buffer.getvalue()


@st.composite
def mutated_arrays(draw, array: np.ndarray) -> np.ndarray:
    """`array` of another dtype or shape, or with an odd value in it."""
    edit = draw(st.sampled_from(["dtype", "shape", "value"]))
    if edit == "dtype":
        dtype = draw(st.sampled_from(["<f4", "<i8", "|u1", "|b1", "<c16", "<U3", ">f8", "<m8[s]"]))
        try:
            with np.errstate(invalid="ignore"):  # NaN to an integer: whatever the cast gives
                return array.astype(dtype)
        except (TypeError, ValueError):
            return np.zeros(array.shape, dtype=dtype)
    if edit == "shape":
        reshape = draw(st.sampled_from(["scalar", "flat", "more axes", "fewer rows", "more rows", "transposed"]))
        if reshape == "scalar":
            return np.asarray(array.flat[0] if array.size else 0, dtype=array.dtype)
        if reshape == "flat":
            return array.reshape(-1)
        if reshape == "more axes":
            return array[..., None]
        if reshape == "fewer rows":
            return array[: max(len(array) - 1, 0)] if array.ndim else array
        if reshape == "more rows":
            return np.concatenate([array, array[:1]]) if array.ndim else array
        return array.T
    if not array.size:
        return array
    changed = array.copy()
    odd = draw(st.sampled_from([np.nan, np.inf, -1, 0, 2**40, -(2**40)]))
    try:
        changed.flat[draw(st.integers(0, array.size - 1))] = odd
    except (OverflowError, ValueError):  # the dtype cannot hold the odd value (NaN in integers): left as it was
        pass
    return changed


@st.composite
def mutated_run_files(draw) -> tuple[bytes, tuple[str, ...]]:
    """The valid run file with its members mutated; with the fields (members) involved.

    A member is deleted, renamed, added, or its content replaced: a JSON member's
    document mutated or replaced by an odd value, an array of another shape or dtype,
    random bytes, bytes mutated.
    """
    members = run_members()
    name = draw(st.sampled_from(list(members)))
    content = ["document", "odd document"] if name in JSON_MEMBERS else ["array"] if name in ARRAY_MEMBERS else []
    edit = draw(st.sampled_from([*content, "delete", "rename", "add", "random bytes", "mutated bytes"]))
    involved: tuple[str, ...] = (name, name.split(".")[0])
    if edit == "document":
        document, fields = draw(mutated_documents(json.loads(members[name])))
        members[name] = json_bytes(document)
        involved += fields
    elif edit == "odd document":
        members[name] = json_bytes(draw(odd_values(null=True)))
    elif edit == "array":
        array = np.lib.format.read_array(io.BytesIO(members[name]), allow_pickle=False)
        members[name] = npy_bytes(draw(mutated_arrays(array)))
    elif edit == "delete":
        del members[name]
    elif edit == "rename":
        members[name.upper()] = members.pop(name)
    elif edit == "add":
        members["extra.npy"] = draw(st.binary(max_size=64))
        involved = ()
    elif edit == "random bytes":
        members[name] = draw(st.binary(max_size=64))
    else:
        members[name] = draw(mutated_bytes(members[name]))
    return zipped(members, stored=draw(st.booleans())), involved


@bounded(200)
@given(mutated_run_files())
def test_a_run_file_with_members_mutated_loads_or_names_the_file_and_member(case):
    assert_loads_or_refuses(RUN, *case)


@bounded(100)
@given(st.deferred(lambda: mutated_bytes(run_bytes())))
def test_a_run_file_with_bytes_mutated_loads_or_names_the_file(content):
    assert_loads_or_refuses(RUN, content)


@bounded(50)
@given(RANDOM_BYTES | st.binary(max_size=64).map(lambda tail: b"PK\x03\x04" + tail))
def test_random_bytes_as_a_run_file_name_the_file(content):
    assert_loads_or_refuses(RUN, content)
