"""`tutelage view`: run a scenario live, replay a run file, or show a learned skill, in the browser.

    tutelage view SCENARIO [--seed N] [--port P] [--speed X] [--record FILE] [--plain-lighting] [options]
    tutelage view --replay RUNFILE [--port P]
    tutelage view --skill SOURCE            (also with SCENARIO or --replay)

Building the parser imports neither viser nor the simulator; `main` does.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time as wallclock

from tutelage.architecture.scenario_runs import SCENARIOS
from tutelage.viewer.scenarios import LiveRun


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The `view` subcommand's arguments."""
    parser.add_argument("scenario", nargs="?", choices=sorted(SCENARIOS), help="run this scenario live")
    parser.add_argument("--replay", metavar="RUNFILE", help="replay a run file (tutelage run ... --record FILE)")
    parser.add_argument("--skill", metavar="SOURCE",
                        help="draw a learned skill: a NAME.skill.json file, or synthetic:stacking / synthetic:pouring")
    parser.add_argument("--seed", type=int, default=0, help="seed of the scenario (and of a synthetic skill)")
    parser.add_argument("--port", type=int, default=8080, help="port on 127.0.0.1 (the next free one if taken)")
    parser.add_argument("--speed", type=float, default=1.0, help="live run speed, times real time")
    parser.add_argument("--record", metavar="FILE", help="save the live run as a run file when it ends")
    parser.add_argument("--plain-lighting", action="store_true",
                        help="no HDRI environment lighting (much faster in a browser without a GPU)")
    options = {name: option for scenario in SCENARIOS.values() for name, option in scenario.options.items()}
    for name, option in options.items():
        choices = option.live_choices or option.choices
        default = choices[0] if option.live_choices else option.default
        parser.add_argument(f"--{name}", choices=choices, default=default, help=option.help)


def main(args: argparse.Namespace) -> int:
    """Serve the viewer until Ctrl-C; returns the exit status (2 for bad input)."""
    import numpy as np

    from tutelage.viewer.run_record import RunFileError, RunRecord, load_run
    from tutelage.viewer.learning import load_skill_source
    from tutelage.viewer.recorder import RunRecorder

    if args.scenario is not None and args.replay is not None:
        print("error: give either a SCENARIO or --replay RUNFILE, not both", file=sys.stderr)
        return 2
    if args.scenario is None and args.replay is None and args.skill is None:
        print("error: give a SCENARIO to run live or --replay RUNFILE (or --skill SOURCE)", file=sys.stderr)
        return 2
    try:
        skill = load_skill_source(args.skill, args.seed) if args.skill else None
        record = load_run(args.replay) if args.replay else None
    except (RunFileError, ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    live = None
    if args.scenario is not None:
        scenario = SCENARIOS[args.scenario]
        options = {"seed": args.seed, **{name: getattr(args, name) for name in scenario.options}}
        recorder = RunRecorder(scenario.name, options)
        record = recorder.record
        live = LiveRun(scenario, options, recorder, speed=args.speed)
    elif record is None:
        record = RunRecord("skill", {"source": args.skill}, rate_hz=1.0)
        record.add_sample(0.0, [], np.zeros((0, 4, 4)), {})
    from tutelage.viewer.app import Viewer

    viewer = Viewer(record, live=live is not None, port=args.port, skill=skill, environment_map=not args.plain_lighting)
    print(viewer.address_message(), flush=True)
    signal.signal(signal.SIGTERM, _interrupt)  # `kill` stops it like Ctrl-C (saving --record)
    if live is not None:
        live.start()
    saved = False
    try:
        while True:
            wallclock.sleep(0.2)
            if live is not None and live.done and not saved:
                _report(live, args.record)
                saved = True
    except KeyboardInterrupt:  # Ctrl-C (or SIGTERM, see _interrupt) is how serving ends
        pass
    finally:
        if live is not None:
            live.stop()
            if not saved and args.record:
                print(f"run (unfinished) recorded to {record.save(args.record)}")
        viewer.stop()
    return 0


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _report(live: LiveRun, record_path: str | None) -> None:
    if live.result is not None:
        verdict = "SUCCESS" if live.result.get("success") else "FAILURE"
        print(f"run finished: {verdict} ({live.scenario.name}, {live.options}); the viewer keeps serving", flush=True)
    else:
        print(f"run ended early: {live.error!r}", flush=True)
    if record_path:
        print(f"run recorded to {live.recorder.record.save(record_path)}", flush=True)
