"""The tutor's body as the robot perceives it: its tutor model, limb by limb, faded where unsure.

The record's `tutor` entry holds the visual geoms of the human model the robot fits
to the sensed head and hands (`tutelage.perception.tutor_model`), each with the sensed
part that places it; every sample holds the model's link poses ("tutor_model/FRAME")
and how long ago each part was last sensed (`tutor_seen`). A limb whose part has not
been seen for longer than the model's `stale` time is held where the model's posture
puts it, a guess: it is drawn faded. Scene tree: /tutor_model/FRAME/GEOM, and the label
/tutor_model/head/label.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from tutelage.viewer.meshes import parts_mesh
from tutelage.viewer.recorder import TUTOR_MODEL, part_from_document
from tutelage.viewer.run_record import RunRecord, Sample
from tutelage.viewer.scene import rgb255

SEEN_OPACITY = 0.95
UNSURE_OPACITY = 0.25
HEAD_LINK = "head"
"""The human model's head link, labelled "tutor"."""


class TutorPainter:
    """Draws the record's tutor model, once its `tutor` entry is there, and poses it from a sample."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._frames: dict[str, Any] = {}
        self._meshes: list[tuple[Any, str]] = []  # (handle, sensed part)
        self._opacity: dict[int, float] = {}
        self._stale = 0.0

    def show(self, record: RunRecord, sample: Sample) -> None:
        """Pose the model's links at `sample` and fade the limbs whose part is unsure; hidden before the model exists."""
        with record.lock:
            tutor = record.header.get("tutor")
        if tutor is None:
            return
        if not self._frames:
            self._build(tutor)
        for frame, handle in self._frames.items():
            vector = sample.poses.get(TUTOR_MODEL + frame)
            if vector is None:
                handle.visible = False
                continue
            handle.position, handle.wxyz = vector[:3], vector[3:]
            handle.visible = True
        seen = sample.state.get("tutor_seen", {})
        for handle, part in self._meshes:
            opacity = SEEN_OPACITY if seen.get(part, np.inf) <= self._stale else UNSURE_OPACITY
            if self._opacity.get(id(handle)) != opacity:
                handle.opacity = opacity
                self._opacity[id(handle)] = opacity

    def _build(self, tutor: dict[str, Any]) -> None:
        self._stale = float(tutor["stale"])
        for link in tutor["links"]:
            frame = link["frame"]
            if frame not in self._frames:
                self._frames[frame] = self.scene.add_frame(f"/tutor_model/{frame}", show_axes=False, visible=False)
            if frame == HEAD_LINK:
                self.scene.add_label(f"/tutor_model/{frame}/label", "tutor", position=(0.0, 0.0, 0.34),
                                     anchor="bottom-center")
            mesh = parts_mesh([part_from_document(p) for p in link["parts"]])
            handle = self.scene.add_mesh_simple(f"/tutor_model/{frame}/{link['name']}", mesh.vertices, mesh.faces,
                                                color=rgb255(link["rgba"]), opacity=SEEN_OPACITY)
            self._meshes.append((handle, link["part"]))
