"""The `tutelage` command line.

    tutelage run SCENARIO [--seed N] [--result FILE] [--record FILE] [--quiet] [scenario options]
    tutelage view ...    (see tutelage.architecture.viewer.command)

Scenarios and their options come from `tutelage.architecture.scenario_runs.SCENARIOS`.
"""

from __future__ import annotations

import argparse
import sys

from tutelage.architecture.scenario_runs import SCENARIOS


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tutelage", description="Interactive imitation learning of object movement skills.")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a scenario headless")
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
    from tutelage.architecture.viewer import command as view_command

    view_command.add_arguments(commands.add_parser("view", help="watch a run live or replayed in the browser"))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "view":
        from tutelage.architecture.viewer import command as view_command

        return view_command.main(args)
    from tutelage.architecture.results import write_json_atomic

    scenario = SCENARIOS[args.scenario]
    options = {"seed": args.seed, **{name: getattr(args, name) for name in scenario.options}}
    recorder = None
    if args.record:
        from tutelage.architecture.viewer.recorder import RunRecorder

        recorder = RunRecorder(scenario.name, options)
    result = scenario.run(options, [recorder] if recorder is not None else [], None if args.quiet else print)
    print(scenario.summary(result))
    if args.result:
        print(f"result written to {write_json_atomic(args.result, result)}")
    if recorder is not None:
        recorder.finish(result)
        print(f"run recorded to {recorder.record.save(args.record)}")
    return 0 if result["success"] else 1


if __name__ == "__main__":
    sys.exit(main())
