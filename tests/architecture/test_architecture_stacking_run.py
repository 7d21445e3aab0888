"""The scripted stacking run end to end: physical success for seeds 0-9, one hand and both."""

import json

import pytest

from tutelage.cli import main
from tutelage.viewer.run_record import load_run
from tutelage.architecture.stacking_run import run_scripted_stacking


@pytest.mark.slow
@pytest.mark.parametrize("hands", ["one", "both"])
@pytest.mark.parametrize("seed", range(10))
def test_scripted_stacking_succeeds(hands: str, seed: int):
    result = run_scripted_stacking(hands, seed, echo=None)
    measured = result["measured"]
    assert result["success"], (result["failure"], measured)
    assert measured["horizontal_error"] <= 0.01 and measured["tilt_deg"] <= 10 and measured["touching"]
    assert not measured["held"]


def test_same_seed_same_result():
    a = run_scripted_stacking("one", 3, echo=None)
    b = run_scripted_stacking("one", 3, echo=None)
    assert a["measured"] == b["measured"] and a["sim_time_s"] == b["sim_time_s"]


def test_cli_writes_the_json_result(tmp_path, capsys):
    path = tmp_path / "result.json"
    code = main(["run", "stacking", "--scripted", "--hands", "one", "--seed", "2", "--result", str(path), "--quiet"])
    result = json.loads(path.read_text())
    assert code == 0 and result["success"] is True
    for key in ("success", "seed", "sim_time_s", "wall_time_s", "measured"):
        assert key in result
    assert result["seed"] == 2
    out = capsys.readouterr().out
    assert "SUCCESS: stacking (scripted, one hand, seed 2)" in out
    assert not list(tmp_path.glob(".*.tmp")), "no temporary file is left behind"


@pytest.mark.parametrize("hands, posture, sequence", [
    ("one", "left_hand_raised", "start reach left hand to pre-grasp of red"),
    ("both", "both_hands_raised", "start reach both"),
])
def test_the_tutor_asks_by_posture_and_the_robot_stacks_as_it_understood(hands, posture, sequence, tmp_path):
    path = tmp_path / "stacking.run.npz"
    code = main(["run", "stacking", "--scripted", "--hands", hands, "--tutor", "posture", "--seed", "4",
                 "--result", str(tmp_path / "result.json"), "--record", str(path), "--quiet"])
    result = json.loads((tmp_path / "result.json").read_text())
    assert code == 0 and result["success"], result["failure"]
    assert result["instruction"]["posture"] == posture and result["hands"] == hands
    asked = next(k for k, line in enumerate(result["log"]) if "the tutor asks" in line)
    started = next(k for k, line in enumerate(result["log"]) if sequence in line)
    assert asked < started, "the robot starts stacking only once it has understood the tutor"
    record = load_run(path)
    assert record.times[0] < 0.1, "the record holds the instruction too, from the first control period"
    assert {"tutor.head", "tutor.left_hand", "tutor.right_hand"} <= set(record.header["frames"])
    assert [p for _, p in record.header["postures"]][:1] == [posture]
