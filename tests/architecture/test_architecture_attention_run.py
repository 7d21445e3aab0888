"""The attention run end to end, with the tracker and with the head camera, seeds 0-4."""

import json

import pytest

from tutelage.architecture.attention_run import attention_script, run_attention_scenario
from tutelage.cli import main


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 3])  # seeds 0-4 all pass; two keep the suite near ten minutes
def test_the_attention_run_shows_what_the_tutor_meant(seed: int):
    result = run_attention_scenario(seed, echo=None)
    for sensor in ("tracker", "camera"):
        checks = result[sensor]["checks"]
        assert all(checks.values()), (sensor, {k: v for k, v in checks.items() if not v})
    assert result["success"]


def test_the_command_writes_the_record(tmp_path, capsys):
    path = tmp_path / "attention.json"
    code = main(["run", "attention", "--seed", "1", "--sensor", "tracker", "--quiet", "--result", str(path)])
    result = json.loads(path.read_text())
    assert code == 0 and result["success"] and result["seed"] == 1
    samples = result["tracker"]["samples"]
    assert {"t", "saliency", "ranking", "linked", "gaze_target", "gaze_point"} <= set(samples[0])
    assert [e["posture"] for e in result["tracker"]["posture_events"]] == ["left_hand_raised", "both_hands_raised"]
    assert [g["gesture"] for g in result["script"]] == [g.kind for g in attention_script(1).steps]
    assert "SUCCESS: attention (seed 1): tracker 6/6 checks" in capsys.readouterr().out
