"""What every run of the interactive session does around it: play the lesson to an outcome, time it, report it."""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable, Sequence
from typing import Any

from tutelage.architecture.interactive import InteractiveSession
from tutelage.architecture.session import Session
from tutelage.scenarios.scene import SceneDescription
from tutelage.scenarios.tutor import TutorError


def play(
    interactive: InteractiveSession, max_time: float, observers: Sequence[Callable[[Session], None]] = ()
) -> tuple[str | None, str | None]:
    """Run the session until its chart's outcome or `max_time` [s], let the world settle 1 s, close it.

    Returns (the chart's outcome or None, why the scripted tutor could not go on or None):
    a tutor that cannot play a step ends the run, and the robot is not to blame.
    """
    interactive.session.observers.extend(observers)
    try:
        outcome = interactive.run(max_time)
        interactive.session.settle(1.0)
        return outcome, None
    except TutorError as error:
        return None, f"the tutor could not go on: {error}"
    finally:
        interactive.close()


def run_fields(interactive: InteractiveSession, scene: SceneDescription, started: float) -> dict[str, Any]:
    """The result fields of any session: times, real-time factor, placements, the robot's log."""
    session, wall = interactive.session, wallclock.perf_counter() - started
    return {
        "sim_time_s": round(session.world.time, 4),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(session.world.time / wall, 2),
        "placements": {n: [p.x, p.y, p.yaw] for n, p in scene.placements.items()},
        "log": session.ctx.log,
    }
