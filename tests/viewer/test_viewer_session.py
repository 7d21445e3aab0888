"""The learned session in the viewer, in-process: learning as it happened, the skill as learned so far,
the tracked path during the reproduction, the tutor model's body, and the replayed run file.

All on the real run of `short_lesson.toml --learn stacking` (the `short_lesson` fixture).
"""

import re

import numpy as np
import pytest

from tutelage.learning import SegmentationParams
from tutelage.viewer.learning import LearningPanel, SkillPainter, correlations
from tutelage.viewer.panels import View
from tutelage.viewer.run_record import load_run
from tutelage.viewer.tutor_painter import SEEN_OPACITY, UNSURE_OPACITY

pytestmark = pytest.mark.slow


def _text(html: str) -> str:
    return re.sub(r"\s+", " ", re.sub("<[^>]+>", " ", html))


def _learned(record) -> list[dict]:
    return [e for e in record.header["learning"] if e["kind"] == "learned"]


def test_the_learning_panel_follows_the_lesson(short_lesson):
    record, result = short_lesson.record, short_lesson.result
    first, second = _learned(record)
    panel = LearningPanel()

    def at(time: float) -> str:
        return _text(panel.render(View(record, record.sample(record.index_at(time)))))

    before = at(first["t"] - 0.5)
    assert "not a demonstration" in before and "remembered" not in before, "the shakes before it, not kept"
    assert "After each" not in before
    after_one = at(first["t"] + 0.1)
    assert "remembered as demonstration 1" in after_one and "demonstration 2" not in after_one
    assert "after 1" in after_one and result["requests"][0]["reason"] in after_one, "why it asks for more"
    assert "Pool after" not in after_one, "one demonstration ranks nothing"
    end = at(record.duration)
    assert "remembered as demonstration 2" in end and result["requests"][1]["reason"] in end
    space = result["selected_space"]
    assert f"{space} ({result['pool_scores'][space]:.1f})" in end and f"{result['metric_after_each'][1]:.2f}" in end
    assert f"{space} {result['pool_scores'][space]:.2f} selected" in end, "the selected space's bar, marked"
    for demonstration in result["demonstrations"]:
        assert f"{demonstration['start']:.2f}-{demonstration['end']:.2f} s" in end, "every segment with its times"


def test_the_skill_is_drawn_as_learned_and_the_path_while_it_is_reproduced(viewer_of, short_lesson):
    record = short_lesson.record
    viewer = viewer_of(record)
    skill, movement = viewer.skill_painter, viewer.painters[-1]
    viewer.show(_learned(record)[0]["t"] + 0.5)
    assert not skill.node.visible, "one demonstration: no skill yet"
    learned = _learned(record)[1]
    sample = viewer.show(learned["t"] + 0.5)
    assert skill.node.visible and skill.drawn is learned["skill"], "the skill of the second report"
    role, feature = learned["skill"]["frame_role"], learned["skill"]["frame_feature"]
    bound = sample.state["linked"][role]
    np.testing.assert_allclose(skill.node.position, sample.position(f"{bound}.{feature}"), atol=1e-6)
    assert not movement.node.visible, "no movement before the reproduction"

    (started,) = record.header["movements"]
    sample = viewer.show(started["t"] + 1.0)
    assert "reproduce" in sample.state["states"] and movement.node.visible and movement.shown is started
    np.testing.assert_allclose(movement.node.position, sample.position(started["frame"]), atol=1e-6)
    viewer.show(record.duration)
    assert not movement.node.visible, "back to observing: the path is gone"


def test_the_tutor_model_is_drawn_limb_by_limb_and_faded_where_unsure(viewer_of, short_lesson):
    record = short_lesson.record
    viewer = viewer_of(record)
    tutor = next(p for p in viewer.painters if type(p).__name__ == "TutorPainter")
    sample = viewer.show(30.0)
    np.testing.assert_allclose(tutor._frames["l_forearm"].position, sample.position("tutor_model/l_forearm"),
                               atol=1e-6)
    assert {handle.opacity for handle, _ in tutor._meshes} == {SEEN_OPACITY}, "the tracker sees the whole tutor"
    stale = record.header["tutor"]["stale"]
    unsure = type(sample)(sample.index, sample.time, sample.poses,
                          {**sample.state, "tutor_seen": {**sample.state["tutor_seen"], "left_hand": stale + 0.1}})
    tutor.show(record, unsure)
    faded = {part for handle, part in tutor._meshes if handle.opacity == UNSURE_OPACITY}
    assert faded == {"left_hand"}, "only the left arm, whose hand was not seen, is a guess"


def test_the_learned_sessions_run_file_replays_as_it_was_recorded(tmp_path, viewer_of, short_lesson):
    record = short_lesson.record
    again = load_run(record.save(tmp_path / "again.run.npz"))
    assert again.header == record.header and again.states == record.states
    viewer = viewer_of(again)
    panels = {panel.title: panel for panel in viewer.panels.panels}
    skill_state = next(t for t in again.header["chart_transitions"] if t["target"] == "one_handed_skill")
    viewer.show(skill_state["t"] + 0.5)
    assert "Learning" in {viewer.panels.panels[i].title for i in viewer.panels.folders}
    active = re.findall(r'data-state="([^"]+)" data-active="true"', panels["State chart"]._content)
    assert "one_handed_skill" in active and "reproduce" in active
    assert isinstance(viewer.skill_painter, SkillPainter) and viewer.skill_painter.node.visible


def test_the_segmentation_panel_shows_the_sessions_own_correlation(short_lesson):
    record, result = short_lesson.record, short_lesson.result
    times, f = correlations(record)
    assert all("correlation" in state for state in record.states), "the session's online segmentation, recorded"
    start = SegmentationParams().start_threshold
    for demonstration in result["demonstrations"]:
        pair = f"tutor {demonstration['hand'].replace('_', ' ')} ~ {demonstration['moved']}"
        during = (times > demonstration["start"] + 0.3) & (times < demonstration["end"] - 0.3)
        assert f[pair][during].max() >= start, f"{pair} is correlated while it moves, {demonstration['start']} s"
    assert max(values.max() for values in f.values()) <= 1.0
