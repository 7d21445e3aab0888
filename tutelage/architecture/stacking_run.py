"""The scripted stacking run: the robot puts the red cylinder on the green one.

One-handed, the left hand carries red onto green, which stays on the table (paper
Fig. 8a); bimanually, both are grasped, green is held upright while red is put on it,
then both are set down (Fig. 8b). Success is judged by the simulator after the objects
have settled and no hand holds them.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable, Sequence
from typing import Any

from tutelage.architecture.session import Session
from tutelage.description.robot import builtin_humanoid
from tutelage.scenarios.scene import stacking_scene
from tutelage.scenarios.success import check_stacking
from tutelage.sequencing.primitive import Primitive, Status
from tutelage.sequencing.sequences import stack_bimanual, stack_one_handed

TOP, BOTTOM = "red", "green"


def prepare_scripted_stacking(
    hands: str, seed: int, echo: Callable[[str], None] | None = print
) -> tuple[Session, Primitive]:
    """The session of a scripted stacking run, once the robot has seen both objects, and its sequence."""
    if hands not in ("one", "both"):
        raise ValueError(f"hands must be 'one' or 'both', got {hands!r}")
    scene = stacking_scene(seed)
    session = Session(builtin_humanoid(), scene, echo=echo)
    if not session.run_until(lambda: {TOP, BOTTOM} <= set(session.pom.objects), max_time=2.0):
        raise RuntimeError(f"the robot did not see {TOP!r} and {BOTTOM!r} within 2 s")
    if hands == "one":
        return session, stack_one_handed(TOP, BOTTOM, side="left")
    return session, stack_bimanual(session.pom, TOP, BOTTOM, scene.table.height)


def run_scripted_stacking(
    hands: str,
    seed: int,
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
) -> dict[str, Any]:
    """Run the scripted stacking with `hands` ("one" or "both") on the scene drawn with `seed`.

    `observers` join the session's observers (e.g. a run recorder), called after every control period.

    Returns the machine-readable result: success, the measured errors, seed, sim and wall time.
    """
    started = wallclock.perf_counter()
    session, sequence = prepare_scripted_stacking(hands, seed, echo)
    session.observers.extend(observers)
    scene = session.world.scene
    status = session.run(sequence, max_time=60.0)
    session.settle(1.0)
    outcome = check_stacking(session.world, TOP, BOTTOM)
    wall = wallclock.perf_counter() - started
    result = {
        "scenario": "stacking",
        "mode": "scripted",
        "hands": hands,
        "seed": seed,
        "success": bool(outcome.success and status is Status.DONE),
        "sequence_status": status.value,
        "failure": sequence.failure,
        "measured": outcome.as_dict(),
        "sim_time_s": round(session.world.time, 4),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(session.world.time / wall, 2),
        "placements": {n: [p.x, p.y, p.yaw] for n, p in scene.placements.items()},
        "log": session.ctx.log,
    }
    return result
