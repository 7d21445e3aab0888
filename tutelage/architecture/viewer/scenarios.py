"""What `tutelage view SCENARIO` runs live: the scenario registry and the paced live run.

To add a scenario, add one `Scenario` to `SCENARIOS`: its command-line options
(beyond `--seed`) and a runner that runs it to the end with the given observers on
its session and returns its result (a JSON-ready dict with "success").
"""

from __future__ import annotations

import threading
import time as wallclock
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from tutelage.architecture.viewer.recorder import RunRecorder

Observer = Callable[[Any], None]
Echo = Callable[[str], None] | None


@dataclass(frozen=True)
class Option:
    """A scenario's command-line option `--NAME`: its choices and default."""

    choices: tuple[str, ...]
    default: str
    help: str


@dataclass(frozen=True)
class Scenario:
    """A scenario the viewer can run live.

    run(options, observers, echo): run it to the end, `options` holding "seed" and
    every option below, with `observers` called on its session after every control
    period and progress lines passed to `echo`; returns the run's result.
    """

    name: str
    help: str
    run: Callable[[dict[str, Any], Sequence[Observer], Echo], dict[str, Any]]
    options: dict[str, Option] = field(default_factory=dict)


def _run_stacking(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    from tutelage.architecture.stacking_run import run_scripted_stacking

    return run_scripted_stacking(options["hands"], options["seed"], echo=echo, observers=observers)


def _run_attention(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    from tutelage.architecture.attention_run import attention_checks, attention_script, run_attention

    seed = options["seed"]
    record = run_attention(attention_script(seed), options["sensor"], seed, echo=echo, observers=list(observers))
    checks = attention_checks(record)
    return {**record, "checks": checks, "success": all(checks.values())}


SCENARIOS: dict[str, Scenario] = {
    "stacking": Scenario(
        "stacking",
        "the scripted stacking: red onto green (paper Fig. 8)",
        _run_stacking,
        {"hands": Option(("one", "both"), "one", "one-handed or bimanual (stacking)")},
    ),
    "attention": Scenario(
        "attention",
        "the tutor taps, shakes, hides, shows, points and raises hands; the robot attends",
        _run_attention,
        {"sensor": Option(("tracker", "camera"), "tracker", "how the robot sees (attention)")},
    ),
}


class StopRun(Exception):
    """Raised inside a live run's session to end it early."""


class LiveRun:
    """Runs a scenario in a background thread at `speed` times real time, recording it.

    The recorder's record is what the viewer shows; the run goes on whether or not a
    browser is connected. `result` holds the run's result when it has finished,
    `error` the exception that ended it otherwise.
    """

    def __init__(self, scenario: Scenario, options: dict[str, Any], recorder: RunRecorder, speed: float = 1.0,
                 echo: Echo = print) -> None:
        if speed <= 0:
            raise ValueError(f"speed must be positive, got {speed}")
        self.scenario, self.options, self.recorder, self.speed, self.echo = scenario, options, recorder, speed, echo
        self.result: dict[str, Any] | None = None
        self.error: BaseException | None = None
        self._stop = threading.Event()
        self._finished = threading.Event()
        self._started: float | None = None
        self._thread = threading.Thread(target=self._main, name=f"live {scenario.name}", daemon=True)

    def start(self) -> None:
        """Start the run in its thread."""
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """End the run at its next control period and wait for its thread."""
        self._stop.set()
        self._thread.join(timeout)

    @property
    def done(self) -> bool:
        """Whether the run has ended (finished, stopped or failed)."""
        return self._finished.is_set()

    def _pace(self, session: Any) -> None:
        """Observer: hold the simulated clock at `speed` times the wall clock since the first period."""
        if self._stop.is_set():
            raise StopRun
        now = wallclock.perf_counter()
        if self._started is None:
            self._started = now - session.ctx.time / self.speed
        ahead = self._started + session.ctx.time / self.speed - now
        if ahead > 0 and self._stop.wait(ahead):
            raise StopRun

    def _main(self) -> None:
        try:
            self.result = self.scenario.run(self.options, [self.recorder, self._pace], self.echo)
            self.recorder.finish(self.result)
        except StopRun:
            pass
        except Exception as error:  # reported, and the viewer keeps showing what was recorded
            self.error = error
            traceback.print_exc()
        finally:
            self._finished.set()
