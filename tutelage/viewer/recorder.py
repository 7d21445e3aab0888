"""The run recorder: a session observer that samples the robot's mind into a `RunRecord`.

Everything comes from the robot's side of the loop: frame poses from the Persistent
Object Memory's kinematic tree, object descriptions and the body schema from the POM,
the active tasks from the controller, progress lines from the context, the robot's
shapes from its model file. Parts of the mind that a session may or may not have are
read when present (`getattr`), so the recorder works with any session:

- `session.perception.saliency`: `values` {object: saliency} and the sorted `ranking`;
- `session.perception.attention`: the `gaze_point` of eq. (2), world (3,), and the
  `target` that dominates it;
- `pom.linked`: the linked objects {"L1": object or None, ...};
- `session.postures`: (time [s], posture) events;
- `session.perception.objects.last_frame`: the head camera's latest processed frame
  (`tutelage.perception.head_camera.CameraFrame`: `time` [s], `rgb` (H, W, 3) uint8,
  `detections` with `label`, `bbox` (u, v, width, height) and `centroid` (u, v) px);
- `session.active_states`: the active configuration of the state chart driving the
  session (state ids, root to leaf), None when no chart drives it.

- `session.perception.tutor_model`: the robot's model of the tutor (the human kinematics
  fitted to the sensed head and hands), recorded link by link, with how long ago each
  sensed part was last seen (`pom.tutor_percepts`);
- `session.interactive`: the interactive session driving the run, if one does: its chart,
  learning and learned movements (`tutelage.viewer.learning_record`).

The tutor also enters as the POM's tree nodes "tutor.*" (head, hands, shoulders, as the
tutor model writes them), recorded like every other node.
"""

from __future__ import annotations

import re
from typing import Any

import cv2
import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from tutelage.viewer.learning_record import SessionLog
from tutelage.viewer.run_record import RecordedFrame, RunRecord
from tutelage.description.objects import ObjectDescription, Part
from tutelage.description.robot import RobotDescription
from tutelage.description.shapes import from_coal, shape_from_size
from tutelage.description.tutor import TutorDescription

GAZE_TASK = re.compile(r"^gaze\((?P<camera>[^>]+)->(?P<target>.+)\)$")
TUTOR_PREFIX = "tutor."
TUTOR_MODEL = "tutor_model/"
"""Prefix of the recorded frames of the robot's tutor model ("tutor_model/l_forearm")."""


def part_document(part: Part) -> dict[str, Any]:
    """A part as the run file's PART object."""
    return {"shape": part.shape.kind, "size": list(part.shape.size), "pos": list(part.pos), "quat": list(part.quat)}


def part_from_document(document: dict[str, Any]) -> Part:
    """The part of a run file's PART object."""
    shape = shape_from_size(document["shape"], document["size"], "run file PART")
    return Part(shape, tuple(document["pos"]), tuple(document["quat"]))


def _part_of(geometry: Any, placement: pin.SE3) -> Part:
    """A Pinocchio (coal) primitive at `placement` in its frame as a `Part`."""
    pos = tuple(float(c) for c in placement.translation)
    quat = tuple(float(c) for c in Rotation.from_matrix(placement.rotation).as_quat(scalar_first=True))
    return Part(from_coal(geometry), pos, quat)


def link_shapes(description: RobotDescription | TutorDescription) -> list[dict[str, Any]]:
    """The visual geoms of the robot's model file, each in the frame of the body carrying it.

    Read by Pinocchio from the same file the world and the mind load. Returns the run
    file's `robot.links` entries: {"frame", "name", "parts": [PART], "rgba"}.
    """
    path = str(description.mjcf_path)
    model = pin.buildModelFromMJCF(path)
    geometry = pin.buildGeomFromMJCF(model, path, pin.GeometryType.VISUAL)
    links = []
    for geom in geometry.geometryObjects:
        frame = model.frames[geom.parentFrame]
        local = frame.placement.inverse() * geom.placement
        links.append({
            "frame": frame.name,
            "name": geom.name,
            "parts": [part_document(_part_of(geom.geometry, local))],
            "rgba": [float(c) for c in geom.meshColor],
        })
    return links


def tutor_document(description: TutorDescription, stale: float) -> dict[str, Any]:
    """The run file's `tutor` entry: the human model's visual geoms, each with the sensed part that places it.

    A link moved by an arm's joints is placed by that arm's hand percepts, every other
    link (legs, trunk, head) by the head's. `stale` [s]: a part not seen for longer no
    longer drives the model.
    """
    model = pin.buildModelFromMJCF(str(description.mjcf_path))
    arm_of = {joint: f"{side}_hand" for side, arm in description.arms.items() for joint in arm.joints}
    links = link_shapes(description)
    for link in links:
        joint = model.names[model.frames[model.getFrameId(link["frame"])].parentJoint]
        link["part"] = arm_of.get(joint, "head")
    return {"model": description.mjcf_path.name, "stale": float(stale), "links": links}


def object_document(description: ObjectDescription) -> dict[str, Any]:
    """An object's description as the run file's `objects` entry."""
    return {
        "kind": description.kind,
        "parts": [part_document(p) for p in description.parts],
        "rgba": list(description.rgba),
        "feature_points": {k: [float(c) for c in v] for k, v in description.feature_points.items()},
    }


def object_from_document(name: str, document: dict[str, Any]) -> ObjectDescription:
    """The shape of a run file's `objects` entry as an object description (no mass, no grasp)."""
    return ObjectDescription(
        name=name,
        kind=document["kind"],
        parts=tuple(part_from_document(p) for p in document["parts"]),
        rgba=tuple(document["rgba"]),
        mass=0.0,
        feature_points={k: np.asarray(v, dtype=float) for k, v in document["feature_points"].items()},
        grasp=None,
    )


def gaze_target(task_names: list[str]) -> str | None:
    """The frame the active gaze task `gaze(CAMERA->FRAME)` aims at, or None."""
    for name in task_names:
        match = GAZE_TASK.match(name)
        if match:
            return match.group("target")
    return None


def _attention(saliency: Any, attention: Any) -> dict[str, Any]:
    """The run file's `attention` entry from a saliency mechanism and/or a gaze-point attention."""
    out: dict[str, Any] = {"saliency": {}, "ranking": [], "gaze_point": None, "target": None}
    if saliency is not None:
        out["saliency"] = {str(k): round(float(v), 4) for k, v in saliency.values.items()}
        out["ranking"] = [str(n) for n in saliency.ranking]
    if attention is not None:
        out["gaze_point"] = [float(c) for c in np.asarray(attention.gaze_point).reshape(3)]
        out["target"] = None if attention.target is None else str(attention.target)
    return out


def _detection(detection: Any) -> dict[str, Any]:
    return {
        "label": str(detection.label),
        "bbox": [int(c) for c in detection.bbox],
        "centroid": [float(c) for c in detection.centroid],
    }


class RunRecorder:
    """Samples a session at `rate_hz` (and its camera at `camera_rate_hz`) into `self.record`.

    Add it to `session.observers` (or pass it to a scenario's runner); call `finish`
    when the run is over.
    """

    def __init__(
        self, scenario: str, options: dict[str, Any], rate_hz: float = 20.0, camera_rate_hz: float = 5.0
    ) -> None:
        if rate_hz <= 0 or camera_rate_hz <= 0:
            raise ValueError(f"recording rates must be positive, got {rate_hz} and {camera_rate_hz} Hz")
        self.record = RunRecord(scenario, options, rate_hz)
        self.period = 1.0 / rate_hz
        self.camera_period = 1.0 / camera_rate_hz
        self._next_time: float | None = None
        self._next_camera = -np.inf
        self._session: Any = None
        self._session_log = SessionLog()

    def __call__(self, session: Any) -> None:
        """The observer: records a sample when a recording period has passed."""
        self._session = session
        now = session.ctx.time
        if self._next_time is None or now >= self._next_time - 1e-9:
            self.capture(session)
            self._next_time = now + self.period
        self._capture_camera(session)

    def finish(self, result: dict[str, Any] | None = None) -> None:
        """Record the final state of the session observed last (if newer than the last sample) and the result.

        The recorder then lets go of the session, so that it can be freed.
        """
        session, self._session = self._session, None
        if session is not None and session.ctx.time > self.record.duration:
            self.capture(session)
        with self.record.lock:
            self.record.header["result"] = result

    def capture(self, session: Any) -> None:
        """Record one sample of the session now."""
        pom = session.pom
        header = self.record.header
        with self.record.lock:
            if header["robot"] is None:
                header["robot"] = self._robot(pom.robot.description)
                header["static"] = {
                    name: {"part": part_document(e.part), "pose": np.asarray(e.pose).tolist()}
                    for name, e in pom.static.items()
                }
            for name, record in pom.objects.items():
                if name not in header["objects"]:
                    header["objects"][name] = object_document(record.description)
            for name, node in pom.tree.nodes.items():
                if name.startswith(TUTOR_PREFIX) and name not in header["parents"]:
                    header["parents"][name] = node.parent
            header["log"].extend(session.ctx.log[len(header["log"]) :])
            postures = getattr(session, "postures", None) or []
            header["postures"].extend([float(t), str(p)] for t, p in postures[len(header["postures"]) :])
            interactive = getattr(session, "interactive", None)
            if interactive is not None:
                self._session_log.update(interactive, header, session.ctx.time)
            model = self._tutor_model(session)
            if model is not None and header["tutor"] is None:
                header["tutor"] = tutor_document(model.description, model.stale)
        frames = self._robot_frames() + list(pom.tree.nodes)
        poses = [pom.pose(name) for name in frames]
        if model is not None and model.base is not None:
            links = dict.fromkeys(link["frame"] for link in header["tutor"]["links"])
            frames += [TUTOR_MODEL + frame for frame in links]
            poses += [model.base @ model.kinematics.tree.pose(frame) for frame in links]
        self.record.add_sample(session.ctx.time, frames, np.array(poses), self._state(session))

    @staticmethod
    def _tutor_model(session: Any) -> Any:
        return getattr(getattr(session, "perception", None), "tutor_model", None)

    def _robot(self, description: RobotDescription) -> dict[str, Any]:
        head = description.head
        return {
            "model": description.mjcf_path.name,
            "links": link_shapes(description),
            "camera": {"frame": head.optical_frame, "fovy_deg": head.fovy_deg, "aspect": 4.0 / 3.0},
            "hands": {side: hand.grasp_frame for side, hand in description.hands.items()},
        }

    def _robot_frames(self) -> list[str]:
        robot = self.record.header["robot"]
        frames = dict.fromkeys(link["frame"] for link in robot["links"])
        frames[robot["camera"]["frame"]] = None
        frames.update(dict.fromkeys(robot["hands"].values()))
        return list(frames)

    def _state(self, session: Any) -> dict[str, Any]:
        pom = session.pom
        tasks = session.controller.names()
        state: dict[str, Any] = {
            "held": {side: pom.held_by(side) for side in pom.robot.description.hands},
            "tasks": tasks,
            "gaze": gaze_target(tasks),
            "log": len(self.record.header["log"]),
            "confidence": {name: round(pom.confidence(name), 4) for name in pom.objects},
        }
        perception = getattr(session, "perception", None)
        saliency, attention = getattr(perception, "saliency", None), getattr(perception, "attention", None)
        if saliency is not None or attention is not None:
            state["attention"] = _attention(saliency, attention)
        linked = getattr(pom, "linked", None)
        if linked:
            state["linked"] = {str(k): (None if v is None else str(v)) for k, v in dict(linked).items()}
        active_states = getattr(session, "active_states", None)
        if active_states is not None:
            state["states"] = [str(s) for s in active_states]
        interactive = getattr(session, "interactive", None)
        if interactive is not None:
            state |= self._session_log.sample_state(interactive)
        if self._tutor_model(session) is not None:
            now = session.ctx.time
            state["tutor_seen"] = {part: round(now - percept.time, 3) for part, percept in pom.tutor_percepts.items()}
        return state

    def _capture_camera(self, session: Any) -> None:
        frame = getattr(getattr(getattr(session, "perception", None), "objects", None), "last_frame", None)
        if frame is None or frame.time < self._next_camera - 1e-9:
            return
        if self.record.camera and frame.time <= self.record.camera[-1].time:
            return
        image = np.asarray(frame.rgb, dtype=np.uint8)
        ok, jpeg = cv2.imencode(".jpg", image[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, 85])
        if not ok:
            raise ValueError(f"could not encode the camera frame at {frame.time} s, shape {image.shape}")
        with self.record.lock:
            self.record.header["robot"]["camera"]["aspect"] = image.shape[1] / image.shape[0]
        self.record.add_camera(RecordedFrame(float(frame.time), jpeg.tobytes(), [_detection(d) for d in frame.detections]))
        self._next_camera = frame.time + self.camera_period
