"""`tutelage view`: run a scenario live, replay a run file, or show a learned skill, in the browser.

    tutelage view SCENARIO [--seed N] [--port P] [--speed X] [--record FILE] [--no-wait] [--plain-lighting] [options]
    tutelage view --replay RUNFILE [--port P]
    tutelage view --skill SOURCE            (also with SCENARIO or --replay)

Building the parser imports neither viser nor the simulator; `main` does.
"""

from __future__ import annotations

import argparse
import faulthandler
import math
import signal
import socket
import time as wallclock

from tutelage.architecture.cli import (
    UsageError,
    add_scenario_options,
    check_output,
    options_given,
    plan_run,
    scenario_help,
    seed_value,
)
from tutelage.architecture.scenario_runs import ALL_SCENARIOS, SCENARIOS
from tutelage.viewer.scenarios import LiveRun

DEFAULT_PORT = 8080
DEFAULT_SPEED = 1.0


def port_value(text: str) -> int:
    """argparse type of a port: 1-65535, or 0 for any free port."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a port number 1-65535 (or 0: any free port), got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port number 1-65535 (or 0: any free port), got {value}")
    return value


def speed_value(text: str) -> float:
    """argparse type of a speed: a finite number > 0 (times real time)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0 (times real time), got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"must be a number > 0 (times real time), got {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The `view` subcommand's arguments."""
    parser.add_argument("scenario", nargs="?", metavar="SCENARIO",
                        help=f"run this live: {' | '.join(sorted(SCENARIOS))} | FILE.toml. {scenario_help()}")
    parser.add_argument("--replay", metavar="RUNFILE", help="replay a run file (tutelage run ... --record FILE)")
    parser.add_argument("--skill", metavar="SOURCE",
                        help="draw a learned skill: a NAME.skill.json file, or synthetic:stacking / synthetic:pouring")
    parser.add_argument("--seed", type=seed_value, default=None,
                        help="seed (>= 0) of the live SCENARIO or of a synthetic skill; default 0")
    parser.add_argument("--port", type=port_value, default=DEFAULT_PORT,
                        help=f"port 1-65535 on 127.0.0.1, or 0 for any free port (the next free one if taken); default {DEFAULT_PORT}")
    parser.add_argument("--speed", type=speed_value, default=None,
                        help=f"live run speed (> 0), times real time; default {DEFAULT_SPEED:g}")
    parser.add_argument("--record", metavar="FILE",
                        help="save the live run as a run file when it ends (the folder must exist)")
    parser.add_argument("--no-wait", action="store_true",
                        help="start the live run at once, not when the first browser tab connects")
    parser.add_argument("--plain-lighting", action="store_true",
                        help="no HDRI environment lighting (much faster in a browser without a GPU)")
    add_scenario_options(parser, live=True)


def check_arguments(args: argparse.Namespace) -> None:
    """Check the `view` arguments before anything loads or serves.

    Raises:
        UsageError: one line naming the option that does not apply or cannot be used.
    """
    if args.scenario is not None and args.replay is not None:
        raise UsageError("give either a SCENARIO or --replay RUNFILE, not both")
    if args.scenario is None and args.replay is None and args.skill is None:
        raise UsageError("give a SCENARIO to run live or --replay RUNFILE (or --skill SOURCE)")
    if args.scenario is None:
        live_only = options_given(args, ["speed", *sorted({n for s in ALL_SCENARIOS for n in s.options})])
        live_only += ["--record"] if args.record is not None else []
        live_only += ["--no-wait"] if args.no_wait else []
        if live_only:
            verb = "applies" if len(live_only) == 1 else "apply"
            raise UsageError(f"{', '.join(live_only)} {verb} to a live SCENARIO only, not to --replay or --skill")
        if args.seed is not None and not (args.skill or "").startswith("synthetic:"):
            raise UsageError("--seed applies to a live SCENARIO or a synthetic: skill only")
    check_output(args.record, "--record")


VISER_PORT_TRIES = 1000
"""How many ports viser tries, up from the one asked, before its server thread gives up (and the viewer would wait forever)."""


def port_to_ask(port: int) -> int:
    """The port to hand viser for `--port port`: `port` itself, unless viser would not reach a free one from it.

    A taken port is replaced by the next free one (viser tries `VISER_PORT_TRIES`);
    past 65535, or after that many, its thread fails and the viewer would hang. So
    the first free port is found here: asked for directly when viser would not get
    there, an error when there is none.

    Raises:
        UsageError: if no port from `port` to 65535 is free on 127.0.0.1.
    """
    if port == 0:
        return 0
    for candidate in range(port, 65536):
        with socket.socket() as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
            try:
                probe.bind(("127.0.0.1", candidate))
            except OSError:
                continue
        return port if candidate - port < VISER_PORT_TRIES else candidate
    raise UsageError(f"--port {port}: no free port from {port} to 65535 on 127.0.0.1")


def main(args: argparse.Namespace) -> int:
    """Serve the viewer until Ctrl-C; returns the exit status.

    Raises:
        UsageError: for bad input, before anything is served.
    """
    check_arguments(args)
    port = port_to_ask(args.port)
    seed = 0 if args.seed is None else args.seed
    plan = None
    if args.scenario is not None:
        args.seed = seed
        plan = plan_run(args, live=True)

    import numpy as np

    from tutelage.viewer.learning import load_skill_source
    from tutelage.viewer.recorder import RunRecorder
    from tutelage.viewer.run_record import RunFileError, RunRecord, load_run

    try:
        skill = load_skill_source(args.skill, seed) if args.skill else None
        record = load_run(args.replay) if args.replay else None
    except (RunFileError, ValueError, OSError) as error:
        raise UsageError(str(error)) from None
    live = None
    if plan is not None:
        recorder = RunRecorder(plan.scenario.name, plan.options)
        record = recorder.record
        live = LiveRun(plan.scenario, plan.options, recorder, speed=args.speed or DEFAULT_SPEED)
    elif record is None:
        record = RunRecord("skill", {"source": args.skill}, rate_hz=1.0)
        record.add_sample(0.0, [], np.zeros((0, 4, 4)), {})
    from tutelage.viewer.app import Viewer

    viewer = Viewer(record, live=live is not None, port=port, skill=skill, environment_map=not args.plain_lighting)
    print(viewer.address_message(), flush=True)
    signal.signal(signal.SIGTERM, _interrupt)  # `kill` stops it like Ctrl-C (saving --record)
    # Ctrl-C stops it even when started by a process that ignores SIGINT (the child inherits
    # SIG_IGN, and Python then installs no KeyboardInterrupt of its own).
    signal.signal(signal.SIGINT, _interrupt)
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # `kill -USR1` prints every thread's stack to stderr
    saved = False
    try:  # a signal from here on stops the viewer cleanly, even one that comes while it says it waits
        if live is not None and args.no_wait:
            live.start()
        elif live is not None:
            print(f"waiting for a browser to open {viewer.url} before the run starts (--no-wait starts it at once)",
                  flush=True)
            viewer.on_first_client(live.start)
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
            if not live.started:
                nothing = f"; nothing recorded to {args.record}" if args.record else ""
                print(f"run not started: no browser connected{nothing}")
            elif not saved and args.record:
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
