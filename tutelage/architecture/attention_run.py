"""The attention run: the tutor makes objects salient; the robot attends, binds and gazes.

The tutor taps red, shakes a third object (blue) for longer, hides it and shows it
again, points at green, then raises the left hand and then both hands. The robot's
head follows the gaze point of its attention system; at first, and once the tutor
has pointed at something, the robot waits for the tutor and looks at the tutor. The run
records over time the saliency list, the L1/L2 bindings, the gaze target and the
posture events, once with the motion tracker and once with the head camera.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable, Sequence
from typing import Any

from tutelage.architecture.session import Session
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.perception.motion_tracker import TrackerSettings
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import attention_scene
from tutelage.scenarios.tutor_script import TutorScript

GREETING = 1.5
"""For the first seconds the robot looks at the tutor, as if greeting (and so finds the tutor)."""


def attention_script(seed: int) -> TutorScript:
    """The built-in attention script on the attention scene drawn with `seed`."""
    steps = [
        g.Wait(2.0),
        g.Tap("red"),
        g.Wait(1.5),
        g.Shake("blue", seconds=3.0),
        g.Wait(1.5),
        g.Hide("blue"),
        g.Wait(3.0),
        g.Show("blue", at=(0.48, 0.0)),
        g.Wait(1.5),
        g.Point("green", seconds=2.5),
        g.Wait(1.5),
        g.RaiseHand("left"),
        g.Wait(1.0),
        g.LowerHands(),
        g.Wait(1.0),
        g.RaiseHand("both"),
        g.Wait(1.0),
        g.LowerHands(),
        g.Wait(1.5),
    ]
    return TutorScript(attention_scene(seed), steps, where="attention script")


def run_attention(
    script: TutorScript,
    sensor: str,
    seed: int,
    echo: Callable[[str], None] | None = print,
    sample_period: float = 0.1,
    observers: Sequence[Callable[[Session], None]] = (),
    tracker: TrackerSettings = TrackerSettings(),
) -> dict[str, Any]:
    """Play `script` with the robot attending through `sensor`; returns the record of the run.

    The record has, every `sample_period` seconds, the saliency of each object, the
    sorted list, the linked objects, the gaze target and point, the tutor's current
    gesture (ground truth, for reading the record) and what the camera sees of the
    objects; and the posture events and saliency cues with their times.
    """
    started = wallclock.perf_counter()
    session = Session(
        builtin_humanoid(), script.scene, echo=None, tutor=builtin_tutor(), gestures=script.steps, sensor=sensor,
        tracker=tracker, seed=seed,
    )
    session.observers.extend(observers)
    session.follow_attention()
    samples: list[dict[str, Any]] = []
    next_sample = 0.0
    pointed = None
    while not session.tutor.done:
        session.tick()
        now = session.world.time
        saliency = session.perception.saliency
        if pointed is None and any(cue == "pointed at" for _, _, cue in saliency.cues):
            pointed = now
        greeting = now < GREETING
        session.attention.waiting_for_tutor = greeting or (pointed is not None and now > pointed + 1.0)
        if now >= next_sample - 1e-9:
            next_sample = now + sample_period
            current = session.tutor.current
            samples.append(
                {
                    "t": round(now, 3),
                    "gesture": current.gesture["gesture"] if current else None,
                    "saliency": {n: round(v, 4) for n, v in saliency.values.items()},
                    "ranking": list(saliency.ranking),
                    "linked": dict(session.pom.linked),
                    "gaze_target": session.attention.target,
                    "gaze_point": [round(float(c), 4) for c in session.attention.gaze_point],
                    "waiting_for_tutor": session.attention.waiting_for_tutor,
                    "confidence": {n: round(session.pom.confidence(n), 4) for n in session.pom.objects},
                }
            )
            if echo is not None and len(samples) % 10 == 1:
                linked = ", ".join(f"{k}={v}" for k, v in session.pom.linked.items())
                echo(f"[{now:6.2f} s] {sensor}: {samples[-1]['gesture'] or '-':14s} {linked}, gaze at {session.attention.target}")
    wall = wallclock.perf_counter() - started
    return {
        "sensor": sensor,
        "samples": samples,
        "posture_events": [{"t": round(t, 3), "posture": p} for t, p in session.postures],
        "cues": [{"t": round(t, 3), "object": n, "cue": c} for t, n, c in session.perception.saliency.cues],
        "timeline": [
            {"gesture": r.gesture, "start": round(r.start, 3), "end": round(r.end, 3) if r.end is not None else None}
            for r in session.tutor.timeline
        ],
        "sim_time_s": round(session.world.time, 3),
        "wall_time_s": round(wall, 3),
    }


def attention_checks(record: dict[str, Any]) -> dict[str, bool]:
    """What the run should show, checked on its record against the script's timeline (ground truth)."""
    samples = record["samples"]

    def end_of(kind: str, **fields: str) -> float:
        return next(
            e["end"] for e in record["timeline"]
            if e["gesture"]["gesture"] == kind and all(e["gesture"].get(k) == v for k, v in fields.items())
        )

    def linked_at(t: float) -> dict[str, str | None]:
        return min(samples, key=lambda s: abs(s["t"] - t))["linked"]

    def happens(start: float, within: float, condition: Callable[[dict[str, Any]], bool]) -> bool:
        return any(start <= s["t"] <= start + within and condition(s) for s in samples)

    events = [e["posture"] for e in record["posture_events"]]
    return {
        "tap_makes_red_L1": linked_at(end_of("tap", object="red") + 0.5)["L1"] == "red",
        "longer_shake_makes_blue_L1_red_L2": linked_at(end_of("shake", object="blue") + 0.5) == {"L1": "blue", "L2": "red"},
        "hiding_blue_rebinds_within_3s": happens(end_of("hide", object="blue"), 3.0, lambda s: s["linked"]["L1"] != "blue"),
        "pointing_makes_green_L1": happens(end_of("point", object="green") - 1.5, 3.0, lambda s: s["linked"]["L1"] == "green"),
        "one_event_per_raise": events == ["left_hand_raised", "both_hands_raised"],
        "gazes_at_tutor_while_waiting": any(s["gaze_target"] == "tutor.head" for s in samples if s["waiting_for_tutor"]),
    }


def run_attention_scenario(
    seed: int,
    sensors: tuple[str, ...] = ("tracker", "camera"),
    echo: Callable[[str], None] | None = print,
    observers: Sequence[Callable[[Session], None]] = (),
    tracker: TrackerSettings = TrackerSettings(),
) -> dict[str, Any]:
    """The attention run with each sensor in turn; the result holds every record and its checks.

    `observers` watch the first sensor's session only (a run recorder records one run);
    `tracker` sets the motion tracker's noise and dropouts. "failure" names the failed checks.
    """
    script = attention_script(seed)
    result: dict[str, Any] = {"scenario": "attention", "seed": seed, "script": [s.describe() for s in script.steps]}
    for k, sensor in enumerate(sensors):
        record = run_attention(script, sensor, seed, echo=echo, observers=observers if k == 0 else (), tracker=tracker)
        record["checks"] = attention_checks(record)
        result[sensor] = record
    failed = [f"{s} {name}" for s in sensors for name, ok in result[s]["checks"].items() if not ok]
    result["success"] = not failed
    result["failure"] = f"failed checks: {', '.join(failed)}" if failed else None
    return result
