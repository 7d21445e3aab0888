"""What the robot learns, in the viewer: the learned skill in the scene, the pool's scores, f(t).

- `SkillPainter` draws a `LearnedSkill` in its task frame: the spatial marginals of
  the GMM's components as 1-sigma ellipsoids (coloured from early, blue, to late,
  orange) and the GMR mean with its 1-sigma envelope. The frame is the feature-point
  frame of the object linked in the skill's `frame` role (e.g. "green.top" for
  "L1.bottom@L2.top" with L2 = green); while no object is bound to that role the
  skill is drawn at the table's top centre.
- `PoolPanel`: the consistency score (eq. 8) of every task space of the pool as
  bars, the selected one marked (the paper's Fig. 11 and 14).
- `SegmentationPanel`: the hand-object correlation f(t) of eqs. (3)-(7) along the
  recorded run for every hand and object, with the start and end thresholds, and
  the segments it cuts: the tutor's hands when the POM has them, else the robot's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from tutelage.viewer.run_record import RunRecord, Sample, pose_matrix
from tutelage.viewer.meshes import ellipsoid_mesh, tube_mesh
from tutelage.viewer.panels import HtmlPanel, Panel, View, bars_html
from tutelage.viewer.recorder import object_from_document
from tutelage.learning import BodyTrack, LearnedSkill, SegmentationParams, learn_skill
from tutelage.learning.segmentation import hand_object_correlation, threshold_segments
from tutelage.description.shapes import Shape, Sphere
from tutelage.learning.task_space_pool import TaskSpace

EARLY, LATE = np.array([40, 90, 220]), np.array([240, 140, 30])
HAND_RADIUS = 0.04  # m, the sphere standing for a hand in the segmentation
TUTOR_HANDS = {"tutor left hand": "tutor.left_hand", "tutor right hand": "tutor.right_hand"}
SYNTHETIC = ("stacking", "pouring")


def load_skill_source(source: str, seed: int = 0) -> LearnedSkill:
    """A skill file (`NAME.skill.json`), or `synthetic:stacking` / `synthetic:pouring`: a skill
    learned here from five seeded synthesised demonstrations (`tutelage.learning.synthetic`)."""
    if source.startswith("synthetic:"):
        from tutelage.learning import synthetic

        task = source.split(":", 1)[1]
        if task not in SYNTHETIC:
            raise ValueError(f"--skill {source}: synthesised skills are {[f'synthetic:{t}' for t in SYNTHETIC]}")
        make = synthetic.stacking_demonstrations if task == "stacking" else synthetic.pouring_demonstrations
        return learn_skill(make(5, np.random.default_rng(seed)), name=task, seed=seed, include_angle=task == "pouring")
    from tutelage.memory.skill_memory import load_skill

    return load_skill(source)


def _time_color(fraction: float) -> tuple[int, int, int]:
    return tuple(int(c) for c in EARLY + (LATE - EARLY) * float(np.clip(fraction, 0.0, 1.0)))


class SkillPainter:
    """Draws a skill's GMM and GMR under the scene node /skill, posed at its task frame."""

    def __init__(self, scene: viser.SceneApi, skill: LearnedSkill) -> None:
        self.skill = skill
        self.space = TaskSpace.parse(skill.task_space)
        self.node = scene.add_frame("/skill", show_axes=True, axes_length=0.05, axes_radius=0.002)
        gmm = skill.position.gmm
        for k in range(gmm.n_components):
            mesh = ellipsoid_mesh(gmm.means[k, 1:], gmm.covariances[k, 1:, 1:])
            scene.add_mesh_simple(f"/skill/gaussian_{k}", mesh.vertices, mesh.faces,
                                  color=_time_color(gmm.means[k, 0] / skill.duration), opacity=0.35)
        series = skill.reproduce()
        colors = np.array([_time_color(f) for f in np.linspace(0.0, 1.0, len(series.means) - 1)], dtype=np.uint8)
        scene.add_line_segments("/skill/mean", np.stack([series.means[:-1], series.means[1:]], axis=1),
                                np.repeat(colors[:, None, :], 2, axis=1), thickness=0.004)
        tube = tube_mesh(series.means, series.covariances)
        scene.add_mesh_simple("/skill/envelope", tube.vertices, tube.faces, color=(120, 170, 230), opacity=0.2,
                              side="double")
        self.label = scene.add_label("/skill/label", "", position=(0.0, 0.0, -0.03), anchor="top-center")
        self._text = ""

    def show(self, record: RunRecord, sample: Sample | None) -> None:
        """Pose the task frame from `sample` (the linked frame object's feature point), or at the table."""
        frame_role, feature = self.space.frame_object, self.space.frame_feature
        linked = sample.state.get("linked", {}) if sample is not None else {}
        bound = linked.get(frame_role)
        vector = sample.poses.get(f"{bound}.{feature}") if (bound and sample is not None) else None
        if vector is not None:
            position, wxyz = vector[:3], vector[3:]
            text = f"{self.skill.name}: {self.skill.task_space}, {frame_role} = {bound}"
        else:
            position, wxyz = _table_top(record), np.array([1.0, 0.0, 0.0, 0.0])
            text = f"{self.skill.name}: {self.skill.task_space} ({frame_role}.{feature} frame; {frame_role} not bound)"
        self.node.position, self.node.wxyz = position, wxyz
        if text != self._text:
            self.label.text, self._text = text, text


def _table_top(record: RunRecord) -> np.ndarray:
    """The top centre of the run's table (world origin without one), (3,)."""
    table = record.header["static"].get("table")
    if table is None:
        return np.zeros(3)
    pose = np.asarray(table["pose"])
    return pose[:3, 3] + pose[:3, 2] * table["part"]["size"][2]


class PoolPanel(HtmlPanel):
    """The consistency scores of the task-space pool (eq. 8), best first, the selected spaces marked."""

    title = "Task-space pool (eq. 8)"

    def __init__(self, skill: LearnedSkill) -> None:
        self.skill = skill

    def has_data(self, view: View) -> bool:
        return True

    def render(self, view: View) -> str:
        skill = self.skill
        selected = {skill.task_space} | ({skill.orientation.task_space} if skill.orientation else set())
        groups = [[(n, s) for n, s in skill.pool_scores.items() if TaskSpace.parse(n).is_angle == angle]
                  for angle in (False, True)]
        parts = [f"<div style='font-size:0.8em'>skill <b>{skill.name}</b>: {skill.position.gmm.n_components}"
                 f" Gaussians, {len(skill.demonstrations)} demonstrations, {skill.duration:.2f} s</div>"]
        for group in groups:
            if group:
                rows = [(n, s, (230, 120, 30) if n in selected else (110, 140, 190), "selected" if n in selected else "")
                        for n, s in sorted(group, key=lambda item: -item[1])]
                parts.append(bars_html(rows, max(s for _, s in group)))
        return "".join(parts)


def _track(name: str, shape: Shape, rows: np.ndarray, offset: np.ndarray) -> BodyTrack:
    """A body track from recorded (N, 7) poses, each composed with the body's `offset` (4, 4)."""
    poses = np.array([pose_matrix(row) @ offset for row in rows])
    return BodyTrack(name, shape, poses[:, :3, 3], poses[:, :3, :3])


def correlations(record: RunRecord, params: SegmentationParams = SegmentationParams()) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """f(t) for every hand-object pair of a record: times (N,) and "hand ~ object" -> f (N,).

    Hands are the tutor's when the record has them, else the robot's grasp frames;
    only the samples at which every hand and object was known are used.
    """
    with record.lock:
        header = record.header
        frames = set(header["frames"])
        hands = {k: v for k, v in TUTOR_HANDS.items() if v in frames} or {
            f"{side} hand": frame for side, frame in (header["robot"] or {}).get("hands", {}).items()}
        objects = {name: object_from_document(name, doc) for name, doc in header["objects"].items()}
        times = np.asarray(record.times)
    series = {frame: record.series(frame) for frame in list(hands.values()) + list(objects)}
    known = np.all([~np.isnan(s[: len(times), 0]) for s in series.values()], axis=0) if series else np.zeros(0, bool)
    if not hands or not objects or known.sum() < 10:
        return np.zeros(0), {}
    times = times[known]
    out = {}
    for obj_name, description in objects.items():
        proxy = description.proxy
        obj = _track(obj_name, proxy.shape, series[obj_name][: len(known)][known], proxy.pose())
        for hand_name, frame in hands.items():
            hand = _track(hand_name, Sphere(HAND_RADIUS), series[frame][: len(known)][known], np.eye(4))
            out[f"{hand_name} ~ {obj_name}"] = hand_object_correlation(times, hand, obj, params).f
    return times, out


class SegmentationPanel(Panel):
    """f(t) of every hand-object pair with the thresholds, and the segments found; recomputed as a live run grows."""

    title = "Segmentation f(t)"
    COLORS = ("#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#8c564b", "#e377c2")

    def __init__(self, params: SegmentationParams = SegmentationParams(), every_s: float = 2.0,
                 points: int = 400) -> None:
        self.params = params
        self.every_s = every_s  # recompute a growing run after this much more simulated time
        self.points = points  # plot at most about this many samples per series
        self._computed_until = -np.inf

    def has_data(self, view: View) -> bool:
        return len(view.record) >= 10 and bool(view.record.header["objects"])

    def build(self, gui: viser.GuiApi) -> None:
        self._gui = gui
        self._plot: Any = None
        self._segments = gui.add_html("")

    def update(self, view: View) -> None:
        duration = view.record.duration
        finished = view.record.header["result"] is not None
        if duration < self._computed_until + self.every_s and not (finished and duration > self._computed_until):
            return
        self._computed_until = duration
        times, f = correlations(view.record, self.params)
        if not f:
            return
        p = self.params
        every = slice(None, None, max(1, -(-len(times) // self.points)))
        shown = times[every]
        data = (shown, *(values[every] for values in f.values()), np.full_like(shown, p.start_threshold),
                np.full_like(shown, p.end_threshold))
        if self._plot is None or len(self._plot.series) != len(data):
            series = ({"label": "t [s]"},
                      *({"label": name, "stroke": self.COLORS[i % len(self.COLORS)], "width": 1.5}
                        for i, name in enumerate(f)),
                      {"label": f"start {p.start_threshold}", "stroke": "#555", "dash": [6, 4], "width": 1},
                      {"label": f"end {p.end_threshold}", "stroke": "#999", "dash": [2, 3], "width": 1})
            if self._plot is not None:
                self._plot.remove()
            self._plot = self._gui.add_uplot(data, series, scales={"x": {"time": False}, "y": {"range": (0.0, 1.0)}},
                                             aspect=1.6, order=0)
        else:
            self._plot.data = data
        found = [f"{name}: {a:.2f}-{b:.2f} s" for name, values in f.items()
                 for a, b in threshold_segments(times, values, p)]
        lines = "<br>".join(found) if found else "no segment yet"
        self._segments.content = f"<div style='font-size:0.75em'>segments: {lines}</div>"
