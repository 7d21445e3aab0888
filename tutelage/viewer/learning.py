"""What the robot learns, in the viewer: the skill in the scene, the learning panel, the pool, f(t).

- `SkillPainter` draws a skill (a `learning_record.skill_drawing`) in its task frame: the
  spatial marginals of the GMM's components as 1-sigma ellipsoids (coloured from early,
  blue, to late, orange) and the GMR mean with its 1-sigma envelope. The skill is a
  given one (`tutelage view --skill`) or, in an interactive session, the one learned
  by the shown time, redrawn after each demonstration. The frame is the feature-point
  frame of the object linked in the skill's `frame` role (e.g. "green.top" for
  "L1.bottom@L2.top" with L2 = green); while no object is bound to that role the
  skill is drawn at the table's top centre.
- `MovementPainter`: during a reproduction, the path the learned movement tracks, in its
  task frame, and the optimised attractor vectors when it was optimised (Sect. 5.2).
- `LearningPanel`: the session's demonstrations with their segment times and what
  became of them, the pool ranking after each remembered one (the selected space
  marked), the metric of imitation after each, and the robot's requests for more.
- `PoolPanel`: the consistency score (eq. 8) of every task space of a given skill's pool
  as bars, the selected one marked (the paper's Fig. 11 and 14).
- `SegmentationPanel`: the hand-object correlation f(t) of eqs. (3)-(7) along the
  recorded run for every hand and object, with the start and end thresholds, and
  the segments it cuts: as the session's online segmentation judged it, or, for a run
  without one, computed here from the recorded poses: the tutor's hands when the POM
  has them, else the robot's.
"""

from __future__ import annotations

import html
import re
from typing import Any

import numpy as np
import viser

from tutelage.viewer.learning_record import skill_drawing
from tutelage.viewer.run_record import RunRecord, Sample, pose_matrix
from tutelage.viewer.meshes import ellipsoid_mesh, tube_mesh
from tutelage.viewer.panels import HtmlPanel, Panel, View, bars_html
from tutelage.viewer.recorder import object_from_document
from tutelage.learning import BodyTrack, LearnedSkill, SegmentationParams, learn_skill
from tutelage.learning.segmentation import hand_object_correlation, threshold_segments
from tutelage.description.shapes import Shape, Sphere
from tutelage.learning.task_space_pool import TaskSpace

EARLY, LATE = np.array([40, 90, 220]), np.array([240, 140, 30])
SELECTED, OTHER = (230, 120, 30), (110, 140, 190)
PATH, ATTRACTOR = (20, 160, 90), (230, 60, 150)
HAND_RADIUS = 0.04  # m, the sphere standing for a hand in the segmentation
TUTOR_HANDS = {"tutor left hand": "tutor.left_hand", "tutor right hand": "tutor.right_hand"}
SYNTHETIC = ("stacking", "pouring")
SEGMENT_LABEL = re.compile(r"^demonstration \d+: ")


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


def learned_until(record: RunRecord, time: float) -> list[dict[str, Any]]:
    """The record's learning events (`learning_record`) up to `time` [s], in order."""
    with record.lock:
        return [event for event in record.header["learning"] if event["t"] <= time + 1e-9]


def _frame_pose(record: RunRecord, sample: Sample, role: str, feature: str) -> tuple[np.ndarray, np.ndarray, str | None]:
    """World position (3,) and quaternion (4,) of the feature frame of the object linked as `role`,
    and that object; the table's top centre and None while no object is bound to it."""
    bound = sample.state.get("linked", {}).get(role)
    vector = sample.poses.get(f"{bound}.{feature}") if bound else None
    if vector is None:
        return _table_top(record), np.array([1.0, 0.0, 0.0, 0.0]), None
    return vector[:3], vector[3:], bound


class SkillPainter:
    """Draws a skill's GMM and GMR under the scene node /skill, posed at its task frame.

    skill: the skill to draw (`--skill`); without one, the interactive session's skill
    learned by the shown time (nothing before the first).
    """

    def __init__(self, scene: viser.SceneApi, skill: LearnedSkill | None = None) -> None:
        self.scene = scene
        self.fixed = None if skill is None else skill_drawing(skill)
        self.node = scene.add_frame("/skill", show_axes=True, axes_length=0.05, axes_radius=0.002, visible=False)
        self.label = scene.add_label("/skill/label", "", position=(0.0, 0.0, -0.03), anchor="top-center")
        self.drawn: dict[str, Any] | None = None
        self._handles: list[Any] = []
        self._text = ""

    def show(self, record: RunRecord, sample: Sample) -> None:
        """Draw the skill of `sample`'s time if it changed, posed at its task frame at `sample`."""
        drawing = self.fixed
        if drawing is None:
            learned = [e["skill"] for e in learned_until(record, sample.time) if e["kind"] == "learned" and e["skill"]]
            drawing = learned[-1] if learned else None
        if drawing is None:
            self.node.visible = False
            return
        if drawing is not self.drawn:
            self._draw(drawing)
        role, feature = drawing["frame_role"], drawing["frame_feature"]
        position, wxyz, bound = _frame_pose(record, sample, role, feature)
        name, space = drawing["name"], drawing["task_space"]
        text = f"{name}: {space}, {role} = {bound}" if bound else f"{name}: {space} ({role}.{feature} frame; {role} not bound)"
        self.node.position, self.node.wxyz, self.node.visible = position, wxyz, True
        if text != self._text:
            self.label.text, self._text = text, text

    def _draw(self, drawing: dict[str, Any]) -> None:
        for handle in self._handles:
            handle.remove()
        scene, duration = self.scene, drawing["duration"]
        handles = []
        for k, component in enumerate(drawing["components"]):
            mesh = ellipsoid_mesh(np.asarray(component["mean"]), np.asarray(component["covariance"]))
            handles.append(scene.add_mesh_simple(f"/skill/gaussian_{k}", mesh.vertices, mesh.faces,
                                                 color=_time_color(component["time"] / duration), opacity=0.35))
        means, covariances = np.asarray(drawing["means"]), np.asarray(drawing["covariances"])
        colors = np.array([_time_color(f) for f in np.linspace(0.0, 1.0, len(means) - 1)], dtype=np.uint8)
        handles.append(scene.add_line_segments("/skill/mean", np.stack([means[:-1], means[1:]], axis=1),
                                               np.repeat(colors[:, None, :], 2, axis=1), thickness=0.004))
        tube = tube_mesh(means, covariances)
        handles.append(scene.add_mesh_simple("/skill/envelope", tube.vertices, tube.faces, color=(120, 170, 230),
                                             opacity=0.2, side="double"))
        self._handles, self.drawn = handles, drawing


class MovementPainter:
    """The learned movement being reproduced: the path it tracks and its optimised attractors, under /movement.

    Shown from the movement's start while the chart is in `reproduce` (always after
    the start for a run without a chart), posed at the movement's task frame.
    """

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self.node = scene.add_frame("/movement", show_axes=False, visible=False)
        self.shown: dict[str, Any] | None = None
        self._handles: list[Any] = []

    def show(self, record: RunRecord, sample: Sample) -> None:
        with record.lock:
            started = [m for m in record.header["movements"] if m["t"] <= sample.time + 1e-9]
        states = sample.state.get("states")
        movement = started[-1] if started and (states is None or "reproduce" in states) else None
        vector = None if movement is None else sample.poses.get(movement["frame"])
        if vector is None:
            self.node.visible = False
            return
        if movement is not self.shown:
            self._draw(movement)
        self.node.position, self.node.wxyz, self.node.visible = vector[:3], vector[3:], True

    def _draw(self, movement: dict[str, Any]) -> None:
        for handle in self._handles:
            handle.remove()
        path = np.asarray(movement["path"])
        handles = [self.scene.add_line_segments("/movement/path", np.stack([path[:-1], path[1:]], axis=1), PATH,
                                                thickness=0.005)]
        optimised = movement["optimised"]
        if optimised is not None:
            attractors = np.asarray(optimised["attractors"])
            handles.append(self.scene.add_line_segments(
                "/movement/attractors", np.stack([attractors[:-1], attractors[1:]], axis=1), ATTRACTOR, thickness=0.002))
            handles += [self.scene.add_icosphere(f"/movement/attractor_{k}", 0.007, ATTRACTOR, position=point)
                        for k, point in enumerate(attractors)]
        text = f"tracked path in {movement['task_space']}" + (
            f", {len(optimised['attractors'])} optimised attractors" if optimised is not None else "")
        handles.append(self.scene.add_label("/movement/label", text, position=path[0] + [0.0, 0.0, 0.03],
                                            anchor="bottom-center", font_screen_scale=0.7))
        self._handles, self.shown = handles, movement


def _table_top(record: RunRecord) -> np.ndarray:
    """The top centre of the run's table (world origin without one), (3,)."""
    table = record.header["static"].get("table")
    if table is None:
        return np.zeros(3)
    pose = np.asarray(table["pose"])
    return pose[:3, 3] + pose[:3, 2] * table["part"]["size"][2]


def _pool_bars(ranking: dict[str, float], selected: set[str]) -> str:
    rows = [(name, score, SELECTED if name in selected else OTHER, "selected" if name in selected else "")
            for name, score in sorted(ranking.items(), key=lambda item: -item[1])]
    return bars_html(rows, max(ranking.values()))


class PoolPanel(HtmlPanel):
    """The consistency scores of a given skill's task-space pool (eq. 8), best first, the selected spaces marked."""

    title = "Task-space pool (eq. 8)"

    def __init__(self, skill: LearnedSkill) -> None:
        self.skill = skill

    def has_data(self, view: View) -> bool:
        return True

    def render(self, view: View) -> str:
        skill = self.skill
        selected = {skill.task_space} | ({skill.orientation.task_space} if skill.orientation else set())
        groups = [{n: s for n, s in skill.pool_scores.items() if TaskSpace.parse(n).is_angle == angle}
                  for angle in (False, True)]
        parts = [f"<div style='font-size:0.8em'>skill <b>{skill.name}</b>: {skill.position.gmm.n_components}"
                 f" Gaussians, {len(skill.demonstrations)} demonstrations, {skill.duration:.2f} s</div>"]
        parts += [_pool_bars(group, selected) for group in groups if group]
        return "".join(parts)


def _verdict(verdict: str) -> str:
    """A segment's verdict, short: "remembered", "ignored", "pending", "not a demonstration: why"."""
    prefix = "not a demonstration: "
    if verdict.startswith(prefix):
        return prefix + SEGMENT_LABEL.sub("", verdict[len(prefix):])
    return verdict


class LearningPanel(HtmlPanel):
    """Learning as it happens: the segments seen and what became of them, the pool after each remembered
    demonstration (eq. 8, the selected space marked), the metric of imitation after each, the requests."""

    title = "Learning"

    def has_data(self, view: View) -> bool:
        return bool(view.record.header["learning"])

    def render(self, view: View) -> str:
        segments, reports = _fold(learned_until(view.record, view.sample.time))
        parts = [_segments_html(segments)]
        if reports:
            parts.append(_reports_html(reports))
            requests = [f"<li>after {r['count']} ({r['t']:.2f} s): {html.escape(r['request'])}</li>"
                        for r in reports if r["request"]]
            if requests:
                parts.append(f"<b>Asked for more</b><ul style='margin:2px 0;padding-left:18px'>{''.join(requests)}</ul>")
            ranked = [r for r in reports if r["ranking"]]
            if ranked:
                last = ranked[-1]
                selected = {last["skill"]["task_space"]} if last["skill"] else set()
                parts.append(f"<b>Pool after {last['count']} demonstrations (eq. 8)</b>"
                             + _pool_bars(last["ranking"], selected))
        return "<div style='font-size:0.75em'>" + "".join(parts) + "</div>"


def _fold(events: list[dict[str, Any]]) -> tuple[dict[int, dict[str, Any]], list[dict[str, Any]]]:
    """The learning events folded: segment index -> the segment with its latest verdict, and the reports."""
    segments: dict[int, dict[str, Any]] = {}
    reports = []
    for event in events:
        if event["kind"] == "segment":
            segments[event["index"]] = {**event, "verdict": "pending"}
        elif event["kind"] == "verdict":
            segments[event["index"]]["verdict"] = event["verdict"]
        else:
            reports.append(event)
    return segments, reports


def _segments_html(segments: dict[int, dict[str, Any]]) -> str:
    """Every segment seen, with its times, hand, object, linked objects and verdict; the remembered ones numbered."""
    remembered = [i for i, s in segments.items() if s["verdict"] == "remembered"]
    lines = []
    for index, segment in segments.items():
        verdict = (f"remembered as demonstration {remembered.index(index) + 1}" if index in remembered
                   else _verdict(segment["verdict"]))
        linked = ", ".join(f"{role} {name}" for role, name in sorted(segment["linked"].items()))
        lines.append(f"<li><b>{segment['start']:.2f}-{segment['end']:.2f} s</b> "
                     f"{html.escape(segment['hand'].replace('_', ' '))} moves {html.escape(segment['moved'])} "
                     f"({html.escape(linked)}): {html.escape(verdict)}</li>")
    items = "".join(lines) or "<li>none yet</li>"
    return f"<b>Segments seen</b><ol style='margin:2px 0;padding-left:18px'>{items}</ol>"


def _reports_html(reports: list[dict[str, Any]]) -> str:
    """A table row per remembered demonstration: the selected space and its score, the metric, what became of the skill."""
    rows = []
    for report in reports:
        best = next(iter(report["ranking"]), None)
        metric = "-" if report["metric"] is None else f"{report['metric']:.2f}"
        chosen = "-" if report["skill"] is None else report["skill"]["task_space"]
        score = f" ({report['ranking'][best]:.1f})" if best else ""
        skill = "learned anew" if report["relearned"] else "updated" if report["skill"] else "-"
        rows.append(f"<tr><td>{report['count']}</td><td>{html.escape(chosen)}{score}</td><td>{metric}</td>"
                    f"<td>{skill}</td></tr>")
    header = ("<tr><th align=left>n</th><th align=left>selected space (C)</th><th align=left>metric</th>"
              "<th align=left>skill</th></tr>")
    return ("<b>After each remembered demonstration</b><table style='width:100%;border-collapse:collapse'>"
            f"{header}{''.join(rows)}</table>")


def _track(name: str, shape: Shape, rows: np.ndarray, offset: np.ndarray) -> BodyTrack:
    """A body track from recorded (N, 7) poses, each composed with the body's `offset` (4, 4)."""
    poses = np.array([pose_matrix(row) @ offset for row in rows])
    return BodyTrack(name, shape, poses[:, :3, 3], poses[:, :3, :3])


def judged_correlations(record: RunRecord) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """f(t) as an interactive session's online segmentation judged it, sample by sample (`correlation`
    of the per-sample state): times (N,) and "hand ~ object" -> f (N,), 0 where not recorded."""
    with record.lock:
        times, states = np.asarray(record.times), list(record.states)
    pairs = dict.fromkeys(pair for state in states for pair in state.get("correlation", {}))
    return times, {pair: np.array([state.get("correlation", {}).get(pair, 0.0) for state in states]) for pair in pairs}


def correlations(record: RunRecord, params: SegmentationParams = SegmentationParams()) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """f(t) for every hand-object pair of a record: times (N,) and "hand ~ object" -> f (N,).

    The session's own (`judged_correlations`) when it segmented online; else computed
    here over the whole record: hands are the tutor's when the record has them, else
    the robot's grasp frames, and only the samples at which every hand and object was
    known are used.
    """
    if any("correlation" in state for state in record.states[-1:]):
        return judged_correlations(record)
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
