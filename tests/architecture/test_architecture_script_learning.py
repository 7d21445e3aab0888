"""`tutelage run FILE.toml --learn stacking`: a user's own tutor script teaches the robot, which then stacks."""

import json

import pytest

from tutelage import cli


@pytest.mark.slow
def test_a_users_script_of_two_demonstrations_teaches_the_stacking_and_the_robot_stacks_what_it_asks(tmp_path):
    result_file = tmp_path / "result.json"
    status = cli.main(["run", "short_lesson.toml", "--learn", "stacking", "--quiet", "--result", str(result_file)])
    result = json.loads(result_file.read_text())
    assert status == 0 and result["success"], result["failure"]
    assert result["roles"] == {"L1": "cyan", "L2": "magenta"}, "the objects the script's instruction shook"
    assert result["outcome"] == "one_handed_done", "the left hand asked for the one-handed stacking"
    confirmed = [d for d in result["demonstrations"] if d["verdict"] == "remembered"]
    assert [(d["moved"], d["linked"]) for d in confirmed] == [("red", {"L1": "red", "L2": "green"}),
                                                              ("blue", {"L1": "blue", "L2": "yellow"})]
    assert "only 2 demonstrations" in result["requests"][-1]["reason"], "it asked for more"
