"""The 3-D scene: what the robot believes, drawn in viser from a recorded sample.

Every pose comes from the sample (the POM's kinematic tree), every shape from the
run's header (the robot's model file, the object descriptions, the table). Scene
tree names:

    /static/NAME            predefined elements (the table)
    /robot/FRAME/GEOM       the robot's visual geoms, under their link frame
    /camera                 the head camera's view frustum (optical frame)
    /objects/NAME           an object: mesh and label (name and linked-object role)
    /features/NAME/POINT    its feature points (top, center, bottom) with labels
    /schema/SIDE            the body schema: a line from the hand to what it holds, labelled below the hand
    /gaze                   the gaze point and the ray from the camera to it
    /tutor/NODE, /tutor/bones   the tutor's nodes of the POM ("tutor.head", ...) and lines between them,
                            shown only for a run without the tutor model's body (`tutor_painter`)

Labels are kept few so that they stay readable: the labels of the linked objects and
of the held ones are always shown, stacked by rank so that near objects' labels do not
overlap; the other objects' labels, the feature points' and the gaze point's are
hidden until asked for (`show_all_object_labels`, `show_feature_labels`).
"""

from __future__ import annotations

import math
import threading
from typing import Any

import numpy as np
import viser

from tutelage.viewer.run_record import RunRecord, Sample
from tutelage.architecture.session import GAZE_NODE
from tutelage.viewer.meshes import parts_mesh
from tutelage.viewer.recorder import part_from_document

SKIN = (222, 173, 140)
GAZE = (200, 40, 200)
SCHEMA = (255, 150, 0)
FEATURE = (250, 220, 40)
TUTOR_RADII = {"tutor.head": 0.09, "tutor.left_hand": 0.045, "tutor.right_hand": 0.045}
TUTOR_SKELETON = [("tutor.head", "tutor.left_shoulder"), ("tutor.head", "tutor.right_shoulder"),
                  ("tutor.left_shoulder", "tutor.right_shoulder"), ("tutor.left_shoulder", "tutor.left_hand"),
                  ("tutor.right_shoulder", "tutor.right_hand")]
"""Lines drawn between the tutor's nodes of the POM when both exist (a stick figure)."""
LABEL_RISE = 0.05
"""Height [m] of an object's label above its top feature point."""
LABEL_STEP = 0.035
"""Height [m] an object's label rises per rank (L1, L2, ..., then held objects), so near ones do not overlap."""


def rgb255(rgba: list[float] | tuple[float, ...]) -> tuple[int, int, int]:
    """An RGBA colour with components in [0, 1] as an RGB triple of 0-255 integers."""
    return tuple(int(round(255 * float(c))) for c in rgba[:3])


def opacity(rgba: list[float] | tuple[float, ...]) -> float | None:
    """viser's opacity for an RGBA colour: None when opaque."""
    return None if float(rgba[3]) >= 1.0 else float(rgba[3])


def linked_roles(state: dict[str, Any]) -> dict[str, str]:
    """Object -> the linked objects bound to it ("L1", "L1/L2" ...) at a sample."""
    roles: dict[str, list[str]] = {}
    for role, name in sorted(state.get("linked", {}).items()):
        if name is not None:
            roles.setdefault(name, []).append(role)
    return {name: "/".join(r) for name, r in roles.items()}


def _mesh(scene: viser.SceneApi, name: str, parts: list[dict[str, Any]], rgba: list[float]) -> None:
    mesh = parts_mesh([part_from_document(p) for p in parts])
    scene.add_mesh_simple(name, mesh.vertices, mesh.faces, color=rgb255(rgba), opacity=opacity(rgba))


class ScenePainter:
    """Builds the scene from a record's header as it fills, and poses it from a sample."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self.handles: dict[str, Any] = {}
        self._placed: dict[str, np.ndarray] = {}
        self._texts: dict[str, str] = {}
        self._tutor_bones: list[tuple[str, str]] = []
        self._robot_built = False
        self._static_built = False
        self._label_base: dict[str, float] = {}  # object -> height of its label at rank 0
        self._label_height: dict[str, float] = {}
        self._ranked: list[str] = []  # the objects whose labels are always shown, by rank
        self._all_object_labels = False
        self._feature_labels = False
        self._lock = threading.Lock()  # the GUI's checkboxes call in from viser's threads

    def show(self, record: RunRecord, sample: Sample) -> None:
        """Draw `sample` of `record`: build what is new in the header, pose everything."""
        with record.lock:
            header = record.header
            robot, static = header["robot"], dict(header["static"])
            objects, parents = dict(header["objects"]), dict(header["parents"])
            body = header.get("tutor") is not None
        with self._lock:
            self._build(robot, static, objects, parents)
            self._pose_robot(robot, sample)
            self._pose_objects(objects, sample)
            self._pose_schema(robot, sample)
            self._pose_gaze(robot, sample)
            self._pose_tutor(parents, sample, body)

    def show_feature_labels(self, shown: bool) -> None:
        """Show or hide the labels of the feature points (top, center, bottom) and of the gaze point."""
        with self._lock:
            self._feature_labels = shown
            for key, handle in self.handles.items():
                if (key.startswith("/features/") and key.endswith("/label")) or key == "/gaze/point/label":
                    handle.visible = shown

    def show_all_object_labels(self, shown: bool) -> None:
        """Show every object's label, or (False) only the linked and held objects' labels."""
        with self._lock:
            self._all_object_labels = shown
            self._show_object_labels()

    # -- building ------------------------------------------------------------------------

    def _build(self, robot: dict | None, static: dict, objects: dict, parents: dict) -> None:
        scene = self.scene
        if not self._static_built and static:
            for name, element in static.items():
                pose = np.asarray(element["pose"])
                scene.add_frame(f"/static/{name}", show_axes=False, position=pose[:3, 3],
                                wxyz=viser.transforms.SO3.from_matrix(pose[:3, :3]).wxyz)
                _mesh(scene, f"/static/{name}/mesh", [element["part"]], [0.78, 0.66, 0.50, 1.0])
            self._static_built = True
        if robot is not None and not self._robot_built:
            for link in robot["links"]:
                frame = f"/robot/{link['frame']}"
                if frame not in self.handles:
                    self.handles[frame] = scene.add_frame(frame, show_axes=False)
                _mesh(scene, f"{frame}/{link['name']}", link["parts"], link["rgba"])
            camera = robot["camera"]
            self.handles["/camera"] = scene.add_camera_frustum(
                "/camera", fov=math.radians(camera["fovy_deg"]), aspect=camera["aspect"], scale=0.12,
                color=(70, 70, 90), thickness=0.003)
            for side in robot["hands"]:
                self.handles[f"/schema/{side}"] = scene.add_line_segments(
                    f"/schema/{side}", np.zeros((1, 2, 3)), SCHEMA, thickness=0.006, visible=False)
                self.handles[f"/schema/{side}/label"] = scene.add_label(
                    f"/schema/{side}_label", "", visible=False, font_screen_scale=0.8, anchor="top-center")
            self.handles["/gaze/point"] = scene.add_icosphere("/gaze/point", 0.015, GAZE, visible=False)
            self.handles["/gaze/point/label"] = scene.add_label(
                "/gaze/point/label", "gaze", position=(0.0, 0.0, 0.03), anchor="bottom-center", font_screen_scale=0.7,
                visible=self._feature_labels)
            self.handles["/gaze/ray"] = scene.add_line_segments(
                "/gaze/ray", np.zeros((1, 2, 3)), GAZE, thickness=0.002, visible=False)
            self._robot_built = True
        for name, document in objects.items():
            if f"/objects/{name}" in self.handles:
                continue
            self.handles[f"/objects/{name}"] = scene.add_frame(f"/objects/{name}", show_axes=False, visible=False)
            _mesh(scene, f"/objects/{name}/mesh", document["parts"], document["rgba"])
            self._label_base[name] = max(p[2] for p in document["feature_points"].values()) + LABEL_RISE
            self._label_height[name] = self._label_base[name]
            self.handles[f"/objects/{name}/label"] = scene.add_label(
                f"/objects/{name}/label", name, position=(0.0, 0.0, self._label_base[name]), anchor="bottom-center",
                visible=self._all_object_labels)
            for point in document["feature_points"]:
                node = f"/features/{name}/{point}"
                self.handles[node] = scene.add_icosphere(node, 0.006, FEATURE, visible=False)
                self.handles[f"{node}/label"] = scene.add_label(
                    f"{node}/label", point, position=(0.012, 0.0, 0.0), anchor="center-left", font_screen_scale=0.6,
                    visible=self._feature_labels)
        new_tutor = [n for n in parents if f"/tutor/{n}" not in self.handles]
        for node in new_tutor:
            self.handles[f"/tutor/{node}"] = scene.add_icosphere(
                f"/tutor/{node}", TUTOR_RADII.get(node, 0.025), SKIN, visible=False)
            if node == "tutor.head":
                scene.add_label(f"/tutor/{node}/label", "tutor", position=(0.0, 0.0, 0.12), anchor="bottom-center")
        if new_tutor:
            self._tutor_bones = [(a, b) for a, b in TUTOR_SKELETON if a in parents and b in parents] + [
                (n, p) for n, p in parents.items() if p in parents]
            if self._tutor_bones:
                self.handles["/tutor/bones"] = scene.add_line_segments(
                    "/tutor/bones", np.zeros((len(self._tutor_bones), 2, 3)), SKIN, thickness=0.02, visible=False)
                self._placed.pop("/tutor/bones", None)

    # -- posing --------------------------------------------------------------------------

    def _show(self, key: str, value: np.ndarray | None, assign: str) -> None:
        """Set attribute `assign` of handle `key` to `value` if it changed, and show it; hide it for None."""
        handle = self.handles[key]
        if value is None:
            if handle.visible:
                handle.visible = False
            return
        last = self._placed.get(key)
        if last is None or last.shape != value.shape or not np.allclose(last, value, atol=1e-5):
            if assign == "pose":
                handle.position, handle.wxyz = value[:3], value[3:]
            else:
                setattr(handle, assign, value.astype(np.float32))
            self._placed[key] = value
        if not handle.visible:
            handle.visible = True

    def _place(self, key: str, vector: np.ndarray | None) -> None:
        """Pose handle `key` at a (7,) position + quaternion (w, x, y, z), or hide it for None."""
        self._show(key, vector, "pose")

    def _segments(self, key: str, points: np.ndarray | None) -> None:
        """Show line segments (n, 2, 3) at handle `key`, or hide it for None."""
        self._show(key, points, "points")

    def _text(self, key: str, text: str) -> None:
        if self._texts.get(key) != text:
            self.handles[key].text = text
            self._texts[key] = text

    def _pose_robot(self, robot: dict | None, sample: Sample) -> None:
        if robot is None:
            return
        for link in robot["links"]:
            self._place(f"/robot/{link['frame']}", sample.poses.get(link["frame"]))
        self._place("/camera", sample.poses.get(robot["camera"]["frame"]))

    def _pose_objects(self, objects: dict, sample: Sample) -> None:
        roles = linked_roles(sample.state)
        held = [obj for _, obj in sorted(sample.state.get("held", {}).items()) if obj and obj not in roles]
        self._ranked = sorted(roles, key=roles.__getitem__) + list(dict.fromkeys(held))
        for name, document in objects.items():
            self._place(f"/objects/{name}", sample.poses.get(name))
            self._text(f"/objects/{name}/label", f"{name} · {roles[name]}" if name in roles else name)
            for point in document["feature_points"]:
                self._place(f"/features/{name}/{point}", sample.poses.get(f"{name}.{point}"))
        self._show_object_labels()

    def _show_object_labels(self) -> None:
        """The ranked objects' labels, each `LABEL_STEP` above the last; the others' at rank 0 if all are shown."""
        for name, base in self._label_base.items():
            handle = self.handles[f"/objects/{name}/label"]
            height = base + LABEL_STEP * (self._ranked.index(name) if name in self._ranked else 0)
            if height != self._label_height[name]:
                handle.position = (0.0, 0.0, height)
                self._label_height[name] = height
            shown = name in self._ranked or self._all_object_labels
            if handle.visible != shown:
                handle.visible = shown

    def _pose_schema(self, robot: dict | None, sample: Sample) -> None:
        if robot is None:
            return
        for side, grasp_frame in robot["hands"].items():
            held = sample.state.get("held", {}).get(side)
            hand = sample.position(grasp_frame)
            target = sample.position(f"{held}.center") if held else None
            if hand is None or target is None:
                self._segments(f"/schema/{side}", None)
                self._place(f"/schema/{side}/label", None)
                continue
            self._segments(f"/schema/{side}", np.array([[hand, target]]))
            # below the hand, clear of the labels above the objects
            self._place(f"/schema/{side}/label", np.concatenate([hand - [0, 0, 0.05], [1, 0, 0, 0]]))
            self._text(f"/schema/{side}/label", f"{side} hand holds {held}")

    def _pose_gaze(self, robot: dict | None, sample: Sample) -> None:
        """Where the head looks: the gaze task's target frame, else the attention's gaze point (eq. 2)."""
        if robot is None:
            return
        attention = sample.state.get("attention") or {}
        task_target = sample.state.get("gaze")
        point = sample.position(task_target) if task_target else None
        if point is None and attention.get("gaze_point") is not None:
            point = np.asarray(attention["gaze_point"], dtype=float)
        camera = sample.position(robot["camera"]["frame"])
        if point is None or camera is None:
            self._place("/gaze/point", None)
            self._segments("/gaze/ray", None)
            return
        self._place("/gaze/point", np.concatenate([point, [1.0, 0.0, 0.0, 0.0]]))
        self._segments("/gaze/ray", np.array([[camera, point]]))
        on = attention.get("target") if task_target in (None, GAZE_NODE) else task_target
        self._text("/gaze/point/label", f"gaze: {on}" if on else "gaze")

    def _pose_tutor(self, parents: dict, sample: Sample, body: bool) -> None:
        """The stick figure of the POM's tutor nodes; hidden where the tutor model's body is drawn
        (`tutor_painter`), whose links these nodes are points of."""
        for node in parents:
            self._place(f"/tutor/{node}", None if body else sample.poses.get(node))
        if self._tutor_bones:
            ends = [(sample.position(a), sample.position(b)) for a, b in self._tutor_bones]
            present = not body and all(a is not None and b is not None for a, b in ends)
            self._segments("/tutor/bones", np.array(ends) if present else None)

