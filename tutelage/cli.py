"""The `tutelage` command line, above every room.

    tutelage run SCENARIO ...   headless, judged in the simulator (tutelage.architecture.cli)
    tutelage view ...           live or replayed in the browser (tutelage.viewer.command)

It sits on top so that the loop (`architecture`) never imports the viewer: a run's
`--record` recorder is made here and handed to the run as an observer.
"""

from __future__ import annotations

import argparse
import sys

from tutelage.architecture import cli as run_cli
from tutelage.viewer import command as view_command


def parser() -> argparse.ArgumentParser:
    """The whole command line's parser (imports neither viser nor the simulator)."""
    top = argparse.ArgumentParser(prog="tutelage", description="Interactive imitation learning of object movement skills.")
    commands = top.add_subparsers(dest="command", required=True)
    run_cli.add_run_arguments(commands.add_parser("run", help="run a scenario headless"))
    view_command.add_arguments(commands.add_parser("view", help="watch a run live or replayed in the browser"))
    return top


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.command == "view":
        return view_command.main(args)
    recorder = None
    if args.record:
        from tutelage.viewer.recorder import RunRecorder

        recorder = RunRecorder(args.scenario, run_cli.scenario_options(args))
    status, result = run_cli.run_command(args, [recorder] if recorder is not None else [])
    if recorder is not None:
        recorder.finish(result)
        print(f"run recorded to {recorder.record.save(args.record)}")
    return status


if __name__ == "__main__":
    sys.exit(main())
