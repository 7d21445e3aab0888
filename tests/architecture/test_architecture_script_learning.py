"""`tutelage run FILE.toml --learn stacking`: a user's own tutor script teaches the robot, which then stacks.

The run (the `short_lesson` fixture) is recorded (`--record`), and the run file must
hold what the viewer shows of the session: the chart and its transitions, the learning
as it happened, the learned movement, the robot's model of the tutor; the same as the
result says.
"""

import numpy as np
import pytest

from tutelage.learning.task_space_pool import TaskSpace


@pytest.mark.slow
def test_a_users_script_of_two_demonstrations_teaches_the_stacking_and_the_robot_stacks_what_it_asks(short_lesson):
    status, result = short_lesson.status, short_lesson.result
    assert status == 0 and result["success"], result["failure"]
    assert result["roles"] == {"L1": "cyan", "L2": "magenta"}, "the objects the script's instruction shook"
    assert result["outcome"] == "one_handed_done", "the left hand asked for the one-handed stacking"
    confirmed = [d for d in result["demonstrations"] if d["verdict"] == "remembered"]
    assert [(d["moved"], d["linked"]) for d in confirmed] == [("red", {"L1": "red", "L2": "green"}),
                                                              ("blue", {"L1": "blue", "L2": "yellow"})]
    assert "only 2 demonstrations" in result["requests"][-1]["reason"], "it asked for more"

    header = short_lesson.record.header
    assert header["chart"]["states"][0]["id"] == "observing" and header["chart"]["transitions"], "the chart's shape"
    entered = [(t["source"], t["target"]) for t in header["chart_transitions"]]
    assert ("watching", "segmenting") in entered and ("confirm", "learn") in entered and \
        ("watching", "one_handed") in entered, "the transitions it took"
    recorded = [(e["t"], e["active"]) for e in result["chart"]]
    assert [t["t"] for t in header["chart_transitions"]][-1] == pytest.approx(recorded[-1][0], abs=1e-3)
    events = header["learning"]
    segments = [e for e in events if e["kind"] == "segment"]
    verdicts = {e["index"]: e["verdict"] for e in events if e["kind"] == "verdict"}
    assert [(s["start"], s["end"], s["moved"]) for s in segments] == [
        (d["start"], d["end"], d["moved"]) for d in result["demonstrations"]], "every segment, with its times"
    assert [verdicts[s["index"]] for s in segments] == [d["verdict"] for d in result["demonstrations"]]
    learned = [e for e in events if e["kind"] == "learned"]
    assert [e["metric"] for e in learned] == result["metric_after_each"]
    assert [e["request"] for e in learned] == [r["reason"] for r in result["requests"]]
    assert learned[-1]["ranking"] == result["pool_scores"] and learned[-1]["skill"]["task_space"] == result["selected_space"]
    skill = learned[-1]["skill"]
    assert np.asarray(skill["means"]).shape == (len(skill["covariances"]), 3)
    (movement,) = header["movements"]
    space = TaskSpace.parse(result["selected_space"])
    assert movement["task_space"] == space.name
    assert movement["frame"] == f"{result['roles'][space.frame_object]}.{space.frame_feature}", "the path's frame"
    assert np.asarray(movement["path"]).shape[1] == 3 and movement["optimised"] is None
    parts = {link["part"] for link in header["tutor"]["links"]}
    assert parts == {"head", "left_hand", "right_hand"}, "each limb of the tutor model with the part placing it"
    assert any(f.startswith("tutor_model/l_forearm") for f in header["frames"])
