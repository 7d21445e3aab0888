"""Determinism: one scenario, seed and options give one result JSON, whether run twice in a row or in a process pool.

Each case runs its scenario twice through `tutelage run --result` in this process, one
after the other (state the first run left behind, a cache or a global random generator,
would show in the second), and once through `tutelage sweep --workers 2`, whose
runs.jsonl holds what the pool's fresh spawned processes returned, two runs at a time.
Only the fields of WALL_CLOCK_FIELDS may differ; any other difference fails, listed by path.
"""

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from tutelage import cli
from tutelage.architecture import sweep

WALL_CLOCK_FIELDS = (
    "wall_time_s",  # every scenario (attention: per sensor too): the wall-clock seconds the run took
    "real_time_factor",  # sim_time_s / wall_time_s
    "planning/plan_s",  # an optimised learned movement: wall-clock seconds its plan took,
    "planning/waited_for_plan_s",  # how long the robot waited for it,
    "planning/paused_s",  # how long it paused in all,
    "planning/paused_control_periods",  # and that pause in control periods
    "optimisation/seconds",  # the R-Prop's wall-clock seconds
)
"""The result fields that measure the wall clock, not the run. "a/b" is the field b of an object under the key a;
each is left out wherever it is in the result. Nothing else may differ between runs."""

SWEEP_LEAVES_OUT = ("log",)
"""What `sweep.run_one` drops from a successful run's result (its progress log), so a pool's result lacks it."""


@dataclass(frozen=True)
class Case:
    """A scenario: `tutelage run` arguments without --seed ("SCRIPT": the tiny tutor script), and the values of
    one option (`option`, or None) and the seeds it is run with."""

    argv: tuple[str, ...]
    seeds: tuple[int, ...]
    option: str | None = None
    values: tuple[str | None, ...] = (None,)

    def runs(self) -> list[tuple[str | None, int]]:
        return [(value, seed) for value in self.values for seed in self.seeds]


CASES = [
    pytest.param(Case(("stacking", "--scripted"), (3,), "hands", ("one", "both")), id="scripted-stacking"),
    pytest.param(Case(("SCRIPT",), (1, 2)), id="tutor-script"),
    pytest.param(Case(("attention", "--sensor", "tracker"), (0,)), id="attention", marks=pytest.mark.slow),
]


def is_wall_clock(keys: tuple[str, ...]) -> bool:
    """Whether the field at `keys` (the object keys from the result's root) is one of WALL_CLOCK_FIELDS."""
    return any(keys[-len(parts):] == parts for parts in (tuple(f.split("/")) for f in WALL_CLOCK_FIELDS))


def without_wall_clock(value: Any, keys: tuple[str, ...] = ()) -> Any:
    """`value` (a result, or part of one at `keys`) with every WALL_CLOCK_FIELDS field left out."""
    if isinstance(value, dict):
        return {k: without_wall_clock(v, (*keys, k)) for k, v in value.items() if not is_wall_clock((*keys, k))}
    if isinstance(value, list):
        return [without_wall_clock(v, keys) for v in value]
    return value


ABSENT = object()
"""What `differences` shows as "<absent>": the value of a key one side lacks."""


def differences(a: Any, b: Any, where: str = "") -> list[str]:
    """Every place where `a` and `b` differ, as "path: a-value != b-value" (a missing key is "<absent>")."""
    if isinstance(a, dict) and isinstance(b, dict):
        found = []
        for key in sorted(set(a) | set(b)):
            path = f"{where}/{key}"
            if key not in a or key not in b:
                found.append(f"{path}: {shown(a.get(key, ABSENT))} != {shown(b.get(key, ABSENT))}")
            else:
                found.extend(differences(a[key], b[key], path))
        return found
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [line for n, (x, y) in enumerate(zip(a, b)) for line in differences(x, y, f"{where}[{n}]")]
    return [] if a == b and type(a) is type(b) else [f"{where or '/'}: {shown(a)} != {shown(b)}"]


def shown(value: Any) -> str:
    """`value` as JSON, cut to 100 characters, or "<absent>"."""
    text = "<absent>" if value is ABSENT else json.dumps(value)
    return text if len(text) <= 100 else text[:97] + "..."


def assert_same(a: dict[str, Any], b: dict[str, Any], what: str) -> None:
    """Fail, listing the paths, if `a` and `b` differ anywhere but in WALL_CLOCK_FIELDS."""
    found = differences(without_wall_clock(a), without_wall_clock(b))
    assert not found, f"{what}: {len(found)} differences beyond the wall clock:\n" + "\n".join(found[:40])


def test_the_comparison_sees_any_difference_but_the_wall_clock():
    """What the test below relies on: a changed value, a missing key or a changed type fails, named by path;
    wall-clock fields at any depth do not."""
    result = {"seed": 1, "wall_time_s": 2.0, "tracker": {"wall_time_s": 3.0, "checks": {"a": True}},
              "planning": {"plan_s": 0.5, "paused_s": 0.1, "start": [0.1, 0.2]}, "steps": [{"seconds": 2.0}]}
    timed = json.loads(json.dumps(result))
    timed["wall_time_s"], timed["tracker"]["wall_time_s"], timed["planning"]["plan_s"] = 9.0, 9.0, 9.0
    assert_same(result, timed, "only wall clocks changed")
    changed = json.loads(json.dumps(result))
    changed["planning"]["start"][1] = 0.3
    changed["steps"][0]["seconds"] = 2  # "seconds" alone is no wall clock, and 2 is not 2.0
    del changed["tracker"]["checks"]["a"]
    assert differences(without_wall_clock(result), without_wall_clock(changed)) == [
        "/planning/start[1]: 0.2 != 0.3", "/steps[0]/seconds: 2.0 != 2", "/tracker/checks/a: true != <absent>"]


def run_here(path: Path, argv: list[str]) -> dict[str, Any]:
    """`tutelage run ARGV --result PATH --quiet` in this process; its result."""
    assert cli.main(["run", *argv, "--result", str(path), "--quiet"]) == 0, f"tutelage run {' '.join(argv)} failed"
    return json.loads(path.read_text())


@pytest.mark.parametrize("case", CASES)
def test_the_same_run_gives_the_same_result_serially_and_in_the_pool(case: Case, tmp_path: Path, tiny_script: Path):
    """Every (option value, seed) of `case` run twice in this process gives one result, and the sweep's process
    pool gives that result too (without the log it leaves out)."""
    argv = [str(tiny_script) if arg == "SCRIPT" else arg for arg in case.argv]
    serial = {}
    for value, seed in case.runs():
        options = [*argv, *([f"--{case.option}", value] if case.option else []), "--seed", str(seed)]
        first, second = (run_here(tmp_path / f"{value}-{seed}-{n}.json", options) for n in (1, 2))
        assert_same(first, second, f"tutelage run {' '.join(options)}, twice in one process")
        serial[value, seed] = first

    out = tmp_path / "sweep"
    values = [f"--{case.option}", ",".join(case.values)] if case.option else []
    seeds = ",".join(str(seed) for seed in case.seeds)
    assert cli.main(["sweep", *argv, *values, "--seeds", seeds, "--workers", "2", "--out", str(out)]) == 0
    records = [json.loads(line) for line in (out / sweep.RUNS_FILE).read_text().splitlines()]
    pool = {(r["condition"].get(case.option), r["seed"]): r["result"] for r in records}
    assert sorted(pool, key=str) == sorted(serial, key=str)
    for key, result in pool.items():
        expected = serial[key]
        if result.get("success"):
            expected = {k: v for k, v in expected.items() if k not in SWEEP_LEAVES_OUT}
        assert_same(expected, result, f"{' '.join(argv)} {case.option or ''} {key}: in this process and in the pool")
