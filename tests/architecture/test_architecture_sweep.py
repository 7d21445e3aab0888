"""`tutelage sweep`: seeds and lists, conditions, statistics, resuming, and real runs in a process pool (and Ray).

The real runs play a one-step tutor script (the robot watches 0.3 s, the world settles
1 s): the cheapest real scenario, a few seconds a run, most of it a fresh process's imports.
"""

import argparse
import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from tutelage import cli
from tutelage.architecture import sweep
from tutelage.architecture.cli import UsageError
from tutelage.architecture.scenario_runs import tracker_settings
from tutelage.architecture.sweep_summary import summarise, wilson_interval

def sweep_args(*argv: str) -> argparse.Namespace:
    return cli.parser().parse_args(["sweep", *argv])


# --- values -------------------------------------------------------------------------------


def test_seeds_take_ranges_and_lists():
    assert sweep.seed_list("0-4,7") == (0, 1, 2, 3, 4, 7)
    assert sweep.seed_list("3") == (3,)
    assert sweep.seed_list("0-9") == tuple(range(10))


@pytest.mark.parametrize("text", ["", "a", "5-2", "-1", "1,1", "0-3,2", "1-", "1.5"])
def test_bad_seeds_are_refused(text: str):
    with pytest.raises(argparse.ArgumentTypeError):
        sweep.seed_list(text)


@pytest.mark.parametrize("text", ["one,,both", "one,one", ","])
def test_bad_value_lists_are_refused(text: str):
    with pytest.raises(argparse.ArgumentTypeError):
        sweep.value_list(text)


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["stacking", "--hands", "one,three"], "--hands three: stacking takes one or both"),
        (["attention", "--hands", "one"], "--hands applies to stacking only, not to attention"),
        (["stacking", "--sensor", "camera", "--noise", "0.005"], "--noise sets the motion tracker"),
        (["stacking", "--scripted", "--dropout", "0.1"], "--dropout sets the motion tracker"),
        (["stacking", "--seeds", "4-1"], "argument --seeds"),
        (["stacking", "--dropout", "1.0"], "argument --dropout"),
        (["stacking", "--noise", "-0.001"], "argument --noise"),
        (["stacking", "--workers", "0"], "argument --workers"),
        (["stacking", "--ray", "auto", "--workers", "2"], "--workers sizes the local pool"),
        (["stacking", "--fault", "slip,move", "--hands", "both"], "--fault move needs --hands one"),
    ],
)
def test_a_bad_value_is_one_line_naming_the_option(argv, expected, tmp_path, capsys):
    try:
        status = cli.main(["sweep", *argv, "--out", str(tmp_path / "out")])
    except SystemExit as exit:  # argparse's own errors
        status = exit.code
    error = capsys.readouterr().err.strip()
    assert status == 2
    assert len(error.splitlines()) == 1 and expected in error, error
    assert not (tmp_path / "out").exists()


# --- conditions ---------------------------------------------------------------------------


def test_conditions_are_the_product_and_only_tracker_runs_take_its_settings():
    plan = sweep.plan_sweep(sweep_args("stacking", "--hands", "one,both", "--sensor", "tracker,camera",
                                       "--noise", "0.005", "--dropout", "0,0.1", "--seeds", "0-2", "--out", "x"))
    labels = [label for label, _ in plan.conditions]
    assert labels == [
        "hands=one sensor=tracker noise=0.005 dropout=0.0", "hands=one sensor=tracker noise=0.005 dropout=0.1",
        "hands=one sensor=camera",
        "hands=both sensor=tracker noise=0.005 dropout=0.0", "hands=both sensor=tracker noise=0.005 dropout=0.1",
        "hands=both sensor=camera",
    ]  # the camera's conditions have no tracker settings, so noise tells them apart too
    camera = [c for _, c in plan.conditions if c["sensor"] == "camera"]
    assert all("noise" not in c and "dropout" not in c for c in camera)
    assert all(c["noise"] == 0.005 for _, c in plan.conditions if c["sensor"] == "tracker")
    assert len(plan.runs()) == 6 * 3


def test_faults_are_a_condition_like_the_hands():
    plan = sweep.plan_sweep(sweep_args("stacking", "--fault", "slip,blackout", "--seeds", "0-1", "--out", "x"))
    assert [label for label, _ in plan.conditions] == ["fault=slip", "fault=blackout"]
    assert [c["fault"] for c, _ in plan.runs()] == ["slip", "slip", "blackout", "blackout"]


def test_dropout_is_the_share_of_lost_readings():
    from tutelage.description.robot import builtin_humanoid
    from tutelage.memory.pom import PersistentObjectMemory
    from tutelage.perception.motion_tracker import MotionTracker
    from tutelage.scenarios.scene import attention_scene
    from tutelage.scenarios.world import World

    scene = attention_scene(0)
    world = World(builtin_humanoid(), scene)
    pom = PersistentObjectMemory(builtin_humanoid(), known_objects=scene.objects)
    for share in (0.1, 0.3):
        settings = tracker_settings({"noise": 0.005, "dropout": share})
        assert settings.position_noise == 0.005
        tracker = MotionTracker(world, pom, settings, seed=1)
        readings = np.arange(100_000) / settings.rate  # 1000 s of readings
        lost = np.mean([not tracker._visible("red", t) for t in readings])
        assert abs(lost - share) < 0.03, (share, lost)


# --- statistics ---------------------------------------------------------------------------


def test_wilson_interval_matches_known_values():
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_wilson_interval_narrows_with_more_runs():
    wide, narrow = wilson_interval(19, 20), wilson_interval(190, 200)
    assert wide[0] < narrow[0] <= 0.95 <= narrow[1] and narrow[1] - narrow[0] < wide[1] - wide[0]


def record(condition: dict, seed: int, success: bool, error: float | None = None, failure: str | None = None,
           rtf: float = 1.0) -> dict:
    result = {"success": success, "failure": failure, "real_time_factor": rtf}
    if error is not None:
        result["measured"] = {"horizontal_error": error}
    return {"condition": condition, "seed": seed, "result": result}


def test_summary_counts_rates_errors_and_reasons():
    one, both = {"hands": "one"}, {"hands": "both"}
    records = [
        record(one, 0, True, 0.001), record(one, 1, True, 0.003), record(one, 2, False, 0.02, "the session ended in x"),
        record(one, 3, False, None, "the session ended in x", rtf=3.0), record(both, 0, False, 0.05, "ValueError: y"),
        record(one, 9, False, 0.5, "another seed"),  # not a seed of this sweep
        record(both, 0, True, 0.004),  # the same run again: the last record counts
    ]
    summary = summarise("stacking", [0, 1, 2, 3], [("hands=one", one), ("hands=both", both)], records)
    first, second = summary["conditions"]
    assert (first["runs"], first["successes"], first["success_rate"]) == (4, 2, 0.5)
    assert first["success_interval_95"] == pytest.approx(wilson_interval(2, 4), abs=1e-4)
    errors = first["horizontal_error_m"]
    assert errors["runs"] == 3 and errors["max"] == 0.02
    assert errors["p50"] == pytest.approx(0.003) and errors["p90"] == pytest.approx(np.percentile([0.001, 0.003, 0.02], 90))
    assert first["failure_reasons"] == {"the session ended in x": 2} and first["failed_seeds"] == [2, 3]
    assert first["real_time_factor_mean"] == pytest.approx(1.5)
    assert (second["runs"], second["successes"], second["failure_reasons"]) == (1, 1, {})
    assert (summary["planned_runs"], summary["runs"], summary["successes"]) == (8, 5, 3)


# --- resuming, with an injected run function in threads -------------------------------------


def fake_run(target: str, options: dict) -> dict:
    """A run that succeeds on even seeds, with its seed as the horizontal error [mm]."""
    return {"seed": options["seed"], "success": options["seed"] % 2 == 0, "failure": None if options["seed"] % 2 == 0 else "odd",
            "measured": {"horizontal_error": options["seed"] / 1000}}


def test_a_resumed_sweep_runs_only_what_is_missing_and_mends_a_cut_line(tmp_path: Path):
    plan = sweep.plan_sweep(sweep_args("stacking", "--hands", "one,both", "--seeds", "0-2", "--out", str(tmp_path)))
    runs = plan.runs()
    lines = [json.dumps({"condition": c, "seed": s, "result": fake_run(plan.target, {"seed": s})}) for c, s in runs[:2]]
    (tmp_path / sweep.RUNS_FILE).write_text("\n".join(lines) + "\n" + lines[0][:25])  # killed while writing a third
    called = []

    def counting_run(target: str, options: dict) -> dict:
        called.append((options["hands"], options["seed"]))
        return fake_run(target, options)

    with ThreadPoolExecutor(2) as pool:
        summary = sweep.execute(plan, tmp_path, pool.submit, run=counting_run, echo=lambda line: None)
    assert sorted(called) == sorted((c["hands"], s) for c, s in runs[2:])
    written = [json.loads(line) for line in (tmp_path / sweep.RUNS_FILE).read_text().splitlines()]
    assert sorted((r["condition"]["hands"], r["seed"]) for r in written) == sorted((c["hands"], s) for c, s in runs)
    assert summary["runs"] == 6 and summary["successes"] == 4
    assert json.loads((tmp_path / sweep.SUMMARY_FILE).read_text()) == summary
    assert (tmp_path / sweep.PLOT_FILE).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_broken_line_before_the_last_is_an_error_naming_it(tmp_path: Path):
    path = tmp_path / sweep.RUNS_FILE
    path.write_text('{"condition": {}, "seed": 0, "result": {}}\nnot json\n{"condition": {}, "seed": 1, "result": {}}\n')
    with pytest.raises(sweep.SweepError, match="line 2 is not a run record"):
        sweep.RunsFile(path)


def test_a_run_that_raises_is_a_failed_run(tmp_path: Path):
    assert sweep.run_one("nothing", {"seed": 3})["failure"].startswith("ValueError: unknown scenario 'nothing'")
    plan = sweep.plan_sweep(sweep_args("stacking", "--seeds", "0-1", "--out", str(tmp_path)))

    def raising(target: str, options: dict) -> dict:
        raise RuntimeError(f"seed {options['seed']} broke\nsecond line")

    with ThreadPoolExecutor(1) as pool:
        summary = sweep.execute(plan, tmp_path, pool.submit, run=raising, echo=lambda line: None)
    assert summary["conditions"][0]["failure_reasons"] == {"RuntimeError: seed 0 broke": 1, "RuntimeError: seed 1 broke": 1}


# --- real runs ----------------------------------------------------------------------------


def memory_errors(runs_file: Path) -> dict[float, list[float]]:
    """noise [m] -> the distances between the POM's and the simulator's object positions [m] at the end."""
    errors: dict[float, list[float]] = {}
    for line in runs_file.read_text().splitlines():
        run = json.loads(line)
        assert "log" not in run["result"]
        poses = run["result"]["final_poses"].values()
        errors.setdefault(run["condition"]["noise"], []).extend(p["memory_error_m"] for p in poses)
    return errors


def test_a_real_sweep_in_the_process_pool_passes_the_tracker_noise(tiny_script: Path, tmp_path: Path, capsys):
    out = tmp_path / "out"
    status = cli.main(["sweep", str(tiny_script), "--seeds", "0", "--noise", "0,0.02", "--workers", "2", "--out", str(out)])
    printed = capsys.readouterr().out
    assert status == 0, printed
    assert "2/2 success 2/2 (100 %)" in printed
    errors = memory_errors(out / sweep.RUNS_FILE)
    assert max(errors[0.0]) < 1e-6 < 0.002 < min(errors[0.02]), errors
    summary = json.loads((out / sweep.SUMMARY_FILE).read_text())
    assert [(c["label"], c["runs"], c["successes"]) for c in summary["conditions"]] == [("noise=0.0", 1, 1), ("noise=0.02", 1, 1)]


@pytest.mark.slow
def test_a_real_sweep_on_ray(tiny_script: Path, tmp_path: Path):
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'tutelage[cluster]')")
    plan = sweep.plan_sweep(sweep_args(str(tiny_script), "--seeds", "0", "--noise", "0,0.02", "--out", str(tmp_path)))
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        summary = sweep.execute(plan, tmp_path, sweep.ray_submit(None), echo=lambda line: None)
    finally:
        ray.shutdown()
    assert (summary["runs"], summary["successes"]) == (2, 2)
    errors = memory_errors(tmp_path / sweep.RUNS_FILE)
    assert max(errors[0.0]) < 1e-6 < 0.002 < min(errors[0.02]), errors
