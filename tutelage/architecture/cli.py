"""`tutelage run`: run a scenario, or play a tutor script, headless to its end and judge it.

    tutelage run SCENARIO [--seed N] [--result FILE] [--record FILE] [--figures DIR] [--no-optimise] [--obstacle]
                 [--quiet] [scenario options]
    tutelage run FILE.toml [--sensor tracker|camera] [--seed N] [--result FILE] [--record FILE] [--quiet]
    tutelage chart NAME   print the session chart of task NAME's shipped sequences

Scenarios and their options come from `tutelage.architecture.scenario_runs`. Every
value is checked before anything runs (`plan_run`, `check_output`): a bad one raises
`UsageError`, one line naming the option. The command line as a whole (`run` and
`view`) is `tutelage.cli`, above this room and the viewer; it hands this command its
observers (a run recorder, for `--record`) and prints the errors.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tutelage.architecture.scenario_runs import ALL_SCENARIOS, SCENARIOS, Observer, Option, Scenario, scenario_for, title


class UsageError(ValueError):
    """A command-line value that cannot be used: one line naming the option and what is accepted."""


def seed_value(text: str) -> int:
    """argparse type of a seed: a whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {value}")
    return value


def scenario_help() -> str:
    """The help of the SCENARIO argument: every scenario and a tutor script."""
    return "; ".join(f"{title(s)}: {s.help}" for s in ALL_SCENARIOS)


def add_run_arguments(run: argparse.ArgumentParser) -> None:
    """The `run` subcommand's arguments."""
    run.add_argument("scenario", metavar="SCENARIO", help=f"{' | '.join(sorted(SCENARIOS))} | FILE.toml. {scenario_help()}")
    run.add_argument("--scripted", action="store_true",
                     help="stacking: run the pre-programmed sequence on red and green instead of the interactive session")
    run.add_argument("--seed", type=seed_value, default=0, help="seed (>= 0) of the scene's random placements and of the tutor")
    run.add_argument("--result", metavar="FILE", help="write the JSON result here (the folder must exist)")
    run.add_argument("--record", metavar="FILE", help="record the run for `tutelage view --replay FILE` (the folder must exist)")
    run.add_argument("--quiet", action="store_true", help="print only the final summary")
    run.add_argument("--figures", metavar="DIR",
                     help="stacking, pouring: draw the pool scores, the demonstrations and the optimisation "
                          "(paper Fig. 11-15) as PNGs into DIR (created if missing)")
    run.add_argument("--obstacle", action="store_true",
                     help="learned stacking: after the lesson the world sets a tall box down in the learned path "
                          "(paper Sect. 5.2); the result measures how near the robot came to it")
    run.add_argument("--no-optimise", dest="no_optimise", action="store_true",
                     help="stacking, pouring: track the GMR as it is, without optimising (= --movement tracked)")
    add_scenario_options(run, live=False)


def add_chart_arguments(chart: argparse.ArgumentParser) -> None:
    """The `chart` subcommand's arguments."""
    chart.add_argument("task", metavar="NAME", help="a task with shipped sequences (e.g. stacking)")


def add_figures_arguments(figures: argparse.ArgumentParser) -> None:
    """`tutelage figures RESULT DIR`."""
    figures.add_argument("result", metavar="RESULT", help="a learned stacking or pouring run's result JSON (--result, "
                                                         "or a line of a sweep's runs.jsonl)")
    figures.add_argument("folder", metavar="DIR", help="where the PNGs go (created if missing)")


def figures_command(args: argparse.Namespace) -> int:
    """Draw the paper's figures from a saved result (see `learning_figures`)."""
    from tutelage.architecture.learning_figures import write_figures

    try:
        result = json.loads(Path(args.result).read_text())
    except (OSError, ValueError) as error:
        raise UsageError(f"{args.result}: cannot read a result from it ({error})") from None
    result = result.get("result", result)  # a sweep's runs.jsonl line holds the result under "result"
    try:
        paths = write_figures(result, args.folder)
    except (KeyError, TypeError) as error:
        raise UsageError(f"{args.result}: not a learned session's result (no {error})") from None
    except ValueError as error:
        raise UsageError(f"{args.result}: {error}") from None
    print("figures written: " + ", ".join(str(p) for p in paths))
    return 0


def chart_command(args: argparse.Namespace) -> int:
    """Print the session chart of task `args.task`'s shipped sequences: states and transitions, indented.

    Raises:
        UsageError: for a task with no shipped sequences (naming the shipped ones), or
            a shipped sequence file that cannot be read.
    """
    from tutelage.memory.procedural import ProceduralMemory, SequenceFileError
    from tutelage.sequencing.chart import describe_chart, session_chart_class

    try:
        memory = ProceduralMemory.shipped(args.task)
    except SequenceFileError as error:
        raise UsageError(str(error)) from None
    print(describe_chart(session_chart_class(memory)))
    return 0


def add_scenario_options(
    parser: argparse.ArgumentParser, live: bool, listed: Callable[[str], tuple[str, ...]] | None = None
) -> None:
    """Every scenario's `--NAME` options, for `tutelage run` or (`live`) `tutelage view`.

    They default to None, so that `scenario_options` tells a given option from an
    absent one; the help lists only the values accepted, and which scenario takes which.
    With `listed` (for `tutelage sweep`), an option takes a list of values, parsed by
    `listed` and each checked later by `scenario_options`.
    """
    users: dict[str, list[tuple[Scenario, Option]]] = {}
    for scenario in ALL_SCENARIOS:
        for name, option in scenario.options.items():
            users.setdefault(name, []).append((scenario, option))
    for name, takers in users.items():
        values = list(dict.fromkeys(v for _, option in takers for v in option.accepted(live)))
        meaning = {v: m for _, option in takers for v, m in option.choices.items()}
        where = "; ".join(
            f"{title(s)}: {'|'.join(option.accepted(live))}, default {option.default_for(live)}" for s, option in takers
        )
        described = ", ".join(f"{v} = {meaning[v]}" for v in values)
        if listed is None:
            parser.add_argument(f"--{name}", dest=name, choices=values, default=None,
                                help=f"{takers[0][1].help}: {described} ({where})")
        else:
            parser.add_argument(f"--{name}", dest=name, type=listed, default=None, metavar="A,B,...",
                                help=f"{takers[0][1].help}, one or more (comma-separated) of: {described} ({where})")


def scenario_options(args: argparse.Namespace, scenario: Scenario, live: bool) -> dict[str, Any]:
    """The values of `scenario`'s own options (defaults where not given).

    Raises:
        UsageError: for an option given that `scenario` does not take (naming the
            scenarios that do), or a value it does not accept.
    """
    for name in sorted({n for s in ALL_SCENARIOS for n in s.options} - set(scenario.options)):
        if getattr(args, name, None) is not None:
            takers = [title(s) for s in ALL_SCENARIOS if name in s.options]
            raise UsageError(f"--{name} applies to {' and '.join(takers)} only, not to {title(scenario)}")
    values = {}
    for name, option in scenario.options.items():
        value = getattr(args, name)
        if value is not None and value not in option.accepted(live):
            raise UsageError(f"--{name} {value}: {title(scenario)} takes {' or '.join(option.accepted(live))}")
        values[name] = option.default_for(live) if value is None else value
    return values


@dataclass(frozen=True)
class Plan:
    """A checked run: the scenario and its options ("seed" and its own), ready for `Scenario.run`."""

    scenario: Scenario
    options: dict[str, Any]


def plan_run(args: argparse.Namespace, live: bool = False) -> Plan:
    """Resolve and check the scenario `args.scenario` names with its options, before anything runs.

    Raises:
        UsageError: for an unknown scenario, an option that does not apply, or a tutor
            script that cannot be read or run (naming the file, step and field).
    """
    try:
        scenario, fixed = scenario_for(args.scenario)
    except ValueError as error:
        raise UsageError(str(error)) from None
    options = {"seed": args.seed, **fixed, **scenario_options(args, scenario, live)}
    if getattr(args, "scripted", False):
        if scenario.name != "stacking":
            raise UsageError(f"--scripted applies to stacking only, not to {title(scenario)}")
        options["scripted"] = True
    if getattr(args, "no_optimise", False):
        if "movement" not in scenario.options:
            raise UsageError(f"--no-optimise applies to stacking and pouring only, not to {title(scenario)}")
        if args.movement == "optimised":
            raise UsageError("--no-optimise and --movement optimised contradict each other")
        options["movement"] = "tracked"
    if getattr(args, "obstacle", False):
        if scenario.name != "stacking" or options.get("scripted"):
            raise UsageError(f"--obstacle applies to the learned stacking only, not to {title(scenario)}"
                             + (" --scripted" if options.get("scripted") else ""))
        options["obstacle"] = True
    if getattr(args, "figures", None) and ("movement" not in scenario.options or options.get("scripted")):
        raise UsageError(f"--figures applies to the learned stacking and pouring only, not to {title(scenario)}"
                         + (" --scripted" if options.get("scripted") else ""))
    if scenario.check is not None:
        try:
            scenario.check(options)
        except ValueError as error:
            raise UsageError(str(error)) from None
    return Plan(scenario, options)


def check_output(path: str | None, option: str) -> None:
    """Check, before a run, that the file `path` given to `option` can be written.

    Its folder must exist and take a new file (tried with a temporary file, removed
    at once); the path must not be a folder.

    Raises:
        UsageError: naming the option, the path and what is wrong.
    """
    if path is None:
        return
    target = Path(path)
    folder = target.parent
    if target.is_dir():
        raise UsageError(f"{option} {path}: is a folder; give a file name")
    if not folder.exists():
        blocked = next((p for p in [folder, *folder.parents] if p.exists()), None)
        if blocked is not None and not blocked.is_dir():
            raise UsageError(f"{option} {path}: {blocked} is a file, not a folder")
        raise UsageError(f"{option} {path}: the folder {folder} does not exist")
    if not folder.is_dir():
        raise UsageError(f"{option} {path}: {folder} is a file, not a folder")
    try:
        descriptor, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=folder)
    except OSError as error:
        raise UsageError(f"{option} {path}: cannot write in the folder {folder} ({error.strerror or error})") from None
    os.close(descriptor)
    os.unlink(probe)


def check_run_outputs(args: argparse.Namespace) -> None:
    """`--result` and `--record` can be written (see `check_output`), and `--figures` made a folder."""
    check_output(args.result, "--result")
    check_output(args.record, "--record")
    if getattr(args, "figures", None):
        folder = Path(args.figures)
        blocked = next((p for p in [folder, *folder.parents] if p.exists()), None)
        if blocked is not None and not blocked.is_dir():
            raise UsageError(f"--figures {args.figures}: {blocked} is a file, not a folder")
        if folder.is_dir():
            check_output(str(folder / "pool_scores.png"), "--figures")


def run_command(args: argparse.Namespace, plan: Plan, observers: Sequence[Observer] = ()) -> tuple[int, dict]:
    """Run the planned scenario with `observers` on its session; returns (exit status, result)."""
    from tutelage.files import write_json_atomic

    scenario = plan.scenario
    result = scenario.run(plan.options, list(observers), None if args.quiet else print)
    print(scenario.summary(result))
    if args.result:
        print(f"result written to {write_json_atomic(args.result, result)}")
    if getattr(args, "figures", None):
        from tutelage.architecture.learning_figures import write_figures

        try:
            print("figures written: " + ", ".join(str(p) for p in write_figures(result, args.figures)))
        except ValueError as error:
            print(f"no figures: {error}")
    return (0 if result["success"] else 1), result


def options_given(args: argparse.Namespace, names: Iterable[str]) -> list[str]:
    """The `--NAME` options among `names` that `args` holds a value for."""
    return [f"--{n}" for n in names if getattr(args, n, None) is not None]
