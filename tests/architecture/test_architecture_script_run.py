"""`tutelage run FILE.toml`: a short tutor script played against the watching robot, its result checked
against what the script did; and the script file's scene with grains (`contents`, `builtin = "pouring"`)."""

import contextlib
import io
import json

import pytest

from tutelage.cli import main
from tutelage.scenarios.tutor_script import SHIPPED_SCRIPTS, ScriptError, load_script, script_from_dict

GLASS_AT, RED_AT = (0.46, -0.14), (0.44, 0.16)
SCRIPT = f"""\
[[scene.objects]]
kind = "glass"
name = "glass"
at = [{GLASS_AT[0]}, {GLASS_AT[1]}]

[[scene.objects]]
kind = "cylinder"
name = "red"
radius = 0.028
height = 0.08
rgba = [0.85, 0.1, 0.1, 1.0]
at = [{RED_AT[0]}, {RED_AT[1]}]

[scene.contents]
glass = 4

[[steps]]
do = "wait"
seconds = 1.5

[[steps]]
do = "tap"
object = "red"

[[steps]]
do = "raise_hand"
hand = "left"

[[steps]]
do = "wait"
seconds = 1.0

[[steps]]
do = "lower_hands"
"""


@pytest.fixture(scope="module")
def played(tmp_path_factory):
    """The script run through the command line with the tracker: (exit status, stdout, result)."""
    folder = tmp_path_factory.mktemp("script")
    script, result = folder / "teach.toml", folder / "teach.json"
    script.write_text(SCRIPT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["run", str(script), "--sensor", "tracker", "--seed", "1", "--result", str(result)])
    return code, out.getvalue(), json.loads(result.read_text())


def _gesture(result, kind):
    return next(e for e in result["timeline"] if e["gesture"]["gesture"] == kind)


@pytest.mark.slow
def test_the_script_is_played_to_its_end(played):
    code, out, result = played
    assert code == 0 and result["success"] and result["failure"] is None
    assert [e["gesture"]["gesture"] for e in result["timeline"]] == ["wait", "tap", "raise_hand", "wait", "lower_hands"]
    assert result["sensor"] == "tracker" and result["seed"] == 1 and result["script"].endswith("teach.toml")
    assert "SUCCESS: script" in out and "tutor: tap object=red" in out


@pytest.mark.slow
def test_the_raised_hand_is_one_posture_event_while_it_is_up(played):
    _, _, result = played
    raised, lowered = _gesture(result, "raise_hand"), _gesture(result, "lower_hands")
    assert [e["posture"] for e in result["posture_events"]] == ["left_hand_raised"]
    assert raised["start"] < result["posture_events"][0]["t"] <= lowered["end"]


@pytest.mark.slow
def test_the_tapped_object_becomes_the_first_linked_object(played):
    _, _, result = played
    tap = _gesture(result, "tap")
    first = result["linked_changes"][0]
    assert first["t"] < tap["start"] and first["linked"]["L1"] != "red", "before the tap red is not L1"
    assert any(tap["start"] <= c["t"] <= tap["end"] + 1.0 and c["linked"]["L1"] == "red" for c in result["linked_changes"])
    assert any(c["object"] == "red" and c["cue"] == "tapped" for c in result["cues"])


@pytest.mark.slow
def test_final_poses_from_memory_and_simulator(played):
    _, _, result = played
    poses = result["final_poses"]
    assert set(poses) == {"glass", "red"}
    for name, at in (("glass", GLASS_AT), ("red", RED_AT)):
        simulator, memory = poses[name]["simulator"]["position"], poses[name]["memory"]["position"]
        assert abs(simulator[0] - at[0]) < 0.03 and abs(simulator[1] - at[1]) < 0.03, (name, simulator)
        distance = sum((a - b) ** 2 for a, b in zip(simulator, memory)) ** 0.5
        assert distance < 0.01 and poses[name]["memory_error_m"] == pytest.approx(distance, abs=1e-4)


@pytest.mark.slow
def test_the_untouched_glass_keeps_its_grains(played):
    _, _, result = played
    assert result["grains"] == {"total": 4, "contents": {"glass": 4}, "inside": {"glass": 4}, "elsewhere": 0}


def test_the_builtin_pouring_scene_has_a_bottle_with_grains_and_an_empty_glass():
    script = script_from_dict({"scene": {"builtin": "pouring"}, "steps": [{"do": "pour", "object": "bottle", "into": "glass"}]}, 0, "s")
    assert set(script.scene.objects) == {"bottle", "glass"} and script.scene.contents == {"bottle": 10}


def test_contents_fill_a_builtin_scene_in_place_of_its_own():
    data = {"scene": {"builtin": "pouring", "contents": {"glass": 3}}, "steps": [{"do": "wait", "seconds": 1}]}
    assert script_from_dict(data, 0, "s").scene.contents == {"bottle": 10, "glass": 3}


@pytest.mark.parametrize(
    "contents, message",
    [
        ({"cup": 2}, "unknown object 'cup'"),
        ({"red": 2}, "'red' is a cylinder, not a container"),
        ({"glass": 2.5}, "whole number of grains >= 0"),
        (5, "must be a table of container = number of grains"),
    ],
)
def test_bad_contents_name_the_table_and_the_container(contents, message):
    data = {"scene": {"builtin": "pouring", "contents": contents}, "steps": [{"do": "wait", "seconds": 1}]}
    if message.startswith("'red'"):
        data["scene"] = {"objects": [{"kind": "cylinder", "name": "red", "radius": 0.03, "height": 0.08,
                                       "rgba": [1, 0, 0, 1], "at": [0.4, 0.1]}], "contents": contents}
    with pytest.raises(ScriptError, match=r"teach.toml: \[scene.contents\]") as error:
        script_from_dict(data, 0, "teach.toml")
    assert message in str(error.value)


def test_the_shipped_pour_demo_pours_the_bottle_into_the_glass():
    script = load_script(SHIPPED_SCRIPTS / "pour_demo.toml", 0)
    assert any(s.kind == "pour" and (s.object, s.into) == ("bottle", "glass") for s in script.steps)
    assert script.scene.contents == {"bottle": 10}
