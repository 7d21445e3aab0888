"""The learning views: f(t) along a recorded run, the pool's bars, the skill placed at its task frame."""

import numpy as np
import pytest

from tutelage.viewer.learning import PoolPanel, correlations, load_skill_source
from tutelage.learning.segmentation import SegmentationParams, threshold_segments
from tutelage.memory.skill_memory import SkillFileError, save_skill


def _between(record, start: str, end: str) -> tuple[float, float]:
    """Times [s] of the log lines containing `start` and `end`."""
    def at(text):
        line = next(line for line in record.header["log"] if text in line)
        return float(line[1:].split("s]")[0])

    return at(start), at(end)


def test_correlation_is_high_while_a_hand_carries_its_object(stacking_record):
    times, f = correlations(stacking_record)
    assert set(f) == {f"{side} hand ~ {obj}" for side in ("left", "right") for obj in ("red", "green")}
    lift_start, lift_end = _between(stacking_record, "start lift both", "done lift both")
    lifting = (times > lift_start + 0.2) & (times < lift_end - 0.2)
    assert f["left hand ~ red"][lifting].mean() > 0.8
    assert f["left hand ~ red"][times < 0.5].max() < 0.1, "at rest, away from the objects"
    params = SegmentationParams()
    hold_start, hold_end = _between(stacking_record, "start hold green in front", "done hold green in front")
    move_start, move_end = _between(stacking_record, "start move red.bottom", "done move red.bottom")
    cut = {pair: threshold_segments(times, values, params) for pair, values in f.items()}
    assert any(lift_start <= a < lift_end for a, _ in cut["left hand ~ red"])
    assert any(move_start <= a < move_end for a, _ in cut["left hand ~ red"])
    assert any(hold_start <= a < hold_end for a, _ in cut["right hand ~ green"])
    assert not cut["left hand ~ green"], "the left hand never moves green"


def test_pool_panel_marks_the_selected_space():
    skill = load_skill_source("synthetic:stacking", seed=0)
    html = PoolPanel(skill).render(None)
    assert skill.task_space == "L2.top@L1.bottom"
    assert html.count("<tr>") == 18 and "selected" in html
    first_row = html.split("<tr>")[1]
    assert skill.task_space in first_row and "selected" in first_row
    pouring = load_skill_source("synthetic:pouring", seed=0)
    html = PoolPanel(pouring).render(None)
    assert html.count("<tr>") == 20 and html.count(">selected<") == 2, "position and angle spaces"


def test_skill_sources(tmp_path):
    skill = load_skill_source("synthetic:stacking", seed=0)
    path = save_skill(skill, tmp_path / "stacking.skill.json")
    again = load_skill_source(str(path))
    np.testing.assert_array_equal(again.position.gmm.means, skill.position.gmm.means)
    with pytest.raises(ValueError, match="synthetic:stacking"):
        load_skill_source("synthetic:juggling")
    with pytest.raises(SkillFileError, match="nothing.skill.json"):
        load_skill_source(str(tmp_path / "nothing.skill.json"))
