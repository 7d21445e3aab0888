"""What `tutelage view SCENARIO` runs live: a scenario of the registry
(`tutelage.architecture.scenario_runs.SCENARIOS`), paced at real time.
"""

from __future__ import annotations

import gc
import threading
import time as wallclock
import traceback
from typing import TYPE_CHECKING, Any

from tutelage.architecture.scenario_runs import Echo, Scenario

if TYPE_CHECKING:
    from tutelage.viewer.recorder import RunRecorder


class StopRun(Exception):
    """Raised inside a live run's session to end it early."""


class LiveRun:
    """Runs a scenario in a background thread at `speed` times real time, recording it.

    The recorder's record is what the viewer shows; once started, the run goes on
    whether or not a browser is connected (`tutelage view` starts it when the first
    one connects). `result` holds the run's result when it has finished, `error` the
    exception that ended it otherwise.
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
        """Start the run in its thread (unless it was stopped before it started)."""
        if not self._stop.is_set():
            self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """End the run at its next control period and wait for its thread (if it was started)."""
        self._stop.set()
        if self.started:
            self._thread.join(timeout)

    @property
    def started(self) -> bool:
        """Whether `start` has been called."""
        return self._thread.ident is not None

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
        except StopRun:  # the viewer stopped the run: not an error, the record keeps what ran
            pass
        except Exception as error:  # reported, and the viewer keeps showing what was recorded
            traceback.print_exc()
            self.error = error.with_traceback(None)  # printed; kept without the run's frames
        finally:
            self.recorder.finish(self.result)  # the last state; the recorder lets go of the session
            # The session's reference cycles, its world's EGL renderers among them, are freed
            # here, in the thread whose EGL context they were made in: freed by the garbage
            # collector in another thread they fail (EGL_BAD_ACCESS) at a random moment.
            gc.collect()
            self._finished.set()
