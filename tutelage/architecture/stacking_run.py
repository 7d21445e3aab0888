"""The scripted stacking run: the robot puts the red cylinder on the green one.

One-handed, the left hand carries red onto green, which stays on the table (paper
Fig. 8a); bimanually, both are grasped, green is held upright while red is put on it,
then both are set down (Fig. 8b). Success is judged by the simulator after the objects
have settled and no hand holds them.

With the tutor standing across the table (`tutor="posture"`), the robot first looks at
the tutor and waits for an instruction: the tutor raises the left hand for the
one-handed stacking or both hands for the bimanual one, and the robot chooses its
sequence from the posture it recognises (paper Sect. 5.1), not from `hands`.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable, Sequence
from typing import Any

from tutelage.architecture.session import Session
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import stacking_scene
from tutelage.scenarios.success import check_stacking
from tutelage.sequencing.primitive import Primitive, Status
from tutelage.sequencing.sequences import stack_bimanual, stack_one_handed

TOP, BOTTOM = "red", "green"
TUTOR_MODES = ("none", "posture")
INSTRUCTIONS = {"one": "left", "both": "both"}
"""The hand the tutor raises to ask for the one-handed or the bimanual stacking."""
SEQUENCES = {"left_hand_raised": "one", "both_hands_raised": "both"}
"""The stacking the robot chooses for each recognised posture."""
STACKINGS = {"one": "one-handed", "both": "bimanual"}


def instruction_script(hands: str) -> list[g.Gesture]:
    """What the tutor does to ask for the stacking with `hands`: raise, hold, lower."""
    return [g.Wait(1.0), g.RaiseHand(INSTRUCTIONS[hands]), g.Wait(0.8), g.LowerHands()]


def prepare_scripted_stacking(
    hands: str,
    seed: int,
    echo: Callable[[str], None] | None = print,
    tutor: str = "none",
    observers: Sequence[Callable[[Session], None]] = (),
) -> tuple[Session, Primitive, dict[str, Any] | None]:
    """The session of a scripted stacking run, once the robot has seen both objects, and its sequence.

    With `tutor="posture"` the robot has also waited for the tutor's instruction; the
    third value is then that instruction (the recognised posture and its time [s]).
    `observers` watch the session from its first control period on.
    """
    if hands not in INSTRUCTIONS:
        raise ValueError(f"hands must be 'one' or 'both', got {hands!r}")
    if tutor not in TUTOR_MODES:
        raise ValueError(f"tutor must be one of {TUTOR_MODES}, got {tutor!r}")
    scene = stacking_scene(seed)
    instructed = tutor == "posture"
    session = Session(
        builtin_humanoid(),
        scene,
        echo=echo,
        tutor=builtin_tutor() if instructed else None,
        gestures=instruction_script(hands) if instructed else None,
        seed=seed,
    )
    session.observers.extend(observers)
    if not session.run_until(lambda: {TOP, BOTTOM} <= set(session.pom.objects), max_time=2.0):
        raise RuntimeError(f"the robot did not see {TOP!r} and {BOTTOM!r} within 2 s")
    instruction = None
    if instructed:
        instruction = wait_for_instruction(session)
        hands = SEQUENCES[instruction["posture"]]
    if hands == "one":
        return session, stack_one_handed(TOP, BOTTOM, side="left"), instruction
    return session, stack_bimanual(session.pom, TOP, BOTTOM, scene.table.height), instruction


def wait_for_instruction(session: Session, max_time: float = 10.0) -> dict[str, Any]:
    """Look at the tutor until a posture that names a stacking is recognised; returns it and its time [s]."""
    session.follow_attention()
    session.attention.waiting_for_tutor = True

    def instruction() -> tuple[float, str] | None:
        return next(((t, p) for t, p in session.postures if p in SEQUENCES), None)

    if not session.run_until(lambda: instruction() is not None, max_time=max_time):
        raise RuntimeError(f"the tutor gave no instruction within {max_time:.0f} s (postures seen: {session.postures})")
    session.attention.waiting_for_tutor = False
    time, posture = instruction()
    session.ctx.log.append(f"[{time:6.2f} s] the tutor asks: {posture.replace('_', ' ')} -> the {STACKINGS[SEQUENCES[posture]]} stacking")
    return {"posture": posture, "t": round(time, 3)}


def run_scripted_stacking(
    hands: str,
    seed: int,
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    tutor: str = "none",
) -> dict[str, Any]:
    """Run the scripted stacking with `hands` ("one" or "both") on the scene drawn with `seed`.

    `observers` join the session's observers (e.g. a run recorder), called after every control period.
    `tutor`: "none", or "posture" for a tutor who asks for the stacking with `hands` by raising
    the left or both hands (the robot then stacks as it understood the tutor).

    Returns the machine-readable result: success, the measured errors, seed, sim and wall time.
    """
    started = wallclock.perf_counter()
    session, sequence, instruction = prepare_scripted_stacking(hands, seed, echo, tutor, observers)
    if instruction is not None:
        hands = SEQUENCES[instruction["posture"]]
    scene = session.world.scene
    status = session.run(sequence, max_time=60.0)
    session.settle(1.0)
    outcome = check_stacking(session.world, TOP, BOTTOM)
    wall = wallclock.perf_counter() - started
    result = {
        "scenario": "stacking",
        "mode": "scripted",
        "hands": hands,
        "tutor": tutor,
        "instruction": instruction,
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
