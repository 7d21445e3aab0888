"""Soak: one interactive session of repeated teach -> learn -> reproduce cycles (issue 11).

The tutor plays one cycle over and over, in the scene of `short_lesson.toml`: two
confirmed stacking demonstrations (red onto green, blue onto yellow, each pair shaken
first), the instruction (magenta then cyan shaken, the left hand raised: one-handed),
a wait while the robot stacks cyan onto magenta, then it puts the three stacked
objects back where they stood, answering "ignore" (the right hand) in case the robot
took a move for a demonstration. The robot runs one `InteractiveSession` throughout;
after each outcome the session goes on (`SessionChart.take_outcome`). One second after
each outcome, the simulator judges the stacking (`check_stacking`, the objects the
robot linked must be cyan and magenta).

Prints a line every simulated minute (sim time, wall time, the minute's real-time
factor, RSS, short-term memory snapshots / maxlen, the wall seconds it spent learning
(`SkillLearner.remember`, timed by wrapping it here) and in the garbage collector, the
tutor's cycles played, the robot's reproductions and their outcomes), then one line per reproduction, a `held:`
line (what grows with the session's length: entries and pickled size of each list),
and a block of `key: value` lines: rss_start_mb (after the first minute, imports and
caches warm), rss_end_mb, rss_growth_mb (goal < 50); rss_full_mb and
rss_growth_since_full_mb (from the first minute the short-term memory is full, "-"
before: it fills for its horizon, 5 min, by design); short_term_snapshots / maxlen;
rtf_first and rtf_last (simulated seconds per wall second over the first and the last
`--window` minutes), rtf_ratio (last / first, goal within 20 % of 1); the same per CPU
second of this process, cpu_rtf_first, cpu_rtf_last, cpu_rtf_ratio (the wall's figures
also measure what else runs on the machine, these do not); cycles (the tutor's
cycles played), reproductions (outcomes reached) and successes. Asserts nothing.
Run: python benchmarks/soak.py [--minutes 30] [--seed 0] [--window 5] [--echo]
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import pickle
import time
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

from session_rtf import Timer  # noqa: E402

from tutelage.architecture.interactive import InteractiveSession  # noqa: E402
from tutelage.architecture.learned_stacking import instruction  # noqa: E402
from tutelage.description.robot import builtin_humanoid  # noqa: E402
from tutelage.description.tutor import builtin_tutor  # noqa: E402
from tutelage.memory.procedural import ProceduralMemory  # noqa: E402
from tutelage.scenarios import gestures as g  # noqa: E402
from tutelage.scenarios.scene import SceneDescription  # noqa: E402
from tutelage.scenarios.success import check_stacking  # noqa: E402
from tutelage.scenarios.tutor_script import SHIPPED_SCRIPTS, load_script  # noqa: E402
from tutelage.sequencing.learner import SkillLearner  # noqa: E402

SCRIPT = SHIPPED_SCRIPTS / "short_lesson.toml"
DEMONSTRATED = (("red", "green"), ("blue", "yellow"))
"""(top, bottom) of each demonstration of a cycle."""
ASKED = ("cyan", "magenta")
"""(top, bottom) the tutor asks the robot to stack."""
REPRODUCTION = 30.0
"""[s] the tutor waits this long after the instruction for the robot to stack (it takes about 15 s)."""
SHORTEST_CYCLE = 60.0
"""[s] a cycle takes at least this long (the script holds enough cycles for the minutes)."""
SETTLE = 1.0
"""[s] after an outcome, the stacking is judged this much later (the objects settle)."""
MINUTE = 60.0


def cycle(scene: SceneDescription) -> list[g.Gesture]:
    """One cycle of the tutor: teach twice, ask, wait, put everything back (ignoring the moves)."""
    gestures: list[g.Gesture] = []
    for top, bottom in DEMONSTRATED:
        gestures += [g.Shake(bottom, seconds=3.0), g.Shake(top, seconds=3.0), g.PickAndPlace(top, onto=bottom),
                     g.RaiseHand("left"), g.Wait(1.0), g.LowerHands()]
    gestures += [*instruction(*ASKED, "one"), g.Wait(REPRODUCTION)]
    for top in (*(top for top, _ in DEMONSTRATED), ASKED[0]):
        home = scene.placements[top]
        gestures += [g.Move(top, to=(home.x, home.y)), g.Wait(1.5), g.RaiseHand("right"), g.Wait(1.0), g.LowerHands()]
    return gestures


def rss_mb() -> float:
    """The process's resident set size now [MB] (VmRSS of /proc/self/status)."""
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


@dataclass
class Cycle:
    """A reproduction: the chart's outcome, when [s], and whether the simulator sees cyan on magenta."""

    outcome: str
    time: float
    success: bool | None = None  # None until judged, SETTLE s after the outcome
    why: str = ""


def judge(interactive: InteractiveSession, record: Cycle) -> None:
    """Judge the stacking of `record` in the simulator, as the shipped lesson's run does."""
    top, bottom = ASKED
    measured = check_stacking(interactive.session.world, top, bottom)
    roles = interactive.roles
    if record.outcome != "one_handed_done":
        record.success, record.why = False, record.outcome
    elif roles != {"L1": top, "L2": bottom}:
        record.success, record.why = False, f"L1 = {roles.get('L1')}, L2 = {roles.get('L2')}"
    else:
        record.success = measured.success
        record.why = "" if measured.success else f"not stacked ({measured.horizontal_error * 1000:.0f} mm off)"


class CollectorTime:
    """Wall seconds [s] spent in Python's cyclic garbage collector while installed (a `gc.callbacks` entry)."""

    def __init__(self) -> None:
        self.seconds, self._began = 0.0, 0.0

    def __call__(self, phase: str, info: dict[str, int]) -> None:
        if phase == "start":
            self._began = time.perf_counter()
        else:
            self.seconds += time.perf_counter() - self._began


def held(interactive: InteractiveSession) -> dict[str, tuple[int, float]]:
    """What the session holds that grows with its length: entries and pickled size [KB] (a proxy of the memory) of each."""
    session = interactive.session
    lists = {
        "robot log": session.ctx.log,
        "posture events": session.postures,
        "saliency cues": session.perception.saliency.cues,
        "tutor timeline": session.tutor.timeline,
        "chart configurations": interactive.recorder.entries,
        "chart transitions": interactive.recorder.transitions,
        "segments seen": interactive.demonstrations,
        "learning reports": interactive.reports,
        "learner's demonstrations": interactive.learner.demonstrations,
    }
    return {name: (len(entries), len(pickle.dumps(entries)) / 1024.0) for name, entries in lists.items()}


def soak(minutes: float, seed: int, window: float, echo: bool = False) -> dict[str, float | int | str]:
    """Run the soak for `minutes` simulated minutes; prints a line per minute, returns the final figures."""
    scene = load_script(SCRIPT, seed).scene
    one = cycle(scene)
    repeats = math.ceil(minutes * MINUTE / SHORTEST_CYCLE) + 1
    interactive = InteractiveSession(builtin_humanoid(), scene, builtin_tutor(), one * repeats,
                                     ProceduralMemory.shipped("stacking"), "stacking", seed=seed,
                                     echo=print if echo else None)
    world, memory = interactive.session.world, interactive.session.perception.short_term
    cycles: list[Cycle] = []
    chunks: list[tuple[float, float, float]] = []  # (simulated, wall, CPU) seconds of each minute
    rss_start = rss_full = None
    learning, collector = Timer(SkillLearner, "remember"), CollectorTime()
    learning.install()
    gc.callbacks.append(collector)
    began = time.perf_counter()
    try:
        for minute in range(1, math.ceil(minutes) + 1):
            learning.reset()
            collector.seconds = 0.0
            end, sim_started = min(minute, minutes) * MINUTE, world.time
            started, cpu_started = time.perf_counter(), time.process_time()
            while world.time < end - 1e-9:
                due = [c.time + SETTLE for c in cycles if c.success is None]
                if interactive.run(min([end, *due]) - world.time) is not None:
                    cycles.append(Cycle(interactive.chart.take_outcome(), world.time))
                for record in cycles:
                    if record.success is None and world.time >= record.time + SETTLE - 1e-9:
                        judge(interactive, record)
            chunks.append((world.time - sim_started, time.perf_counter() - started, time.process_time() - cpu_started))
            rss = rss_mb()
            rss_start = rss if rss_start is None else rss_start
            if rss_full is None and len(memory.snapshots) == memory.snapshots.maxlen:
                rss_full = rss
            outcomes = " ".join(f"{c.outcome}:{'ok' if c.success else c.why or '?'}" for c in cycles[-3:])
            print(f"sim {world.time:7.1f} s  wall {time.perf_counter() - began:7.1f} s  "
                  f"rtf {rtf(chunks[-1:]):5.2f} (cpu {rtf(chunks[-1:], cpu=True):5.2f})  rss {rss:7.1f} MB  "
                  f"short-term {len(memory.snapshots)}/{memory.snapshots.maxlen}  "
                  f"learning {learning.seconds:4.1f} s  gc {collector.seconds:4.2f} s  "
                  f"cycles {played(interactive, one)}, reproductions {len(cycles)} (last: {outcomes or '-'})",
                  flush=True)
    finally:
        interactive.close()
        learning.uninstall()
        gc.callbacks.remove(collector)
    for number, record in enumerate(cycles, start=1):
        print(f"cycle {number}: {record.outcome} at {record.time:.1f} s, success {record.success}"
              + (f" ({record.why})" if record.why else ""))
    print("held: " + ", ".join(f"{name} {n} ({kb:.0f} KB)" for name, (n, kb) in held(interactive).items()))
    count = max(1, min(len(chunks), math.ceil(window)))
    first, last = chunks[:count], chunks[-count:]
    rss_end = rss_mb()
    return {
        "rss_start_mb": round(rss_start, 1),
        "rss_end_mb": round(rss_end, 1),
        "rss_growth_mb": round(rss_end - rss_start, 1),
        "rss_full_mb": "-" if rss_full is None else round(rss_full, 1),
        "rss_growth_since_full_mb": "-" if rss_full is None else round(rss_end - rss_full, 1),
        "short_term_snapshots": f"{len(memory.snapshots)} / {memory.snapshots.maxlen}",
        "rtf_first": round(rtf(first), 3),
        "rtf_last": round(rtf(last), 3),
        "rtf_ratio": round(rtf(last) / rtf(first), 3),
        "cpu_rtf_first": round(rtf(first, cpu=True), 3),
        "cpu_rtf_last": round(rtf(last, cpu=True), 3),
        "cpu_rtf_ratio": round(rtf(last, cpu=True) / rtf(first, cpu=True), 3),
        "cycles": played(interactive, one),
        "reproductions": len(cycles),
        "successes": sum(bool(c.success) for c in cycles),
    }


def played(interactive: InteractiveSession, one: list[g.Gesture]) -> int:
    """How many cycles of `one` the tutor has played to their end."""
    tutor = interactive.session.tutor
    return (len(tutor.timeline) - (tutor.current is not None)) // len(one)


def rtf(chunks: list[tuple[float, float, float]], cpu: bool = False) -> float:
    """Simulated seconds per wall second (per CPU second of this process, with `cpu`) over (simulated, wall, CPU) seconds."""
    return sum(c[0] for c in chunks) / sum(c[2] if cpu else c[1] for c in chunks)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=30.0, help="simulated minutes of the session")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--window", type=float, default=5.0, help="minutes at the start and at the end whose RTF is compared")
    parser.add_argument("--echo", action="store_true", help="print the robot's log lines too")
    args = parser.parse_args()
    for key, value in soak(args.minutes, args.seed, args.window, args.echo).items():
        print(f"{key}: {value}")


if __name__ == "__main__":
    main()
