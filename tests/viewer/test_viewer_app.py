"""The viewer in-process (no browser): what the scene and the panels show at chosen times, the port it serves."""

import re
import socket

import numpy as np
import pytest

from tutelage.viewer.app import Viewer
from tutelage.viewer.learning import load_skill_source
from tutelage.viewer.panels import draw_detections


def _folders(viewer) -> list[str]:
    return [viewer.panels.panels[i].title for i in sorted(viewer.panels.folders)]


def test_scene_follows_the_pom_and_the_body_schema(viewer_of, stacking_record):
    viewer = viewer_of(stacking_record)
    handles = viewer.painter.handles
    carry = next(i for i, s in enumerate(stacking_record.states) if s["held"] == {"left": "red", "right": "green"})
    sample = viewer.show(stacking_record.times[carry] + 0.5)
    np.testing.assert_allclose(handles["/objects/red"].position, sample.position("red"), atol=1e-6)
    np.testing.assert_allclose(handles["/robot/l_hand"].position, sample.position("l_hand"), atol=1e-6)
    np.testing.assert_allclose(handles["/camera"].wxyz, sample.poses["head_camera_optical"][3:], atol=1e-6)
    np.testing.assert_allclose(handles["/features/green/top"].position, sample.position("green.top"), atol=1e-6)
    assert handles["/schema/left"].visible and handles["/schema/left/label"].text == "left hand holds red"
    np.testing.assert_allclose(handles["/schema/left"].points[0], [sample.position("l_grasp"),
                                                                   sample.position("red.center")], atol=1e-5)
    assert handles["/objects/red/label"].text == "red · L1", "bound by the saliency; the schema names the holder"
    assert handles["/objects/green/label"].text == "green · L2" and handles["/objects/green/label"].visible
    assert handles["/objects/green/label"].position[2] > handles["/objects/red/label"].position[2], \
        "L2's label a rank above L1's"
    assert not handles["/features/red/top/label"].visible, "feature-point labels hidden by default"
    assert handles["/gaze/point"].visible, "the gaze task's target"
    viewer.show(stacking_record.duration)
    assert not handles["/schema/left"].visible and handles["/objects/red/label"].text == "red · L1"
    assert _folders(viewer) == ["Saliency", "Memory (POM)", "Active tasks", "Progress log", "Segmentation f(t)"]


def test_panels_of_the_mind_appear_with_their_data(viewer_of, mind_record):
    viewer = viewer_of(mind_record, skill=load_skill_source("synthetic:stacking"))
    sample = viewer.show(8.0)
    assert _folders(viewer) == ["Saliency", "Head camera", "Memory (POM)", "Active tasks",
                                "Progress log", "Task-space pool (eq. 8)", "Segmentation f(t)"]
    panels = {p.title: p for p in viewer.panels.panels}
    saliency = panels["Saliency"]._content
    assert saliency.index(">red<") < saliency.index(">green<") < saliency.index(">blue<")
    target = sample.state["attention"]["target"]
    assert "L1 = red, L2 = green" in saliency and f"on {target}" in saliency
    frame = mind_record.camera_at(sample.time)
    assert sample.time - 0.2 < frame.time <= sample.time, "the camera's last frame at the shown time"
    image = panels["Head camera"]._image.image
    np.testing.assert_array_equal(image, draw_detections(frame))
    labels = [d["label"] for d in frame.detections]
    assert labels == ["red", "green", "blue", "left_hand", "right_hand"]
    assert f"detected: {', '.join(labels)}" in panels["Head camera"]._caption.content
    for detection in frame.detections:  # each box's top edge is drawn over the session's frame
        x0, y0, width, _ = detection["bbox"]
        assert (image[y0, x0 : x0 + width] == (255, 255, 0)).all(), detection["label"]
    handles = viewer.painter.handles
    assert handles["/objects/red/label"].text == "red · L1" and handles["/objects/blue/label"].text == "blue"
    assert handles["/objects/red/label"].visible and not handles["/objects/blue/label"].visible, "blue is not linked"
    assert not handles["/gaze/point/label"].visible and not handles["/features/blue/top/label"].visible
    viewer.painter.show_all_object_labels(True)
    viewer.painter.show_feature_labels(True)
    assert handles["/objects/blue/label"].visible and handles["/objects/red/label"].visible
    assert handles["/gaze/point/label"].visible and handles["/features/blue/top/label"].text == "top"
    assert handles["/features/blue/top/label"].visible
    viewer.painter.show_all_object_labels(False)
    viewer.painter.show_feature_labels(False)
    assert not handles["/objects/blue/label"].visible and handles["/objects/red/label"].visible
    assert not handles["/features/blue/center/label"].visible
    np.testing.assert_allclose(handles["/gaze/point"].position, sample.position("gaze.point"), atol=1e-6)
    assert viewer.painter._texts["/gaze/point/label"] == f"gaze: {target}"
    tutor = viewer.painters[1]
    np.testing.assert_allclose(tutor._frames["head"].position, sample.position("tutor_model/head"), atol=1e-6)
    assert not handles["/tutor/bones"].visible and not handles["/tutor/tutor.head"].visible, \
        "the tutor model's body, not the stick figure of its nodes"
    # the skill L2.top@L1.bottom is drawn in L1's bottom frame, L1 = red
    np.testing.assert_allclose(viewer.skill_painter.node.position, sample.position("red.bottom"), atol=1e-6)
    assert "L1 = red" in viewer.skill_painter.label.text
    viewer.show(0.0)
    assert "Postures" not in _folders(viewer), "no posture event in these seconds"


def test_a_taken_port_is_reported():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        from tutelage.viewer.run_record import RunRecord

        viewer = Viewer(RunRecord("empty", {}, 20.0), port=port)
        try:
            assert viewer.port != port
            assert f"port {port} is taken: viser serves on port {viewer.port} instead" in viewer.address_message()
            assert viewer.url == f"http://127.0.0.1:{viewer.port}"
        finally:
            viewer.stop()


@pytest.mark.slow
def test_the_state_chart_panel_highlights_the_sessions_configuration_as_it_changes(viewer_of, reproduced_one_handed):
    reproduced, record = reproduced_one_handed
    viewer = viewer_of(record)
    panels = {p.title: p for p in viewer.panels.panels}

    def highlighted() -> list[str]:
        return re.findall(r'data-state="([^"]+)" data-active="true"', panels["State chart"]._content)

    entered = {tuple(entry["active"]): entry["t"] for entry in reproduced.chart}
    skill = next(active for active in entered if "one_handed_skill" in active)
    sample = viewer.show(entered[skill] + 0.2)
    assert "State chart" in _folders(viewer)
    assert sorted(highlighted()) == sorted(sample.state["states"]) and "one_handed_skill" in highlighted(), \
        "the active states of the session's own chart"
    assert "converged: one_handed_lift → one_handed_skill" in panels["State chart"]._content, "the last transitions"
    viewer.show(record.duration)
    assert sorted(highlighted()) == ["observing", "watching"], "done, the chart watches again"