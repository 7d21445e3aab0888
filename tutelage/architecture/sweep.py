"""`tutelage sweep`: one scenario over many seeds and conditions, in a process pool or on Ray.

    tutelage sweep SCENARIO|FILE.toml --seeds 0-9 [--hands one,both] [--sensor tracker,camera]
        [--objects blocks,candle] [--noise 0.005] [--dropout 0.1] [--scripted]
        [--workers N | --ray ADDRESS|auto] --out DIR

The conditions are the cartesian product of the values listed for the scenario's own
options (`scenario_runs.SCENARIOS`; each value checked as `tutelage run` checks it), and
of `--noise` [m] and `--dropout` (share of missing samples) for the conditions that see
through the motion tracker (`Scenario.tracker`). Every (condition, seed) is the same
plain call `run_one(target, options) -> result`, run in a `ProcessPoolExecutor` (spawn,
one fresh process per run) or as a Ray task; finished runs are appended to
`DIR/runs.jsonl` as they come in, and `DIR/summary.json` and `DIR/summary.png`
(`sweep_summary`) are written at the end. Started again with the same `--out`, a sweep
skips the runs already in `runs.jsonl` (a last line cut short by a kill is dropped).
"""

from __future__ import annotations

import argparse
import fcntl
import itertools
import json
import math
import multiprocessing
import os
import sys
import time as wallclock
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from tutelage.architecture import cli as run_cli
from tutelage.architecture.scenario_runs import ALL_SCENARIOS, SCENARIOS, Scenario, scenario_for, title
from tutelage.architecture.sweep_summary import condition_key, plot_summary, summarise
from tutelage.files import write_json_atomic

RUNS_FILE = "runs.jsonl"
SUMMARY_FILE = "summary.json"
PLOT_FILE = "summary.png"
TRACKER_OPTIONS = ("noise", "dropout")
"""The sweep's options that set the motion tracker (see `scenario_runs.tracker_settings`)."""

RunFunction = Callable[[str, dict[str, Any]], dict[str, Any]]
Submit = Callable[..., Future]
"""submit(function, *arguments) -> a Future of function(*arguments), as `Executor.submit`."""


class SweepError(RuntimeError):
    """The sweep cannot go on (a worker process died, a runs file that is not one); one line."""


# --- the command line's values ---------------------------------------------------------


def seed_list(text: str) -> tuple[int, ...]:
    """argparse type of `--seeds`: whole numbers >= 0 and inclusive ranges, comma-separated ("0-4,7")."""
    seeds: list[int] = []
    for item in text.split(","):
        low, dash, high = item.strip().partition("-")
        try:
            first, last = int(low), int(high if dash else low)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected seeds >= 0 and ranges such as 0-9,12, got {text!r}") from None
        if first < 0 or last < first:
            where = f"{item.strip()!r} in {text!r}" if item.strip() != text.strip() else repr(text)
            raise argparse.ArgumentTypeError(f"{where}: a range goes from a seed >= 0 up to one >= it")
        for seed in range(first, last + 1):
            if seed in seeds:
                raise argparse.ArgumentTypeError(f"seed {seed} is given twice in {text!r}")
            seeds.append(seed)
    return tuple(seeds)


def value_list(text: str) -> tuple[str, ...]:
    """argparse type of a scenario option's values: comma-separated, none empty or twice ("one,both")."""
    values = tuple(v.strip() for v in text.split(","))
    if any(not v for v in values):
        raise argparse.ArgumentTypeError(f"expected comma-separated values, got {text!r}")
    if len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"a value is given twice in {text!r}")
    return values


def number_list(low: float, below: float, what: str) -> Callable[[str], tuple[float, ...]]:
    """argparse type of comma-separated numbers x with low <= x < below, each one `what`."""

    def parse(text: str) -> tuple[float, ...]:
        try:
            numbers = tuple(float(v) for v in value_list(text))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, comma-separated, got {text!r}") from None
        if not all(math.isfinite(x) and low <= x < below for x in numbers):
            raise argparse.ArgumentTypeError(f"expected {what}, comma-separated, got {text!r}")
        return numbers

    return parse


def workers_value(text: str) -> int:
    """argparse type of `--workers`: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return value


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    """The `sweep` subcommand's arguments."""
    parser.add_argument("scenario", metavar="SCENARIO",
                        help=f"{' | '.join(sorted(SCENARIOS))} | FILE.toml (as for tutelage run)")
    parser.add_argument("--seeds", type=seed_list, default=(0,), metavar="LIST",
                        help="seeds and inclusive ranges, comma-separated, e.g. 0-9 or 0-4,7 (default 0)")
    parser.add_argument("--scripted", action="store_true", help="stacking: the pre-programmed sequence (as for tutelage run)")
    parser.add_argument("--noise", type=number_list(0.0, math.inf, "numbers >= 0"), metavar="M,...",
                        help="the motion tracker's position noise, standard deviation per coordinate [m] "
                             "(default 0.002); for conditions that see through the tracker")
    parser.add_argument("--dropout", type=number_list(0.0, 1.0, "shares 0 <= share < 1"), metavar="SHARE,...",
                        help="share of the tracker's readings in which a marker is missing, lost 0.5 s at a time "
                             "(default 0); for conditions that see through the tracker")
    parser.add_argument("--workers", type=workers_value, default=None,
                        help=f"processes of the local pool (default: the cores, here {os.cpu_count()})")
    parser.add_argument("--ray", metavar="ADDRESS", default=None,
                        help="run as Ray tasks instead: on the cluster at ADDRESS, the running one (auto), or "
                             "one started here (local); needs tutelage[cluster], and tutelage on every node")
    parser.add_argument("--out", metavar="DIR", required=True,
                        help=f"folder of {RUNS_FILE}, {SUMMARY_FILE} and {PLOT_FILE}; a sweep started again "
                             "with it skips the runs already done")
    run_cli.add_scenario_options(parser, live=False, listed=value_list)


# --- the plan ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SweepPlan:
    """A checked sweep: what to run (`target`: a scenario's name or a script's path) under which
    conditions (label, options beyond the seed), for which seeds."""

    target: str
    scenario: Scenario
    conditions: tuple[tuple[str, dict[str, Any]], ...]
    seeds: tuple[int, ...]

    def runs(self) -> list[tuple[dict[str, Any], int]]:
        """Every (condition, seed), condition by condition."""
        return [(condition, seed) for _, condition in self.conditions for seed in self.seeds]


def plan_sweep(args: argparse.Namespace) -> SweepPlan:
    """Resolve and check every condition of the sweep `args` asks for, before anything runs.

    Raises:
        UsageError: for an unknown scenario, an option or value it does not take (one
            line naming the option, as `tutelage run` says it), or `--noise`/`--dropout`
            where no condition sees through the motion tracker.
    """
    names = sorted({name for s in ALL_SCENARIOS for name in s.options})
    listed = {name: getattr(args, name) for name in names if getattr(args, name, None) is not None}
    conditions: list[dict[str, Any]] = []
    for values in itertools.product(*listed.values()):
        single = argparse.Namespace(scenario=args.scenario, seed=0, scripted=args.scripted, **dict.fromkeys(names))
        vars(single).update(zip(listed, values))
        plan = run_cli.plan_run(single)
        condition = {k: v for k, v in plan.options.items() if k != "seed"}
        if plan.scenario.tracker is not None and plan.scenario.tracker(plan.options):
            from tutelage.perception.motion_tracker import TrackerSettings

            noises = args.noise or (TrackerSettings().position_noise,)
            for noise, dropout in itertools.product(noises, args.dropout or (0.0,)):
                conditions.append({**condition, "noise": noise, "dropout": dropout})
        else:
            conditions.append(condition)
    scenario = plan.scenario
    given = [f"--{name}" for name in TRACKER_OPTIONS if getattr(args, name) is not None]
    if given and not any("noise" in c for c in conditions):
        reason = "it does not use one" if scenario.tracker is None else "none of its conditions uses it"
        verb = "sets" if len(given) == 1 else "set"
        raise run_cli.UsageError(f"{'/'.join(given)} {verb} the motion tracker; {title(scenario)} is swept without one: {reason}")
    unique = list({condition_key(c): c for c in conditions}.values())
    target = scenario.name if scenario.name in SCENARIOS else plan.options["script"]
    alone = Path(target).name
    return SweepPlan(target, scenario, tuple((label(c, unique, alone), c) for c in unique), tuple(args.seeds))


def label(condition: dict[str, Any], conditions: Sequence[dict[str, Any]], alone: str) -> str:
    """A condition's short name: the options in which the sweep's conditions differ ("hands=one sensor=camera"),
    or `alone` if they do not differ."""
    varying = [k for k in condition if any(c.get(k) != condition[k] for c in conditions)]
    return " ".join(f"{k}={condition[k]}" for k in varying) or alone


# --- one run ----------------------------------------------------------------------------


def run_one(target: str, options: dict[str, Any]) -> dict[str, Any]:
    """Run the scenario `target` names (as `scenario_for` reads it) with `options` ("seed" and its own), quietly.

    Returns its result, checked to be strict JSON, with the progress "log" only if it
    failed (where it says why; a successful run's log only makes the file long). A run that
    raises is a failed run: {"success": False, "failure": "<Type>: <first line>", "seed", "wall_time_s"}.
    The same function runs in a worker process of the local pool and as a Ray task.
    """
    started = wallclock.perf_counter()
    try:
        scenario, _ = scenario_for(target)
        result = scenario.run(options, [], None)
        if result.get("success"):
            result.pop("log", None)
        json.dumps(result, allow_nan=False)
        return result
    except Exception as error:  # a run that raises is a failed run, not a failed sweep
        return {"seed": options.get("seed"), "success": False, "failure": one_line(error),
                "wall_time_s": round(wallclock.perf_counter() - started, 3)}


def one_line(error: BaseException) -> str:
    """An exception as one line: its type and the first line of its message."""
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0]}" if text else type(error).__name__


# --- runs.jsonl -------------------------------------------------------------------------


class RunsFile:
    """`runs.jsonl`: one JSON record per finished run ({"condition", "seed", "result"}), appended and
    synced as each run finishes; held locked, so that two sweeps never write one folder at once.

    Opening it reads the records there; a last line cut short (no newline, or not JSON:
    a killed sweep) is cut off the file, so that appending goes on from a clean line.

    Raises:
        SweepError: if another sweep holds the file, or a line before the last is not a record.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self._stream: BinaryIO = open(self.path, "a+b")
        try:
            fcntl.flock(self._stream.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._stream.close()
            raise SweepError(f"{self.path}: another sweep is writing it") from None
        self.records: list[dict[str, Any]] = []
        self._read()

    def _read(self) -> None:
        self._stream.seek(0)
        data = self._stream.read()
        complete, newline, tail = data.rpartition(b"\n")
        for number, line in enumerate(complete.split(b"\n") if newline else [], start=1):
            if line.strip():
                record = _record(line)
                if record is None:
                    raise SweepError(f"{self.path}: line {number} is not a run record (JSON with condition, seed, result)")
                self.records.append(record)
        if tail.strip():  # the line being written when a sweep was killed
            record = _record(tail)
            if record is not None:  # all but its newline
                self.records.append(record)
                self._stream.write(b"\n")
            else:
                self._stream.truncate(len(complete) + len(newline))
            self._stream.flush()
            os.fsync(self._stream.fileno())

    def append(self, record: dict[str, Any]) -> None:
        """Add one run's record as a line, flushed and synced to disk."""
        self._stream.write((json.dumps(record, sort_keys=True, allow_nan=False) + "\n").encode("utf-8"))
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self.records.append(record)

    def close(self) -> None:
        self._stream.close()

    def __enter__(self) -> RunsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _record(line: bytes) -> dict[str, Any] | None:
    """A line's run record, or None if it is not one."""
    try:
        record = json.loads(line)
    except ValueError:
        return None
    fits = (isinstance(record, dict) and isinstance(record.get("condition"), dict)
            and isinstance(record.get("seed"), int) and isinstance(record.get("result"), dict))
    return record if fits else None


# --- where the runs run -----------------------------------------------------------------


@contextmanager
def local_pool(workers: int) -> Iterator[Submit]:
    """A process pool of `workers` spawned processes, each running one run and then replaced
    (MuJoCo and every cache start fresh for every run); yields its `submit`."""
    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), max_tasks_per_child=1)
    try:
        yield pool.submit
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def ray_submit(address: str | None) -> Submit:
    """Run on Ray: connect to the cluster at `address` ("auto": the running one) unless Ray is up
    already; each run becomes a Ray task (one CPU, never retried) of the same function."""
    try:
        import ray
    except ImportError:
        raise run_cli.UsageError("--ray needs Ray: pip install 'tutelage[cluster]'") from None
    if not ray.is_initialized():
        try:
            ray.init(address=address, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as error:
            raise run_cli.UsageError(f"--ray {address}: cannot connect ({one_line(error)})") from None
    remote: dict[Callable, Any] = {}

    def submit(function: Callable, *arguments: Any) -> Future:
        if function not in remote:
            remote[function] = ray.remote(num_cpus=1, max_retries=0)(function)
        return remote[function].remote(*arguments).future()

    return submit


# --- the sweep --------------------------------------------------------------------------


class Progress:
    """One line per finished run: a bar, runs done, the running success rate, elapsed time and ETA."""

    def __init__(self, total: int, done: int, successes: int, echo: Callable[[str], None]) -> None:
        self.total, self.done, self.successes, self.echo = total, done, successes, echo
        self.already = done
        self.started = wallclock.monotonic()

    def finished(self, label: str, seed: int, result: dict[str, Any]) -> None:
        self.done += 1
        self.successes += bool(result.get("success"))
        elapsed = wallclock.monotonic() - self.started
        left = (self.total - self.done) * elapsed / (self.done - self.already)
        filled = round(20 * self.done / self.total)
        verdict = "ok" if result.get("success") else f"FAILED ({result.get('failure') or 'no reason given'})"
        self.echo(
            f"[{'#' * filled}{'.' * (20 - filled)}] {self.done}/{self.total} "
            f"success {self.successes}/{self.done} ({100 * self.successes / self.done:.0f} %) "
            f"elapsed {clock(elapsed)} ETA {clock(left)} | {label} seed {seed}: {verdict}"
        )


def count(number: int, noun: str) -> str:
    """"1 run", "2 runs"."""
    return f"{number} {noun}" + ("" if number == 1 else "s")


def clock(seconds: float) -> str:
    """Seconds as h:mm:ss."""
    whole = round(seconds)
    return f"{whole // 3600}:{whole // 60 % 60:02d}:{whole % 60:02d}"


def execute(
    plan: SweepPlan,
    out: str | os.PathLike,
    submit: Submit,
    run: RunFunction = run_one,
    echo: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Run every (condition, seed) of `plan` not yet in `out/runs.jsonl` through `submit`; record each
    as it finishes; then write `summary.json` and `summary.png`. Returns the summary.

    `run(target, options)` must be a module-level function for a process pool or Ray.

    Raises:
        SweepError: if the runs file is not one or busy, or a worker process died (the
            runs finished so far are kept, and the summary says how many there are).
    """
    out = Path(out)
    labels = {condition_key(c): name for name, c in plan.conditions}
    with RunsFile(out / RUNS_FILE) as runs:
        planned = plan.runs()
        wanted = {(condition_key(c), s) for c, s in planned}
        finished = {(condition_key(r["condition"]), r["seed"]): r for r in runs.records}
        finished = {key: record for key, record in finished.items() if key in wanted}
        todo = [(c, s) for c, s in planned if (condition_key(c), s) not in finished]
        echo(f"sweep {plan.target}: {count(len(plan.conditions), 'condition')} x {count(len(plan.seeds), 'seed')} = "
             f"{count(len(planned), 'run')}; {len(finished)} already in {runs.path}, {len(todo)} to run")
        successes = sum(bool(r["result"].get("success")) for r in finished.values())
        progress = Progress(len(planned), len(finished), successes, echo)
        futures = {submit(run, plan.target, {**condition, "seed": seed}): (condition, seed) for condition, seed in todo}
        broken = None
        for future in as_completed(futures):
            condition, seed = futures[future]
            try:
                result = future.result()
            except BrokenProcessPool as error:
                broken = error
                continue
            except Exception as error:  # the run's worker died under it (Ray), or its result did not come back
                result = {"seed": seed, "success": False, "failure": one_line(error)}
            runs.append({"condition": condition, "seed": seed, "result": result})
            progress.finished(labels[condition_key(condition)], seed, result)
        summary = summarise(plan.target, plan.seeds, plan.conditions, runs.records)
    write_json_atomic(out / SUMMARY_FILE, summary)
    plot_summary(summary, out / PLOT_FILE)
    if broken is not None:
        raise SweepError(f"a worker process died ({one_line(broken)}): {summary['planned_runs'] - summary['runs']} runs "
                         f"not done; the same command again runs them")
    return summary


def sweep_command(args: argparse.Namespace) -> int:
    """`tutelage sweep`: plan, check the output folder, run, summarise; exit status 0 once every run is recorded.

    Raises:
        UsageError: for a bad value, before anything runs.
    """
    plan = plan_sweep(args)
    if args.ray is not None and args.workers is not None:
        raise run_cli.UsageError("--workers sizes the local pool: leave it out with --ray (Ray places the runs)")
    submit = ray_submit(args.ray) if args.ray is not None else None
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise run_cli.UsageError(f"--out {args.out}: is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise run_cli.UsageError(f"--out {args.out}: cannot make the folder ({error.strerror or error})") from None
    run_cli.check_output(str(out / SUMMARY_FILE), "--out")
    try:
        if submit is not None:
            summary = execute(plan, out, submit)
        else:
            workers = min(args.workers or os.cpu_count() or 1, max(1, len(plan.runs())))
            with local_pool(workers) as submit:
                summary = execute(plan, out, submit)
    except SweepError as error:
        print(f"tutelage sweep: error: {error}", file=sys.stderr)
        return 1
    for condition in summary["conditions"]:
        low, high = condition["success_interval_95"]
        errors = condition["horizontal_error_m"]
        error_text = f", horizontal error p50 {errors['p50'] * 100:.2f} cm, p90 {errors['p90'] * 100:.2f} cm, " \
                     f"max {errors['max'] * 100:.2f} cm" if errors else ""
        print(f"{condition['label']}: {condition['successes']}/{condition['runs']} succeeded "
              f"(95 % interval {100 * low:.0f}-{100 * high:.0f} %){error_text}")
    print(f"summary written to {out / SUMMARY_FILE} and {out / PLOT_FILE}")
    return 0
