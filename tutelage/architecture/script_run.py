"""A tutor script run: a scene, a tutor playing a script in it, and the robot in a session.

    tutor script (scene + steps)  +  robot behaviour  ->  Session  ->  result

`tutelage run FILE.toml` plays the script (format: tutelage.scenarios.tutor_script)
against the robot. What the robot does meanwhile is its `Behaviour`, called before
every control period: here it watches (`Watching`: it looks at the tutor, and at what
the tutor handles), while it senses, attends and recognises the tutor's postures.
`tutelage run FILE.toml --learn stacking` runs the interactive learning session on the
script instead (`learned_stacking.run_script_stacking`).

The result holds what the robot perceived as it happened (posture events and
linked-object changes with their times, saliency cues), each object's final pose in
the robot's memory and, separately, as the simulator measures it, and the grains in
each container of a scene with grains (counted in the simulator).
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from scipy.spatial.transform import Rotation

from tutelage.architecture.session import Session
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.perception.motion_tracker import TrackerSettings
from tutelage.scenarios.tutor import TutorError
from tutelage.scenarios.tutor_script import TutorScript, load_script

GREETING = 1.5
"""For the first seconds the watching robot looks at the tutor (and so finds the tutor)."""
SETTLE = 1.0
"""Seconds the world runs on after the script's last step before the final poses and grains are read."""


class Behaviour(Protocol):
    """What the robot does while the tutor plays the script."""

    def start(self, session: Session) -> None:
        """Called once, before the first control period."""

    def step(self, session: Session) -> None:
        """Called before every control period."""


class Watching:
    """The robot watches: it looks at the tutor, except while a tutor's hand is at an object, when it follows its attention.

    It looks at the tutor for the first `greeting` seconds [s] in any case (and so finds
    the tutor), and whenever, as its memory has it, neither of the tutor's hands is
    within `reach` [m] of an object: then the tutor may be asking something by a posture
    or pointing, which the head camera sees only with the tutor in view. With a hand at
    an object (a demonstration, a tap, a shake), the head follows its attention, which
    keeps that object and the hand in view.
    """

    def __init__(self, greeting: float = GREETING, reach: float = 0.15) -> None:
        self.greeting = greeting
        self.reach = reach

    def start(self, session: Session) -> None:
        session.follow_attention()

    def step(self, session: Session) -> None:
        session.attention.waiting_for_tutor = session.world.time < self.greeting or not self._handling(session)

    def _handling(self, session: Session) -> bool:
        """Whether a tutor's hand is within `reach` of an object (as the POM holds both)."""
        pom = session.pom
        if pom.tutor is None:
            return False
        hands = [pom.tutor.parts[f"{side}_hand"] for side in ("left", "right")]
        return any(np.linalg.norm(hand - pom.pose(name)[:3, 3]) < self.reach for hand in hands for name in pom.objects)


class Progress:
    """Observer: notes the changes of the linked objects, and echoes them, the postures and the tutor's gestures.

    `linked_changes` holds (time [s], linked objects) at every change, from the first
    binding on. The tutor's gestures are echoed from its timeline (ground truth, for the
    reader), the rest from the robot's perception.
    """

    def __init__(self, echo: Callable[[str], None] | None) -> None:
        self.echo = echo
        self.linked_changes: list[tuple[float, dict[str, str | None]]] = []
        self._postures = 0
        self._gestures = 0

    def __call__(self, session: Session) -> None:
        timeline = session.tutor.timeline
        for record in timeline[self._gestures :]:
            fields = " ".join(f"{k}={v}" for k, v in record.gesture.items() if k != "gesture")
            self._say(record.start, f"tutor: {record.gesture['gesture']} {fields}".rstrip())
        self._gestures = len(timeline)
        now = session.world.time
        linked = dict(session.pom.linked)
        if not self.linked_changes or self.linked_changes[-1][1] != linked:
            self.linked_changes.append((now, linked))
            self._say(now, "linked: " + ", ".join(f"{role}={name}" for role, name in linked.items()))
        for time, posture in session.postures[self._postures :]:
            self._say(time, f"posture recognised: {posture.replace('_', ' ')}")
        self._postures = len(session.postures)

    def _say(self, time: float, line: str) -> None:
        if self.echo is not None:
            self.echo(f"[{time:6.2f} s] {line}")


def run_script(
    script: TutorScript,
    sensor: str = "tracker",
    seed: int = 0,
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    behaviour: Behaviour | None = None,
    settle: float = SETTLE,
    tracker: TrackerSettings = TrackerSettings(),
) -> dict[str, Any]:
    """Play `script` with the robot in a session seeing through `sensor`; returns the run's result.

    `behaviour` is what the robot does meanwhile (default: `Watching`); `observers` join
    the session's observers from its first control period on (e.g. a run recorder).
    `tracker` sets the motion tracker's noise and dropouts (with `sensor` "tracker").
    The run ends `settle` seconds after the script's last step, or when the tutor cannot
    carry out a step (the result then says why, under "failure").
    """
    started = wallclock.perf_counter()
    behaviour = behaviour if behaviour is not None else Watching()
    session = Session(
        builtin_humanoid(), script.scene, echo=echo, tutor=builtin_tutor(), gestures=script.steps, sensor=sensor,
        tracker=tracker, seed=seed,
    )
    progress = Progress(echo)
    session.observers.extend([progress, *observers])
    behaviour.start(session)
    failure = None
    try:
        while not session.tutor.done:
            behaviour.step(session)
            session.tick()
    except TutorError as error:
        failure = f"the tutor could not go on: {error}"
    if failure is None:
        session.settle(settle)
    wall = wallclock.perf_counter() - started
    return {
        "scenario": "script",
        "script": script.where,
        "seed": seed,
        "sensor": sensor,
        "success": failure is None,
        "failure": failure,
        "steps": [step.describe() for step in script.steps],
        "timeline": [
            {"gesture": r.gesture, "start": round(r.start, 3), "end": round(r.end, 3) if r.end is not None else None}
            for r in session.tutor.timeline
        ],
        "posture_events": [{"t": round(t, 3), "posture": p} for t, p in session.postures],
        "linked_changes": [{"t": round(t, 3), "linked": linked} for t, linked in progress.linked_changes],
        "cues": [{"t": round(t, 3), "object": n, "cue": c} for t, n, c in session.perception.saliency.cues],
        "final_poses": final_poses(session),
        "grains": grains(session),
        "sim_time_s": round(session.world.time, 3),
        "wall_time_s": round(wall, 3),
    }


def run_script_file(
    path: str | Path,
    sensor: str = "tracker",
    seed: int = 0,
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    tracker: TrackerSettings = TrackerSettings(),
) -> dict[str, Any]:
    """Load the tutor script at `path` (its scene drawn with `seed`) and run it (see `run_script`)."""
    return run_script(load_script(path, seed), sensor, seed, echo=echo, observers=observers, tracker=tracker)


def pose_document(pose: np.ndarray) -> dict[str, list[float]]:
    """A world pose (4, 4) as {"position": [x, y, z] m, "quaternion_wxyz": [w, x, y, z]}."""
    quaternion = Rotation.from_matrix(pose[:3, :3]).as_quat(scalar_first=True)
    return {"position": [round(float(c), 5) for c in pose[:3, 3]], "quaternion_wxyz": [round(float(c), 5) for c in quaternion]}


def final_poses(session: Session) -> dict[str, dict[str, Any]]:
    """Each object's pose now: "memory" as the robot's POM holds it (None if never sensed),
    "simulator" as the simulator measures it (ground truth), and the distance [m] between them.
    """
    poses = {}
    for name in session.world.scene.objects:
        measured = session.world.object_pose(name).matrix()
        believed = session.pom.pose(name) if name in session.pom.objects else None
        poses[name] = {
            "memory": pose_document(believed) if believed is not None else None,
            "simulator": pose_document(measured),
            "memory_error_m": round(float(np.linalg.norm(believed[:3, 3] - measured[:3, 3])), 5) if believed is not None else None,
        }
    return poses


def grains(session: Session) -> dict[str, Any] | None:
    """For a scene with grains: how many it put where ("contents"), and how many lie in
    each container now ("inside", counted in the simulator); None for a scene without grains.
    """
    scene = session.world.scene
    total = sum(scene.contents.values())
    if total == 0:
        return None
    inside = {name: session.world.grains_in(name) for name, obj in scene.objects.items() if obj.container}
    return {"total": total, "contents": dict(scene.contents), "inside": inside, "elsewhere": total - sum(inside.values())}


def script_summary(result: dict[str, Any]) -> str:
    """The verdict line of a script run."""
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    postures = ", ".join(f"{e['posture'].replace('_', ' ')} at {e['t']:.1f} s" for e in result["posture_events"]) or "none"
    line = (
        f"{verdict}: script {result['script']} ({result['sensor']}, seed {result['seed']}): "
        f"{len(result['timeline'])} of {len(result['steps'])} steps played, postures: {postures}; "
        f"{len(result['linked_changes'])} linked-object changes"
    )
    if result["grains"] is not None:
        inside = ", ".join(f"{name} {count}" for name, count in result["grains"]["inside"].items())
        line += f"; grains inside: {inside} (of {result['grains']['total']})"
    line += f"; sim {result['sim_time_s']:.1f} s in {result['wall_time_s']:.1f} s wall"
    return line + (f" ({result['failure']})" if result["failure"] else "")
