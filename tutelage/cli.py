"""The `tutelage` command line, above every room.

    tutelage run SCENARIO|FILE.toml ...   headless, judged in the simulator (tutelage.architecture.cli)
    tutelage view ...                     live or replayed in the browser (tutelage.viewer.command)
    tutelage chart NAME                   the session's state chart for task NAME (tutelage.architecture.cli)
    tutelage sweep SCENARIO|FILE.toml ... many seeds and conditions, summarised (tutelage.architecture.sweep)
    tutelage figures RESULT.json DIR      the paper's figures from a saved result (tutelage.architecture.cli)

It sits on top so that the loop (`architecture`) never imports the viewer: a run's
`--record` recorder is made here and handed to the run as an observer. Every bad
value is one line on stderr and exit status 2, before anything runs.
"""

from __future__ import annotations

import argparse
import sys

from tutelage.architecture import cli as run_cli
from tutelage.architecture import sweep
from tutelage.viewer import command as view_command


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (no usage block): `PROG: error: ... (see PROG --help)`."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def parser() -> argparse.ArgumentParser:
    """The whole command line's parser (imports neither viser nor the simulator)."""
    top = OneLineParser(prog="tutelage", description="Interactive imitation learning of object movement skills.")
    commands = top.add_subparsers(dest="command", required=True)
    run_cli.add_run_arguments(commands.add_parser("run", help="run a scenario or play a tutor script, headless"))
    view_command.add_arguments(commands.add_parser("view", help="watch a run live or replayed in the browser"))
    run_cli.add_chart_arguments(commands.add_parser("chart", help="print the session's state chart (states and transitions)"))
    sweep.add_sweep_arguments(commands.add_parser("sweep", help="run a scenario over seeds and conditions; success rates and plots"))
    run_cli.add_figures_arguments(commands.add_parser("figures", help="draw the paper's figures from a saved result"))
    return top


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        if args.command == "view":
            return view_command.main(args)
        if args.command == "chart":
            return run_cli.chart_command(args)
        if args.command == "sweep":
            return sweep.sweep_command(args)
        if args.command == "figures":
            return run_cli.figures_command(args)
        return _run(args)
    except run_cli.UsageError as error:
        print(f"tutelage {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"tutelage {args.command}: interrupted", file=sys.stderr)
        return 130


def _run(args: argparse.Namespace) -> int:
    plan = run_cli.plan_run(args)
    run_cli.check_run_outputs(args)
    recorder = None
    if args.record:
        from tutelage.viewer.recorder import RunRecorder

        recorder = RunRecorder(plan.scenario.name, plan.options)
    status, result = run_cli.run_command(args, plan, [recorder] if recorder is not None else [])
    if recorder is not None:
        recorder.finish(result)
        print(f"run recorded to {recorder.record.save(args.record)}")
    return status


if __name__ == "__main__":
    sys.exit(main())
