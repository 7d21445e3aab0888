"""The scenarios the command line runs (`tutelage run`) and shows (`tutelage view`).

To add a scenario, add one `Scenario` to `SCENARIOS`: its command-line options
(beyond `--seed`), a runner that runs it to the end with the given observers on its
session and returns its result (a JSON-ready dict with "success"), and a one-line
summary of that result. `scenario_for` resolves what the command line names: a
scenario of `SCENARIOS`, or a tutor script `FILE.toml` (the `SCRIPT` scenario).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from tutelage.learning.task_space_pool import task_space_pool

if TYPE_CHECKING:
    from tutelage.perception.motion_tracker import TrackerSettings

Observer = Callable[[Any], None]
Echo = Callable[[str], None] | None


@dataclass(frozen=True)
class Option:
    """A scenario's command-line option `--NAME`.

    Attributes:
        choices: every value `tutelage run` accepts, with what it means.
        default: the value when the option is not given.
        help: what the option sets.
        live_choices: the values for watching one live run (`tutelage view`), if
            fewer than `choices`; the first is then the live default.
    """

    choices: dict[str, str]
    default: str
    help: str
    live_choices: tuple[str, ...] | None = None

    def accepted(self, live: bool) -> tuple[str, ...]:
        """The values accepted by `tutelage view` (`live`) or by `tutelage run`."""
        return self.live_choices if live and self.live_choices else tuple(self.choices)

    def default_for(self, live: bool) -> str:
        """The value used when the option is not given."""
        return self.live_choices[0] if live and self.live_choices else self.default


@dataclass(frozen=True)
class Scenario:
    """A scenario the command line can run.

    run(options, observers, echo): run it to the end, `options` holding "seed" and
    every option below, with `observers` called on its session after every control
    period and progress lines passed to `echo`; returns the run's result.
    summary(result): the verdict line printed at the end.
    check(options): raises ValueError (one line, naming what is wrong) if the run
    cannot start with these options; called before anything runs.
    tracker(options): whether a run with these options sees through the motion
    tracker, and so takes its settings as the options "noise" and "dropout" (see
    `tracker_settings`; `tutelage sweep --noise/--dropout`); None: it takes none.
    """

    name: str
    help: str
    run: Callable[[dict[str, Any], Sequence[Observer], Echo], dict[str, Any]]
    summary: Callable[[dict[str, Any]], str]
    options: dict[str, Option] = field(default_factory=dict)
    check: Callable[[dict[str, Any]], None] | None = None
    tracker: Callable[[dict[str, Any]], bool] | None = None


SENSORS = {"tracker": "the motion tracker", "camera": "the head camera"}
"""How the robot can see objects and the tutor, and what each is."""


def tracker_settings(options: dict[str, Any]) -> TrackerSettings:
    """The motion tracker's settings for a run's `options`: the defaults, with "noise" and "dropout" if given.

    "noise" is the standard deviation [m] of each position coordinate; "dropout" the
    share (0 <= share < 1) of the tracker's readings in which a marker is missing: a
    marker is lost for the tracker's `dropout_duration` d (0.5 s), with probability
    p = share / (share + d f (1 - share)) at each reading (f readings per second, the
    `rate`), so that d f lost readings follow (1 - p) / p seen ones on average.
    """
    from dataclasses import replace

    from tutelage.perception.motion_tracker import TrackerSettings

    settings = TrackerSettings()
    if "noise" in options:
        settings = replace(settings, position_noise=float(options["noise"]))
    share = float(options.get("dropout", 0.0))
    if not 0.0 <= share < 1.0:
        raise ValueError(f"dropout must be a share 0 <= share < 1, got {share}")
    lost = settings.dropout_duration * settings.rate
    per_reading = share / (share + lost * (1.0 - share))
    return replace(settings, dropout_rate=per_reading * settings.rate)


def _run_stacking(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    if options.get("scripted"):
        from tutelage.architecture.stacking_run import run_scripted_stacking

        return run_scripted_stacking(options["hands"], options["seed"], echo=echo, observers=observers,
                                     tutor=options["tutor"])
    from tutelage.architecture.learned_stacking import run_learned_stacking

    space = None if options["task-space"] == "select" else options["task-space"]
    return run_learned_stacking(options["hands"], options["seed"], objects=options["objects"], task_space=space,
                                sensor=options["sensor"], tracker=tracker_settings(options), echo=echo,
                                observers=observers, optimise=options["movement"] == "optimised",
                                obstacle=options.get("obstacle", False), fault=options["fault"])


def _check_stacking(options: dict[str, Any]) -> None:
    scripted = options.get("scripted", False)
    learned_only = {"objects": "blocks", "task-space": "select", "sensor": "tracker", "movement": "tracked",
                    "fault": "none"}
    if scripted:
        given = [f"--{name} {options[name]}" for name, default in learned_only.items() if options[name] != default]
        if given:
            raise ValueError(f"{', '.join(given)} applies to the learned stacking only, not with --scripted")
    elif options["tutor"] != "none":
        raise ValueError("--tutor applies to the scripted stacking (--scripted) only: the learned one always has its tutor")
    else:
        from tutelage.architecture.learned_stacking import check_fault

        check_fault(options["fault"], options["hands"])


def _stacking_summary(result: dict[str, Any]) -> str:
    measured = result["measured"]
    hands = "both hands" if result["hands"] == "both" else "one hand"
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    failure = f" ({result['failure']})" if result["failure"] else ""
    if result["mode"] == "learned":
        how = f"learned in {result['selected_space']}, {result['objects']}"
    else:
        how = "scripted" + (f", asked by {result['instruction']['posture'].replace('_', ' ')}" if result["instruction"] else "")
    return (
        f"{verdict}: stacking ({how}, {hands}, seed {result['seed']}): "
        f"horizontal error {measured['horizontal_error'] * 100:.2f} cm, tilt {measured['tilt_deg']:.1f} deg, "
        f"gap {measured['vertical_gap'] * 1000:.1f} mm, sim {result['sim_time_s']:.1f} s in {result['wall_time_s']:.1f} s wall"
        + _obstacle_summary(result.get("obstacle")) + _fault_summary(result.get("fault")) + failure
    )


def _obstacle_summary(obstacle: dict[str, Any] | None) -> str:
    if obstacle is None or obstacle["min_distance_m"] is None:
        return ""
    return f", closest to the obstacle {obstacle['min_distance_m'] * 1000:.0f} mm{' (hit)' if obstacle['hit'] else ''}"


def _fault_summary(fault: dict[str, Any] | None) -> str:
    if fault is None:
        return ""
    if fault["injected_at"] is None:
        return f", {fault['name']} never came"
    noticed = "unnoticed" if fault["noticed_at"] is None else f"noticed at {fault['noticed_at']:.2f} s"
    verdict = "recovered" if fault["recovered"] else "not recovered"
    return f", {fault['name']} at {fault['injected_at']:.2f} s, {noticed}, {verdict}"


def _run_pouring(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    from tutelage.architecture.learned_pouring import run_learned_pouring

    return run_learned_pouring(options["seed"], sensor=options["sensor"], tracker=tracker_settings(options),
                               echo=echo, observers=observers, optimise=options["movement"] == "optimised",
                               objects=options["objects"])


def _pouring_summary(result: dict[str, Any]) -> str:
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    measured = result["measured"]
    return (
        f"{verdict}: pouring (learned in {result['selected_space']}, {result['objects']} objects, seed {result['seed']}): "
        f"{result['grains_in_glass']} grains in the glass, {result['grains_spilled']} spilled, "
        f"glass tilt {measured['glass_tilt_deg']:.1f} deg, bottle tilt {measured['bottle_tilt_deg']:.1f} deg, "
        f"sim {result['sim_time_s']:.1f} s in {result['wall_time_s']:.1f} s wall"
        + (f" ({result['failure']})" if result["failure"] else "")
    )


def _run_attention(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    from tutelage.architecture.attention_run import run_attention_scenario

    sensors = ("tracker", "camera") if options["sensor"] == "both" else (options["sensor"],)
    return run_attention_scenario(options["seed"], sensors, echo=echo, observers=observers,
                                  tracker=tracker_settings(options))


def _attention_summary(result: dict[str, Any]) -> str:
    parts = []
    for sensor in ("tracker", "camera"):
        if sensor in result:
            checks = result[sensor]["checks"]
            failed = [name for name, ok in checks.items() if not ok]
            parts.append(f"{sensor} {sum(checks.values())}/{len(checks)} checks" + (f" (failed: {', '.join(failed)})" if failed else ""))
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    return f"{verdict}: attention (seed {result['seed']}): " + "; ".join(parts)


def _run_script(options: dict[str, Any], observers: Sequence[Observer], echo: Echo) -> dict[str, Any]:
    if options["learn"] == "stacking":
        from tutelage.architecture.learned_stacking import run_script_stacking

        return run_script_stacking(options["script"], options["seed"], options["sensor"], tracker_settings(options),
                                   echo=echo, observers=observers)
    from tutelage.architecture.script_run import run_script_file

    return run_script_file(options["script"], options["sensor"], options["seed"], echo=echo, observers=observers,
                           tracker=tracker_settings(options))


def _check_script(options: dict[str, Any]) -> None:
    from tutelage.scenarios.tutor_script import load_script

    load_script(options["script"], options["seed"])


def _script_summary(result: dict[str, Any]) -> str:
    if result.get("learn") == "stacking":
        return _learned_script_summary(result)
    from tutelage.architecture.script_run import script_summary

    return script_summary(result)


def _learned_script_summary(result: dict[str, Any]) -> str:
    verdict = "SUCCESS" if result["success"] else "FAILURE"
    roles = result["roles"]
    what = f"{roles['L1']} onto {roles['L2']}" if roles else "no objects linked"
    measured = result["measured"]
    error = "" if measured is None else (
        f": horizontal error {measured['horizontal_error'] * 100:.2f} cm, tilt {measured['tilt_deg']:.1f} deg")
    return (
        f"{verdict}: stacking learned from {Path(result['script']).name} (in {result['selected_space']}; {what}, "
        f"{result['outcome']}, seed {result['seed']}){error}, sim {result['sim_time_s']:.1f} s"
        + (f" ({result['failure']})" if result["failure"] else "")
    )


FAULTS = {
    "none": "no fault",
    "slip": "the carried object drops 0.4-0.6 of the way along its carry; the robot grasps it again where it lies",
    "move": "the tutor moves the bottom object by 5-10 cm while the robot carries the top one (one-handed)",
    "blackout": "the object sensors report nothing for 2 s during the carry; the robot holds while unsure",
}
"""The learned stacking's faults (`tutelage.scenarios.faults`), and what each is."""

MOVEMENTS = {
    "tracked": "the GMR mean tracked, the start offset faded out",
    "optimised": "attractor vectors optimised by R-Prop (eq. 10), planned while the robot reaches and lifts",
}

SCENARIOS: dict[str, Scenario] = {
    "stacking": Scenario(
        "stacking",
        "the tutor teaches the stacking, the robot learns it and stacks new objects (--scripted: the "
        "pre-programmed red onto green; paper Fig. 8)",
        _run_stacking,
        _stacking_summary,
        {
            "hands": Option({"one": "one-handed", "both": "bimanual"}, "one", "how the robot stacks"),
            "objects": Option(
                {"blocks": "cyan onto magenta", "candle": "a candle into a holder whose top is not above its centre"},
                "blocks",
                "what the robot stacks after learning",
            ),
            "task-space": Option(
                {"select": "the most consistent space", **{s.name: "forced" for s in task_space_pool()}},
                "select",
                "the task space of the learned skill",
            ),
            "sensor": Option(dict(SENSORS), "tracker", "how the robot sees"),
            "movement": Option(MOVEMENTS, "tracked", "how the learned movement is made"),
            "fault": Option(FAULTS, "none", "a fault the world injects while the robot carries the top object"),
            "tutor": Option(
                {
                    "none": "no tutor",
                    "posture": "a tutor asks for the stacking by raising the left (one) or both hands",
                },
                "none",
                "who asks for the scripted stacking",
            ),
        },
        check=_check_stacking,
        tracker=lambda options: not options.get("scripted") and options["sensor"] == "tracker",
    ),
    "pouring": Scenario(
        "pouring",
        "the tutor pours from a bottle into glasses five times, the robot learns it with the angle space and pours "
        "(paper Sect. 6.2)",
        _run_pouring,
        _pouring_summary,
        {
            "sensor": Option(dict(SENSORS), "tracker", "how the robot sees"),
            "movement": Option(MOVEMENTS, "optimised", "how the learned movement is made"),
            "objects": Option(
                {"taught": "the lesson's bottle into its tall glass",
                 "other": "a shorter, slimmer bottle into a wider, lower glass, neither demonstrated"},
                "taught",
                "what the robot pours after learning",
            ),
        },
        tracker=lambda options: options["sensor"] == "tracker",
    ),
    "attention": Scenario(
        "attention",
        "the tutor taps, shakes, hides, shows, points and raises hands; the robot attends",
        _run_attention,
        _attention_summary,
        {
            "sensor": Option(
                {"both": "each in turn (a recording records the first)", **SENSORS},
                "both",
                "how the robot sees",
                live_choices=tuple(SENSORS),
            )
        },
        tracker=lambda options: options["sensor"] in ("tracker", "both"),
    ),
}

SCRIPT = Scenario(
    "script",
    "a tutor script (README: Teaching with a scripted tutor; pour_demo.toml is shipped) played while the robot "
    "watches, or learns the stacking from it (--learn stacking)",
    _run_script,
    _script_summary,
    {
        "sensor": Option(dict(SENSORS), "tracker", "how the robot sees"),
        "learn": Option(
            {"none": "the robot watches", "stacking": "the robot learns the stacking from the script and stacks when asked"},
            "none",
            "what the robot does while the tutor plays the script",
        ),
    },
    check=_check_script,
    tracker=lambda options: options["sensor"] == "tracker",
)
"""The scenario of a tutor script file; its options also hold "script", the file's path."""


def scenario_for(name: str) -> tuple[Scenario, dict[str, Any]]:
    """The scenario the command line names, and the options the name fixes.

    A name of `SCENARIOS` fixes none; a path ending in ".toml" is a tutor script:
    the `SCRIPT` scenario with {"script": the file} (a bare file name that is no file
    here may name a script shipped with tutelage, see `tutor_script.script_path`).

    Raises:
        ValueError: for anything else, naming what is accepted.
    """
    if name in SCENARIOS:
        return SCENARIOS[name], {}
    if name.endswith(".toml"):
        from tutelage.scenarios.tutor_script import script_path

        return SCRIPT, {"script": str(script_path(name))}
    raise ValueError(f"unknown scenario {name!r}: give one of {', '.join(sorted(SCENARIOS))} or a tutor script FILE.toml")


def title(scenario: Scenario) -> str:
    """How the command line names `scenario`: its name, or FILE.toml for a script."""
    return "FILE.toml" if scenario is SCRIPT else scenario.name


ALL_SCENARIOS: tuple[Scenario, ...] = (*SCENARIOS.values(), SCRIPT)
"""Every scenario the command line can name, the script last."""
