"""The `tutelage` command line."""

from __future__ import annotations

import argparse
import sys


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tutelage", description="Interactive imitation learning of object movement skills.")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a scenario headless")
    run.add_argument("scenario", choices=["stacking"], help="which scenario")
    run.add_argument("--scripted", action="store_true", help="run the scripted (not learned) sequence")
    run.add_argument("--hands", choices=["one", "both"], default="one", help="one-handed or bimanual")
    run.add_argument("--seed", type=int, default=0, help="seed of the scene's random placements")
    run.add_argument("--result", metavar="FILE", help="write the JSON result here")
    run.add_argument("--quiet", action="store_true", help="print only the final summary")
    run.add_argument("--record", metavar="FILE", help="record the run for `tutelage view --replay FILE`")
    from tutelage.architecture.viewer import command as view_command

    view_command.add_arguments(commands.add_parser("view", help="watch a run live or replayed in the browser"))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "view":
        from tutelage.architecture.viewer import command as view_command

        return view_command.main(args)
    from tutelage.architecture.results import write_json_atomic
    from tutelage.architecture.stacking_run import run_scripted_stacking

    recorder = None
    if args.record:
        from tutelage.architecture.viewer.recorder import RunRecorder

        recorder = RunRecorder("stacking", {"hands": args.hands, "seed": args.seed})
    observers = [recorder] if recorder is not None else []
    result = run_scripted_stacking(args.hands, args.seed, echo=None if args.quiet else print, observers=observers)
    measured = result["measured"]
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    print(
        f"{verdict}: stacking ({result['mode']}, {args.hands} hand{'s' if args.hands == 'both' else ''}, seed {args.seed}): "
        f"horizontal error {measured['horizontal_error'] * 100:.2f} cm, tilt {measured['tilt_deg']:.1f} deg, "
        f"gap {measured['vertical_gap'] * 1000:.1f} mm, sim {result['sim_time_s']:.1f} s in {result['wall_time_s']:.1f} s wall"
        + (f" ({result['failure']})" if result["failure"] else "")
    )
    if args.result:
        print(f"result written to {write_json_atomic(args.result, result)}")
    if recorder is not None:
        recorder.finish(result)
        print(f"run recorded to {recorder.record.save(args.record)}")
    return 0 if result["success"] else 1


if __name__ == "__main__":
    sys.exit(main())
