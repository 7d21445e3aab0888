"""`tutelage run`: run a scenario headless to its end and judge it.

    tutelage run SCENARIO [--seed N] [--result FILE] [--record FILE] [--quiet] [scenario options]

Scenarios and their options come from `tutelage.architecture.scenario_runs.SCENARIOS`.
The command line as a whole (`run` and `view`) is `tutelage.cli`, above this room and
the viewer; it hands this command its observers (a run recorder, for `--record`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from tutelage.architecture.scenario_runs import SCENARIOS, Observer


def add_run_arguments(run: argparse.ArgumentParser) -> None:
    """The `run` subcommand's arguments."""
    run.add_argument("scenario", choices=sorted(SCENARIOS), help="; ".join(f"{s.name}: {s.help}" for s in SCENARIOS.values()))
    run.add_argument("--scripted", action="store_true",
                     help="run the scripted (not learned) sequence; the only kind so far, so also the default")
    run.add_argument("--seed", type=int, default=0, help="seed of the scene's random placements and of the tutor")
    run.add_argument("--result", metavar="FILE", help="write the JSON result here")
    run.add_argument("--record", metavar="FILE", help="record the run for `tutelage view --replay FILE`")
    run.add_argument("--quiet", action="store_true", help="print only the final summary")
    options = {name: option for scenario in SCENARIOS.values() for name, option in scenario.options.items()}
    for name, option in options.items():
        run.add_argument(f"--{name}", choices=option.choices, default=option.default, help=option.help)


def scenario_options(args: argparse.Namespace) -> dict:
    """The options of the asked scenario: "seed" and its own `--NAME` values."""
    scenario = SCENARIOS[args.scenario]
    return {"seed": args.seed, **{name: getattr(args, name) for name in scenario.options}}


def run_command(args: argparse.Namespace, observers: Sequence[Observer] = ()) -> tuple[int, dict]:
    """Run the scenario with `observers` on its session; returns (exit status, result)."""
    from tutelage.files import write_json_atomic

    scenario = SCENARIOS[args.scenario]
    result = scenario.run(scenario_options(args), list(observers), None if args.quiet else print)
    print(scenario.summary(result))
    if args.result:
        print(f"result written to {write_json_atomic(args.result, result)}")
    return (0 if result["success"] else 1), result
