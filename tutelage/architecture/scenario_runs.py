"""The scenarios the command line runs (`tutelage run`) and shows (`tutelage view`).

To add a scenario, add one `Scenario` to `SCENARIOS`: its command-line options
(beyond `--seed`), a runner that runs it to the end with the given observers on its
session and returns its result (a JSON-ready dict with "success"), and a one-line
summary of that result.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

Observer = Callable[[Any], None]
Echo = Callable[[str], None] | None


@dataclass(frozen=True)
class Option:
    """A scenario's command-line option `--NAME`: its choices and default.

    `live_choices` are the choices for watching one live run (`tutelage view`), if
    fewer than for `tutelage run`; the first is then the default.
    """

    choices: tuple[str, ...]
    default: str
    help: str
    live_choices: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Scenario:
    """A scenario the command line can run.

    run(options, observers, echo): run it to the end, `options` holding "seed" and
    every option below, with `observers` called on its session after every control
    period and progress lines passed to `echo`; returns the run's result.
    summary(result): the verdict line printed at the end.
    """

    name: str
    help: str
    run: Callable[[dict[str, Any], Sequence[Observer], Echo], dict[str, Any]]
    summary: Callable[[dict[str, Any]], str]
    options: dict[str, Option] = field(default_factory=dict)


def _run_stacking(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    from tutelage.architecture.stacking_run import run_scripted_stacking

    return run_scripted_stacking(options["hands"], options["seed"], echo=echo, observers=observers, tutor=options["tutor"])


def _stacking_summary(result: dict[str, Any]) -> str:
    measured = result["measured"]
    hands = "both hands" if result["hands"] == "both" else "one hand"
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    failure = f" ({result['failure']})" if result["failure"] else ""
    asked = f", asked by {result['instruction']['posture'].replace('_', ' ')}" if result["instruction"] else ""
    return (
        f"{verdict}: stacking ({result['mode']}, {hands}{asked}, seed {result['seed']}): "
        f"horizontal error {measured['horizontal_error'] * 100:.2f} cm, tilt {measured['tilt_deg']:.1f} deg, "
        f"gap {measured['vertical_gap'] * 1000:.1f} mm, sim {result['sim_time_s']:.1f} s in {result['wall_time_s']:.1f} s wall"
        + failure
    )


def _run_attention(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    from tutelage.architecture.attention_run import run_attention_scenario

    sensors = ("tracker", "camera") if options["sensor"] == "both" else (options["sensor"],)
    return run_attention_scenario(options["seed"], sensors, echo=echo, observers=observers)


def _attention_summary(result: dict[str, Any]) -> str:
    parts = []
    for sensor in ("tracker", "camera"):
        if sensor in result:
            checks = result[sensor]["checks"]
            failed = [name for name, ok in checks.items() if not ok]
            parts.append(f"{sensor} {sum(checks.values())}/{len(checks)} checks" + (f" (failed: {', '.join(failed)})" if failed else ""))
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    return f"{verdict}: attention (seed {result['seed']}): " + "; ".join(parts)


SCENARIOS: dict[str, Scenario] = {
    "stacking": Scenario(
        "stacking",
        "the scripted stacking: red onto green (paper Fig. 8)",
        _run_stacking,
        _stacking_summary,
        {
            "hands": Option(("one", "both"), "one", "one-handed or bimanual (stacking)"),
            "tutor": Option(
                ("none", "posture"),
                "none",
                "posture: a tutor asks for the stacking by raising the left (one) or both hands (stacking; "
                "the default when watching it live)",
                live_choices=("posture", "none"),
            ),
        },
    ),
    "attention": Scenario(
        "attention",
        "the tutor taps, shakes, hides, shows, points and raises hands; the robot attends",
        _run_attention,
        _attention_summary,
        {
            "sensor": Option(
                ("both", "tracker", "camera"),
                "both",
                "how the robot sees (attention; 'both' runs each in turn, the recorded run is the first)",
                live_choices=("tracker", "camera"),
            )
        },
    ),
}
