"""`tutelage run pouring`: the tutor teaches the pouring, the robot learns it and pours (paper Sect. 6.2).

The tutor plays the shipped script `tutelage/scripts/pouring.toml`: five confirmed pours
from the bottle into two glasses of different heights, the world refilling the bottle
after each. It then makes the tall glass and the bottle salient (glass first: it
becomes L2) and raises the left hand. The robot grasps the bottle with its left hand,
pours with the learned skill (a positional space and the angle space, footnote 1),
puts the bottle back upright where it stood and lets go. Success is read from the
simulator (`check_pouring`): 9 of the 10 grains in the glass, glass and bottle upright,
the bottle on the table and not held.

`objects="other"` puts a shorter, slimmer bottle (the flask, 17 cm, with its own 10
grains) and a wider, lower glass (the bowl) on the table too, where no demonstration
went, and asks the robot to pour from the flask into the bowl.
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
from tutelage.description.objects import bottle, glass
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.memory.procedural import ProceduralMemory
from tutelage.perception.motion_tracker import TrackerSettings
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import Region, SceneDescription, place
from tutelage.scenarios.success import check_pouring
from tutelage.scenarios.tutor_script import SHIPPED_SCRIPTS, load_script

POURING_SCRIPT = SHIPPED_SCRIPTS / "pouring.toml"
POURS = {"taught": ("bottle", "tall"), "other": ("flask", "bowl")}
"""What the robot is asked to pour from and into after the lesson, by `objects`."""
OTHER_GRAINS = 10
MAX_TIME = 600.0
"""[s] of simulated time the whole session may take (five pours of about 40 s each, then the robot's)."""


def with_other_objects(scene: SceneDescription, seed: int) -> SceneDescription:
    """The lesson's scene with the flask added far on the robot's left and the bowl between it and the tutor.

    Where the tutor can take hold of each from its side of the table with nothing in the
    way of its hand, away from the robot's hands (which hover above the table's near
    edge, over the bottle's side) and from the paths of the lesson's pours. The bowl,
    the lower one, stands on the tutor's side: the forearm that reaches for the flask
    passes over it, where the other way round it would sweep the flask over.
    """
    regions = {name: Region((p.x, p.x), (p.y, p.y)) for name, p in scene.placements.items()}
    regions["flask"] = Region((0.42, 0.44), (0.45, 0.47))
    regions["bowl"] = Region((0.55, 0.57), (0.37, 0.39))
    objects = [*scene.objects.values(), bottle("flask", radius=0.03, height=0.17, rgba=(0.55, 0.35, 0.15, 1.0)),
               glass("bowl", radius=0.045, height=0.09, rgba=(0.85, 0.85, 0.55, 1.0))]
    placed = place(objects, regions, seed, scene.table, min_gap=0.0)
    return replace(placed, contents={**scene.contents, "flask": OTHER_GRAINS})


def pouring_instruction(bottle: str, glass: str) -> list[g.Gesture]:
    """Shake the glass to pour into, then the bottle; ask with the left hand."""
    return [g.Shake(glass, seconds=3.0), g.Shake(bottle, seconds=3.0), g.RaiseHand("left"), g.Wait(1.0), g.LowerHands()]


def run_learned_pouring(
    seed: int,
    sensor: str = "tracker",
    tracker: TrackerSettings = TrackerSettings(),
    script: str | Path = POURING_SCRIPT,
    skills: str | Path | None = None,
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    optimise: bool = True,
    objects: str = "taught",
) -> dict[str, Any]:
    """The whole interactive pouring session; returns its JSON-ready result.

    `skills`: the skill memory's folder (a temporary one if None). `optimise`: the learned
    movement's attractor vectors are optimised (Sect. 5.2), planned ahead; else the GMR is tracked.
    `objects`: "taught" pours from the lesson's bottle into its tall glass, "other" from the
    flask into the bowl (`with_other_objects`).
    """
    if objects not in POURS:
        raise ValueError(f"objects must be one of {', '.join(POURS)}, got {objects!r}")
    started = wallclock.perf_counter()
    taught = load_script(script, seed)
    scene = taught.scene if objects == "taught" else with_other_objects(taught.scene, seed)
    source, target = POURS[objects]
    interactive = InteractiveSession(
        builtin_humanoid(), scene, builtin_tutor(), list(taught.steps) + pouring_instruction(source, target),
        ProceduralMemory.shipped("pouring"), "pouring", skills=skills, sensor=sensor, tracker=tracker, seed=seed,
        echo=echo, include_angle=True, optimise=optimise,
    )
    outcome, tutor_failure = play(interactive, MAX_TIME, observers)
    measured = check_pouring(interactive.session.world, source, target)
    roles = interactive.roles
    if tutor_failure is not None:
        failure = tutor_failure
    elif outcome != "pouring_done":
        failure = f"the session ended in {outcome}" if outcome else f"no outcome within {MAX_TIME:.0f} s"
    elif roles != {"L1": source, "L2": target}:
        failure = f"the robot took L1 = {roles.get('L1')}, L2 = {roles.get('L2')}, not {source} into {target}"
    elif not measured.success:
        failure = "the simulator does not see the grains in the glass, both standing"
    else:
        failure = None
    return {
        "scenario": "pouring",
        "objects": objects,
        "sensor": sensor,
        "seed": seed,
        **interactive.summary(),
        "success": failure is None,
        "failure": failure,
        "measured": measured.as_dict(),
        "grains_in_glass": measured.grains_in_glass,
        "grains_spilled": measured.grains_spilled,
        **run_fields(interactive, scene, started),
    }
