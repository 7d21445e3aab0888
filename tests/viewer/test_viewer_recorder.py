"""The recorder samples the robot's mind: rate, POM frames, body schema, gaze, log, and what is present of the rest."""

import numpy as np
import pinocchio as pin

from tutelage.viewer.recorder import gaze_target, link_shapes
from tutelage.description.robot import builtin_humanoid
from tutelage.memory.pom import PersistentObjectMemory


def test_recorded_at_twenty_hertz_with_the_pom_frames(stacking_record):
    record = stacking_record
    steps = np.diff(record.times)
    assert np.allclose(steps[:-1], 0.05, atol=0.011), "one sample per 50 ms of simulated time"
    assert record.header["result"]["success"] is True
    frames = set(record.header["frames"])
    assert {"torso", "l_hand", "r_hand", "head_camera_optical", "l_grasp", "r_grasp", "table"} <= frames
    assert {f"{o}.{p}" for o in ("red", "green") for p in ("top", "center", "bottom")} <= frames
    assert set(record.header["objects"]) == {"red", "green"}
    assert record.header["objects"]["red"]["feature_points"]["top"] == [0.0, 0.0, 0.08]
    assert set(record.states[0]["attention"]["saliency"]) == {"red", "green"}, "the session's saliency"
    assert not record.camera and not record.header["postures"] and not record.header["parents"], "no tutor, no camera"
    assert "states" not in record.states[0], "the scripted run has no state chart"


def test_body_schema_gaze_and_log_follow_the_run(stacking_record):
    record = stacking_record
    held = [s["held"] for s in record.states]
    assert held[0] == {"left": None, "right": None} and held[-1] == {"left": None, "right": None}
    assert {"left": "red", "right": "green"} in held
    gazes = {s["gaze"] for s in record.states}
    assert {"red", "green"} <= gazes
    assert record.log_until(len(record) - 1) == record.header["log"]
    assert any("done grasp both" in line for line in record.header["log"])
    counts = [s["log"] for s in record.states]
    assert counts == sorted(counts), "the log only grows"


def test_the_mind_parts_are_recorded_when_present(mind_record):
    first, last = mind_record.states[0], mind_record.states[-1]
    assert last["linked"] == {"L1": "red", "L2": "green"}
    assert last["attention"]["ranking"][0] == "red"
    assert last["attention"]["saliency"]["red"] > first["attention"]["saliency"]["red"], "the tap made red salient"
    assert last["gaze"] == "gaze.point", "the head follows the attention's gaze point"
    assert isinstance(last["attention"]["target"], str)
    np.testing.assert_allclose(mind_record.sample(-1).position("gaze.point"), last["attention"]["gaze_point"], atol=1e-6)
    assert set(mind_record.header["parents"]) == {f"tutor.{p}" for p in ("head", "left_hand", "right_hand",
                                                                        "left_shoulder", "right_shoulder")}
    assert all("states" not in state for state in mind_record.states), "the attention run has no state chart"


JPEG_MEAN_ERROR = 3.0
"""Mean absolute difference [levels of 255] allowed between a frame and its JPEG (quality 85)."""


def test_the_head_cameras_frames_are_recorded_at_five_hertz_with_their_detections(mind_run):
    record = mind_run.record
    times = [c.time for c in record.camera]
    assert len(times) == 46, "0 to 9 s of the 10 Hz camera, every other frame"
    assert np.allclose(np.diff(times), 0.2, atol=0.011), "camera frames at 5 Hz"
    for recorded in record.camera:
        frame = mind_run.frames[recorded.time]
        assert recorded.detections == [
            {"label": d.label, "bbox": [int(c) for c in d.bbox], "centroid": [float(c) for c in d.centroid]}
            for d in frame.detections
        ]
        image = recorded.image()
        assert image.shape == frame.rgb.shape == (240, 320, 3)
        assert np.abs(image.astype(int) - frame.rgb).mean() < JPEG_MEAN_ERROR, recorded.time
    assert record.header["robot"]["camera"]["aspect"] == 320 / 240
    labels = {d["label"] for c in record.camera for d in c.detections}
    assert labels == {"red", "green", "blue", "head", "left_hand", "right_hand"}


def test_gaze_target_reads_the_gaze_task_name():
    assert gaze_target(["red.bottom@green.top", "gaze(head_camera_optical->green)"]) == "green"
    assert gaze_target(["gaze(head_camera_optical->tutor.head)"]) == "tutor.head"
    assert gaze_target(["rest posture"]) is None


def test_link_shapes_posed_from_the_pom_match_pinocchio_geometry():
    """Every visual geom of the model file, placed by its frame's POM pose, sits where Pinocchio puts it."""
    description = builtin_humanoid()
    pom = PersistentObjectMemory(description, known_objects={})
    rng = np.random.default_rng(1)
    q = rng.uniform(pom.robot.lower, pom.robot.upper)
    pom.set_joint_positions(q, 0.0)
    model = pin.buildModelFromMJCF(str(description.mjcf_path))
    data = model.createData()
    geometry = pin.buildGeomFromMJCF(model, str(description.mjcf_path), pin.GeometryType.VISUAL)
    geometry_data = pin.GeometryData(geometry)
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geometry, geometry_data)
    links = link_shapes(description)
    assert len(links) == geometry.ngeoms > 10
    for link, placement in zip(links, geometry_data.oMg, strict=True):
        part = link["parts"][0]
        local = np.eye(4)
        local[:3, 3] = part["pos"]
        local[:3, :3] = pin.Quaternion(part["quat"][0], *part["quat"][1:]).toRotationMatrix()
        np.testing.assert_allclose(pom.pose(link["frame"]) @ local, placement.homogeneous, atol=1e-9)
    shapes = {link["name"]: link["parts"][0]["shape"] for link in links}
    assert shapes["head"] == "sphere" and shapes["l_upper_arm"] == "capsule" and shapes["pedestal"] == "cylinder"
    assert shapes["l_palm"] == "box"
