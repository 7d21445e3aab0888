"""`tutelage run stacking`: the tutor teaches the stacking, the robot learns it and stacks new objects.

The tutor plays the shipped script `tutelage/scripts/stacking.toml` (five confirmed
demonstrations with objects of different sizes and shapes, one rejected), then shakes
two objects no demonstration used, the one to stack on first, and asks with the left
hand (one-handed) or both hands (bimanual). The robot reproduces with the learned
primitive; success is read from the simulator as in the scripted run.

`objects="candle"` swaps the two new objects for a candle and a candlestick whose cup
sits on an arm beside its stem, so its top is not above its centre: only a space
between the right feature points puts the candle in the cup (paper Sect. 6.1).

`fault` ("slip", "move", "blackout"; `tutelage.scenarios.faults`) has the world inject a
fault while the robot carries the top object; the result's "fault" says when it came,
when and how the robot noticed it (its "incidents": an object dropped, an object
unsure), and whether the stacking still succeeded. A fault that never came fails the run.

`obstacle=True` is Sect. 5.2's example: after the lesson, on a table the lesson never
used there, the world sets a tall box down midway between the two new objects, in the
learned path. The robot sees it through its sensors like any object; the result
measures, in the simulator, how near the robot and what it carries came to the box
while the learned movement ran (`obstacle.min_distance_m`, negative: they hit it).
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from tutelage.architecture.interactive import InteractiveSession
from tutelage.architecture.lesson_run import play, run_fields
from tutelage.architecture.session import Session
from tutelage.description.objects import box, candle, candle_holder
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.memory.procedural import ProceduralMemory
from tutelage.perception.motion_tracker import TrackerSettings
from tutelage.scenarios import gestures as g
from tutelage.scenarios.faults import Fault, make_fault
from tutelage.scenarios.scene import Region, SceneDescription, place
from tutelage.scenarios.success import check_stacking
from tutelage.scenarios.tutor_script import SHIPPED_SCRIPTS, load_script

STACKING_SCRIPT = SHIPPED_SCRIPTS / "stacking.toml"
NEW_OBJECTS = ("cyan", "magenta")
"""The script's two objects no demonstration uses: cyan is put on magenta."""
OBJECT_SETS = ("blocks", "candle")
INSTRUCTIONS = {"one": "left", "both": "both"}
SEQUENCES = {"one": "one_handed", "both": "bimanual"}
MAX_TIME = 400.0
"""[s] of simulated time the whole session may take."""
OBSTACLE = "obstacle"
OBSTACLE_SIZE = (0.05, 0.05, 0.22)
"""[m] the box put in the learned path: taller than the path rises over the table."""
OBSTACLE_PARKED = (0.26, -0.58)
"""[m] where the box waits during the lesson, at the table's corner by the robot, out of every path."""


def with_candle(scene: SceneDescription, seed: int) -> SceneDescription:
    """The scene with a candle and a candle holder where the two new objects stood."""
    regions = {name: Region((p.x, p.x), (p.y, p.y)) for name, p in scene.placements.items() if name not in NEW_OBJECTS}
    top, bottom = (scene.placements[n] for n in NEW_OBJECTS)
    regions["candle"] = Region((top.x, top.x), (top.y, top.y))
    regions["holder"] = Region((bottom.x, bottom.x), (bottom.y, bottom.y))
    objects = [o for n, o in scene.objects.items() if n not in NEW_OBJECTS] + [candle(), candle_holder()]
    placed = place(objects, regions, seed, scene.table, min_gap=0.0)
    return replace(placed, contents=scene.contents)


def with_obstacle(scene: SceneDescription, seed: int) -> SceneDescription:
    """The scene with the obstacle box parked at `OBSTACLE_PARKED`."""
    regions = {name: Region((p.x, p.x), (p.y, p.y)) for name, p in scene.placements.items()}
    regions[OBSTACLE] = Region((OBSTACLE_PARKED[0],) * 2, (OBSTACLE_PARKED[1],) * 2)
    objects = [*scene.objects.values(), box(OBSTACLE, OBSTACLE_SIZE, rgba=(0.45, 0.45, 0.45, 1.0), mass=2.0)]
    return replace(place(objects, regions, seed, scene.table, min_gap=0.0), contents=scene.contents)


def obstacle_between(scene: SceneDescription, top: str, bottom: str) -> g.Gesture:
    """The world sets the obstacle down midway between `top` and `bottom` (where the learned path passes)."""
    a, b = scene.placements[top], scene.placements[bottom]
    return g.SetDown(OBSTACLE, at=(round((a.x + b.x) / 2.0, 3), round((a.y + b.y) / 2.0, 3)))


def instruction(top: str, bottom: str, hands: str) -> list[g.Gesture]:
    """Shake the object to stack on, then the one to move; ask with a raised hand."""
    return [g.Shake(bottom, seconds=3.0), g.Shake(top, seconds=3.0), g.RaiseHand(INSTRUCTIONS[hands]), g.Wait(1.0), g.LowerHands()]


def run_learned_stacking(
    hands: str,
    seed: int,
    objects: str = "blocks",
    task_space: str | None = None,
    sensor: str = "tracker",
    tracker: TrackerSettings = TrackerSettings(),
    script: str | Path = STACKING_SCRIPT,
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    optimise: bool = False,
    obstacle: bool = False,
    fault: str = "none",
) -> dict[str, Any]:
    """The whole interactive stacking session; returns its JSON-ready result.

    `optimise`: the learned movement's attractor vectors are optimised (planned ahead).
    `obstacle`: a box is set down in the learned path after the lesson (`with_obstacle`).
    `fault`: a fault the world injects while the robot carries the top object (see `check_fault`).
    """
    if hands not in INSTRUCTIONS:
        raise ValueError(f"hands must be 'one' or 'both', got {hands!r}")
    if objects not in OBJECT_SETS:
        raise ValueError(f"objects must be one of {OBJECT_SETS}, got {objects!r}")
    check_fault(fault, hands)
    started = wallclock.perf_counter()
    taught = load_script(script, seed)
    scene = with_candle(taught.scene, seed) if objects == "candle" else taught.scene
    top, bottom = ("candle", "holder") if objects == "candle" else NEW_OBJECTS
    steps = list(taught.steps)
    clearance = None
    if obstacle:
        scene = with_obstacle(scene, seed)
        steps.append(obstacle_between(scene, top, bottom))
        clearance = ObstacleClearance(top)
        observers = [*observers, clearance]
    result = run_taught_stacking(
        scene, steps + instruction(top, bottom, hands), seed, asked=(hands, top, bottom),
        task_space=task_space, sensor=sensor, tracker=tracker, echo=echo, observers=observers, started=started,
        optimise=optimise, fault=make_fault(fault, top, bottom, seed),
    )
    if clearance is not None:
        result["obstacle"] = clearance.as_dict()
        if result["success"] and clearance.hit:
            result["success"], result["failure"] = False, (
                f"the robot or {top} hit the obstacle ({clearance.closest * 1000:.0f} mm)")
    return {"scenario": "stacking", "hands": hands, "objects": objects, **result}


def check_fault(fault: str, hands: str) -> None:
    """Raise ValueError (naming the option) for a fault this stacking cannot have.

    The tutor's move needs the one-handed stacking: bimanually the robot holds the
    object the tutor would move.
    """
    make_fault(fault, "top", "bottom", 0)
    if fault == "move" and hands != "one":
        raise ValueError("--fault move needs --hands one: bimanually the robot holds L2 itself, the tutor cannot move it")


def fault_record(fault: Fault, incidents: list[dict[str, Any]], stacked: bool) -> dict[str, Any]:
    """The result's "fault": what the world did and when (`Fault.as_dict`), when the robot noticed
    (its first incident after it, or None: nothing a step needed was touched), what it noticed,
    and whether it recovered (the fault came and the simulator sees the stack)."""
    injected = fault.injected_at
    after = [i for i in incidents if injected is not None and i["t"] >= injected - 1e-9]
    return {
        **fault.as_dict(),
        "noticed_at": after[0]["t"] if after else None,
        "noticed": [f"{i['event']} {i['name']} ({i['role']})" + (f": {i['why']}" if i["why"] else "") for i in after],
        "recovered": injected is not None and stacked,
    }


class ObstacleClearance:
    """An observer: how near the robot and the object it carries come to the obstacle while a learned movement runs."""

    def __init__(self, carried: str) -> None:
        self.carried = carried
        self.closest = float("inf")

    def __call__(self, session: Session) -> None:
        if any(state.endswith("_skill") for state in session.active_states or ()):
            self.closest = min(self.closest, session.world.clearance(OBSTACLE, [self.carried]))

    @property
    def hit(self) -> bool:
        return self.closest <= 0.0

    def as_dict(self) -> dict[str, Any]:
        return {"min_distance_m": None if self.closest == float("inf") else round(self.closest, 4), "hit": self.hit}


def run_taught_stacking(
    scene: SceneDescription,
    gestures: list[g.Gesture],
    seed: int,
    asked: tuple[str, str, str] | None = None,
    task_space: str | None = None,
    sensor: str = "tracker",
    tracker: TrackerSettings = TrackerSettings(),
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    started: float | None = None,
    optimise: bool = False,
    fault: Fault | None = None,
) -> dict[str, Any]:
    """The interactive session with the stacking's sequences on any tutor's `gestures` in `scene`.

    The gestures teach, and end with an instruction (objects made salient, a hand
    raised). `asked` is (hands, top, bottom) when the instruction is known (the shipped
    lesson): success then needs that sequence, on those objects. Without it, the robot
    is judged on what it made of the gestures: the sequence it ran must be done, and
    the simulator must see L1 (as the robot bound it) resting on L2.
    """
    started = wallclock.perf_counter() if started is None else started
    interactive = InteractiveSession(
        builtin_humanoid(), scene, builtin_tutor(), gestures, ProceduralMemory.shipped("stacking"), "stacking",
        task_space=task_space, sensor=sensor, tracker=tracker, seed=seed, echo=echo, optimise=optimise, fault=fault,
    )
    outcome, tutor_failure = play(interactive, MAX_TIME, observers)
    roles = interactive.roles
    if asked is not None:
        hands, top, bottom = asked
        sequences, expected = [SEQUENCES[hands]], {"L1": top, "L2": bottom}
    else:
        sequences, expected = list(SEQUENCES.values()), None
        top, bottom = roles.get("L1"), roles.get("L2")
    measured = check_stacking(interactive.session.world, top, bottom) if top and bottom else None
    done = outcome in [f"{sequence}_done" for sequence in sequences]
    right_objects = expected is None or roles == expected
    if tutor_failure is not None:
        failure = tutor_failure
    elif not done:
        failure = f"the session ended in {outcome}" if outcome else f"no outcome within {MAX_TIME:.0f} s"
    elif not right_objects:
        failure = f"the robot took L1 = {roles.get('L1')}, L2 = {roles.get('L2')}, not {top} onto {bottom}"
    elif not measured.success:
        failure = "the simulator does not see the top resting on the bottom"
    elif fault is not None and fault.injected_at is None:
        failure = f"the {fault.name} fault never came: the world never saw {fault.top} carried"
    else:
        failure = None
    faults = {} if fault is None else {"fault": fault_record(fault, interactive.incidents, measured.success)}
    return {
        "sensor": sensor,
        "task_space_forced": task_space,
        "seed": seed,
        **interactive.summary(),
        "success": failure is None,
        "failure": failure,
        "measured": None if measured is None else measured.as_dict(),
        **faults,
        **run_fields(interactive, scene, started),
    }


def run_script_stacking(
    script: str | Path,
    seed: int,
    sensor: str = "tracker",
    tracker: TrackerSettings = TrackerSettings(),
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
) -> dict[str, Any]:
    """A user's tutor script teaches the stacking and asks for it; the robot learns it and stacks.

    `tutelage run FILE.toml --learn stacking`: the same session as the shipped lesson,
    on the script's scene and steps, which end with the instruction. Success is judged
    on the objects the robot linked (see `run_taught_stacking`).
    """
    started = wallclock.perf_counter()
    taught = load_script(script, seed)
    result = run_taught_stacking(taught.scene, list(taught.steps), seed, sensor=sensor, tracker=tracker, echo=echo,
                                 observers=observers, started=started)
    return {"scenario": "script", "script": str(script), "learn": "stacking", **result}
