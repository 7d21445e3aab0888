"""SIGKILL at any moment never leaves a torn skill file or run file, and the next write clears what a killed writer left.

The main test kills real child processes, at seeded random moments, while they write
real learned skills (`SkillMemory.store`) and real run records (`RunRecord.save`) over
and over, and checks after every kill that each file is absent or loads completely as
one of the versions the child wrote. The smaller tests pin down what `write_atomic`
does with temporaries: a killed writer's is removed by the next write to its target, a
live writer's (another process's or another thread's) never is.
"""

import inspect
import os
import queue
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage import files
from tutelage.files import temporary_pattern, write_atomic
from tutelage.learning import learn_skill, synthetic
from tutelage.memory.skill_memory import SkillMemory, load_skill, save_skill, skill_document
from tutelage.viewer.run_record import RunRecord, load_run

VERSIONS = 3
"""Distinct contents the child cycles through, for each file."""
SKILL_NAME = "stacking"
RUN_NAME = "lesson.run.npz"
ITERATIONS = 12
DEADLINE_S = 120.0
"""The kill loop stops after ITERATIONS kills or this long, whichever comes first. Each kill costs a child's
start (importing tutelage: 1-3 s on a busy machine), so the bound is generous: about 20 s idle."""
LEAST_KILLS = 8
"""Fewer kills than this within DEADLINE_S prove too little."""
WAIT_S = 30.0
"""The longest any single wait on a child may take (its start-up on a busy machine)."""


def build_record(version: int) -> RunRecord:
    """A run record of 200 samples of 400 frames (about 2 MB saved), its poses drawn from `version`."""
    rng = np.random.default_rng(version)
    samples, count = 200, 400
    frames = [f"frame{f}" for f in range(count)]
    poses = np.tile(np.eye(4), (samples, count, 1, 1))
    poses[..., :3, :3] = Rotation.random(samples * count, random_state=rng).as_matrix().reshape(samples, count, 3, 3)
    poses[..., :3, 3] = rng.normal(size=(samples, count, 3))
    record = RunRecord("kills", {"version": version}, rate_hz=50.0)
    for n in range(samples):
        record.add_sample(n / 50.0, frames, poses[n], {"version": version, "log": 0})
    return record


WRITER = '''
import itertools, sys
from pathlib import Path
import numpy as np
from scipy.spatial.transform import Rotation
from tutelage.memory.skill_memory import SkillMemory, load_skill
from tutelage.viewer.run_record import RunRecord
''' + inspect.getsource(build_record) + '''
prepared, target, run_name = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
versions, first = int(sys.argv[4]), int(sys.argv[5])
skills = [load_skill(prepared / f"v{v}.skill.json") for v in range(versions)]
records = [build_record(v) for v in range(versions)]
memory = SkillMemory(target)
print("ready", flush=True)
for i in itertools.count(first):
    v = i % versions
    print(f"start skill {v}", flush=True)
    memory.store(skills[v])
    print(f"done skill {v}", flush=True)
    print(f"start run {v}", flush=True)
    records[v].save(target / run_name)
    print(f"done run {v}", flush=True)
'''
"""The child (argv: prepared skills, target folder, run file name, versions, first version): stores skill version v,
then saves run version v, for v = first, first + 1, .. (mod versions), printing a line before and after each write."""


class Child:
    """A child Python process running `code` with `args`, its output lines gathered as they come."""

    def __init__(self, code: str, *args: str) -> None:
        self.process = subprocess.Popen([sys.executable, "-c", code, *args], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True)
        self.lines: list[str] = []
        self._new: queue.Queue[str | None] = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self._new.put(line.strip())
        self._new.put(None)

    def wait_for(self, wanted, timeout: float = WAIT_S) -> None:
        """Read lines until one for which `wanted(line)` holds; fails after `timeout` s or at the child's end."""
        end = time.monotonic() + timeout
        while True:
            try:
                line = self._new.get(timeout=max(0.0, end - time.monotonic()))
            except queue.Empty:
                self.kill()
                pytest.fail(f"the child said nothing wanted within {timeout} s; it said {self.lines[-5:]}")
            if line is None:
                pytest.fail(f"the child ended (status {self.process.wait(WAIT_S)}) before the wanted line; it said {self.lines[-5:]}")
            self.lines.append(line)
            if wanted(line):
                return

    def kill(self) -> None:
        """SIGKILL it, reap it (a zombie would still hold its locks) and gather the lines it printed."""
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(WAIT_S)
        self._reader.join(WAIT_S)
        while (line := self._new.get_nowait()) is not None:
            self.lines.append(line)


def nth_start(kind: str, n: int):
    """A `Child.wait_for` test for the line that starts the child's n-th write of the `kind` file."""
    starts = 0

    def wanted(line: str) -> bool:
        nonlocal starts
        starts += line.startswith(f"start {kind} ")
        return starts == n and line.startswith(f"start {kind} ")

    return wanted


def temporaries(folder: Path) -> list[Path]:
    return sorted(folder.glob(".*.tmp"))


def writer_of(temporary: Path, target: Path) -> int:
    """The pid in a temporary's name; fails if the name is not one `write_atomic` gives `target`'s temporaries."""
    match = temporary_pattern(target).match(temporary.name)
    assert match, f"{temporary.name} is not a temporary of {target.name}"
    return int(match["pid"])


@pytest.fixture
def prepared(tmp_path: Path) -> Path:
    """VERSIONS skill files, one skill name, each learned from other synthetic stackings."""
    folder = tmp_path / "prepared"
    for version in range(VERSIONS):
        demonstrations = synthetic.stacking_demonstrations(3, np.random.default_rng(version))
        skill = learn_skill(demonstrations, SKILL_NAME, task_space="L1.bottom@L2.top", max_components=3)
        save_skill(skill, folder / f"v{version}.skill.json")
    return folder


def test_sigkill_mid_write_never_leaves_a_torn_file(prepared: Path, tmp_path: Path):
    """Kill the writer at random moments, ITERATIONS times: each file is always absent (before its first write) or
    one whole version, the one last written or the one being written; a killed writer's temporary is gone once
    the next writer has written that file; and kills did land mid-write (temporaries left), so this proves something."""
    skills = [skill_document(load_skill(prepared / f"v{v}.skill.json")) for v in range(VERSIONS)]
    records = [build_record(v) for v in range(VERSIONS)]
    assert all(skills[a] != skills[b] for a in range(VERSIONS) for b in range(a)), "the versions must differ"
    target = tmp_path / "memory"
    paths = {"skill": SkillMemory(target).path(SKILL_NAME), "run": target / RUN_NAME}
    rng = random.Random(11)
    on_disk: dict[str, int | None] = {"skill": None, "run": None}  # the version each file holds, None: absent
    torn = {"skill": 0, "run": 0}  # kills that left a temporary of that file behind
    in_flight = {"skill": 0, "run": 0}  # kills after a "start" line and before its "done"
    cleared = 0  # leftovers of a killed writer removed by a later writer
    left: list[Path] = []
    started = time.monotonic()
    iterations = 0
    while iterations < ITERATIONS and time.monotonic() - started < DEADLINE_S:
        child = Child(WRITER, str(prepared), str(target), RUN_NAME, str(VERSIONS), str(iterations))
        child.wait_for(lambda line: line == "ready")
        if iterations % 2:  # anywhere in the writing
            time.sleep(rng.uniform(0.0, 0.5))
        else:  # aimed: just after the child starts its n-th write of one file
            child.wait_for(nth_start(rng.choice(["skill", "run"]), rng.randint(1, 3)))
            time.sleep(rng.uniform(0.0, 0.004))
        child.kill()
        iterations += 1
        before, left = left, temporaries(target)
        cleared += len(set(before) - set(left))
        for kind, path in paths.items():
            said = [line.split() for line in child.lines if line.split()[1:2] == [kind]]
            done = [int(version) for what, _, version in said if what == "done"]
            allowed = {done[-1] if done else on_disk[kind]}
            if said and said[-1][0] == "start":  # killed while writing this file
                allowed.add(int(said[-1][2]))
                in_flight[kind] += 1
            found = None
            if path.exists():
                found = (skills.index(skill_document(load_skill(path))) if kind == "skill"
                         else records_index(records, load_run(path)))
            assert found in allowed, f"kill {iterations}: the {kind} file holds version {found}, not one of {allowed}"
            on_disk[kind] = found
            writers = {writer_of(t, path) for t in left if temporary_pattern(path).match(t.name)}
            torn[kind] += child.process.pid in writers
            if done:  # this child's writes of `path` removed every earlier leftover of it
                assert writers <= {child.process.pid}, f"kill {iterations}: leftovers of {writers} stayed"
        assert all(any(temporary_pattern(p).match(t.name) for p in paths.values()) for t in left), left
    print(f"{iterations} kills in {time.monotonic() - started:.1f} s: temporaries left (torn writes) {torn}, "
          f"killed between start and done {in_flight}, leftovers cleared by the next writer {cleared}")
    assert iterations >= LEAST_KILLS, f"only {iterations} kills within {DEADLINE_S} s: the machine is too slow for this test"
    assert sum(torn.values()) >= 3, f"too few kills landed mid-write to prove anything: {torn}"
    assert cleared >= 1
    SkillMemory(target).store(load_skill(prepared / "v0.skill.json"))  # one more write of each file clears
    records[0].save(paths["run"])  # the last child's leftovers too
    assert not temporaries(target)
    assert skill_document(load_skill(paths["skill"])) == skills[0] and records_index(records, load_run(paths["run"])) == 0


def records_index(records: list[RunRecord], loaded: RunRecord) -> int:
    """Which of `records` `loaded` equals in every header field, time, pose and state; fails if none."""
    for version, record in enumerate(records):
        if (loaded.header == record.header and loaded.times == record.times and loaded.states == record.states
                and np.array_equal(np.stack(loaded._poses), np.stack(record._poses))):
            return version
    pytest.fail(f"the run file is none of the {len(records)} versions written (options {loaded.header['options']})")


# --- what becomes of temporaries ------------------------------------------------------------


HALF_WRITER = """
import sys
from tutelage.files import write_atomic

def write(stream):
    stream.write(b"half")
    stream.flush()
    print("writing", flush=True)
    sys.stdin.readline()  # until the test says go on, or closes our stdin
    stream.write(b" and the rest")

write_atomic(sys.argv[1], write)
print("written", flush=True)
"""
"""A child that writes half its file, says so, and writes the rest when a line comes in on its stdin."""


def test_a_killed_writers_temporary_is_removed_by_the_next_write(tmp_path: Path):
    """A writer killed mid-write leaves its temporary (named with its pid) and no target; the next write
    to that target removes the temporary."""
    target = tmp_path / "result.json"
    child = Child(HALF_WRITER, str(target))
    child.wait_for(lambda line: line == "writing")
    child.kill()
    [left] = temporaries(tmp_path)
    assert writer_of(left, target) == child.process.pid and left.read_bytes() == b"half"
    assert not target.exists()
    write_atomic(target, lambda stream: stream.write(b"whole"))
    assert not temporaries(tmp_path) and target.read_bytes() == b"whole"


def test_a_live_writers_temporary_is_never_removed(tmp_path: Path):
    """Writes to a target while another process is half-way through writing it leave its temporary alone:
    that writer finishes, and its file replaces theirs."""
    target = tmp_path / "result.json"
    child = Child(HALF_WRITER, str(target))
    try:
        child.wait_for(lambda line: line == "writing")
        for text in (b"first", b"second"):
            write_atomic(target, lambda stream: stream.write(text))
            [theirs] = temporaries(tmp_path)
            assert writer_of(theirs, target) == child.process.pid and theirs.read_bytes() == b"half"
        child.process.stdin.write("go on\n")
        child.process.stdin.flush()
        child.wait_for(lambda line: line == "written")
        assert child.process.wait(WAIT_S) == 0
    finally:
        if child.process.poll() is None:
            child.kill()
    assert target.read_bytes() == b"half and the rest" and not temporaries(tmp_path)


def test_a_temporary_of_another_thread_of_this_process_is_never_removed(tmp_path: Path):
    """The same holds within one process: a thread's half-written temporary survives another thread's write."""
    target = tmp_path / "result.json"
    writing, go_on = threading.Event(), threading.Event()

    def slow(stream) -> None:
        stream.write(b"slow")
        writing.set()
        assert go_on.wait(WAIT_S)

    thread = threading.Thread(target=write_atomic, args=(target, slow))
    thread.start()
    try:
        assert writing.wait(WAIT_S)
        write_atomic(target, lambda stream: stream.write(b"fast"))
        assert target.read_bytes() == b"fast" and len(temporaries(tmp_path)) == 1
    finally:
        go_on.set()
        thread.join(WAIT_S)
    assert target.read_bytes() == b"slow" and not temporaries(tmp_path)


def test_only_the_targets_own_dead_temporaries_are_removed(tmp_path: Path):
    """A write removes its target's unlocked temporaries, and no other file: not other targets' temporaries,
    not temporaries of the older name without a pid, not a write check's probe."""
    dead = tmp_path / f".a.json.{os.getpid() + 1}.abcd_123.tmp"  # no one holds its lock: its writer is gone
    others = [tmp_path / name for name in (".b.json.77.abcd_123.tmp", ".a.json.abcd_123.tmp", ".a.json.qwertyui.probe",
                                           "a.json.77.abcd_123.tmp", ".a.json.x.77.abcd_123.tmp")]
    for path in (dead, *others):
        path.write_bytes(b"left")
    write_atomic(tmp_path / "a.json", lambda stream: stream.write(b"{}"))
    assert not dead.exists() and all(path.exists() for path in others)
    assert (tmp_path / "a.json").read_bytes() == b"{}"


def test_a_temporary_taken_for_a_dead_writers_before_it_is_locked_is_made_anew(tmp_path: Path, monkeypatch):
    """If a cleaner removes our temporary between its creation and our lock (it looked like a dead writer's),
    the write makes another one and still succeeds."""
    made = []
    mkstemp = files.tempfile.mkstemp

    def raced(*args, **kwargs):
        descriptor, name = mkstemp(*args, **kwargs)
        if not made:
            os.unlink(name)  # what a cleaner does in that instant
        made.append(name)
        return descriptor, name

    monkeypatch.setattr(files.tempfile, "mkstemp", raced)
    write_atomic(tmp_path / "a.json", lambda stream: stream.write(b"{}"))
    assert len(made) == 2 and (tmp_path / "a.json").read_bytes() == b"{}" and not temporaries(tmp_path)
