"""GUI panels of the viewer, each shown once the record holds its data.

A panel says whether a view has its data (`has_data`), builds its GUI elements once
(`build`, inside its own folder) and redraws from every new view (`update`). The
`PanelHost` builds a panel's folder the first time its data is present, so a panel
for a part of the mind that has not reported yet simply does not appear. Adding a
panel for a new kind of data is one entry in `standard_panels` (and, for the
recorder, one field of the per-sample state).
"""

from __future__ import annotations

import html
from abc import ABC, abstractmethod
from dataclasses import dataclass

import cv2
import numpy as np
import viser

from tutelage.viewer.run_record import RecordedFrame, RunRecord, Sample
from tutelage.viewer.scene import linked_roles, rgb255


@dataclass(frozen=True)
class View:
    """What the viewer shows now: the record and the sample chosen from it."""

    record: RunRecord
    sample: Sample


class Panel(ABC):
    """One folder of the GUI."""

    title: str = "panel"

    @abstractmethod
    def has_data(self, view: View) -> bool:
        """Whether the record holds this panel's data (the folder appears when it first does)."""

    @abstractmethod
    def build(self, gui: viser.GuiApi) -> None:
        """Add the panel's elements (called once, inside its folder)."""

    @abstractmethod
    def update(self, view: View) -> None:
        """Redraw for a new view."""


class HtmlPanel(Panel):
    """A panel that is one HTML element, redrawn only when its content changes."""

    def build(self, gui: viser.GuiApi) -> None:
        self._handle = gui.add_html("")
        self._content = ""

    def update(self, view: View) -> None:
        content = self.render(view)
        if content != self._content:
            self._handle.content = content
            self._content = content

    @abstractmethod
    def render(self, view: View) -> str:
        """The panel's HTML for a view."""


class PanelHost:
    """Builds each panel's folder when its data first appears, and updates the built ones.

    A panel's `build` and `update` run inside its folder, so whatever GUI element it
    adds, then or later, lands there.
    """

    def __init__(self, gui: viser.GuiApi, panels: list[Panel], order: float = 10.0) -> None:
        self.gui = gui
        self.panels = panels
        self.folders: dict[int, viser.GuiFolderHandle] = {}
        self.order = order

    def update(self, view: View) -> None:
        """Build the panels whose data appeared, and redraw every built one for `view`."""
        for index, panel in enumerate(self.panels):
            folder = self.folders.get(index)
            if folder is None:
                if not panel.has_data(view):
                    continue
                folder = self.folders[index] = self.gui.add_folder(panel.title, order=self.order + index)
                with folder:
                    panel.build(self.gui)
            with folder:
                panel.update(view)


def bars_html(rows: list[tuple[str, float, tuple[int, int, int], str]], maximum: float) -> str:
    """A bar chart as an HTML table: rows of (label, value, RGB colour, note), bars scaled to `maximum`."""
    cells = []
    for label, value, color, note in rows:
        width = 0.0 if maximum <= 0 else max(0.0, min(1.0, value / maximum)) * 100.0
        cells.append(
            "<tr>"
            f'<td style="padding-right:6px;white-space:nowrap">{html.escape(label)}</td>'
            f'<td style="width:100%"><div style="background:rgb{color};height:10px;width:{width:.1f}%;'
            'border-radius:2px"></div></td>'
            f'<td style="padding-left:6px;text-align:right;white-space:nowrap">{value:.2f}</td>'
            f'<td style="padding-left:4px;white-space:nowrap">{html.escape(note)}</td>'
            "</tr>"
        )
    return f'<table style="width:100%;font-size:0.8em;border-collapse:collapse">{"".join(cells)}</table>'


def _lines_html(lines: list[str], empty: str) -> str:
    body = "\n".join(html.escape(line) for line in lines) if lines else html.escape(empty)
    return f'<pre style="font-size:0.72em;white-space:pre-wrap;margin:0">{body}</pre>'


def _object_color(view: View, name: str) -> tuple[int, int, int]:
    document = view.record.header["objects"].get(name)
    return rgb255(document["rgba"]) if document else (120, 120, 120)


class MemoryPanel(HtmlPanel):
    """The POM's objects: confidence (eq. 1), linked-object role and the hand holding each (body schema)."""

    title = "Memory (POM)"

    def has_data(self, view: View) -> bool:
        return bool(view.sample.state.get("confidence"))

    def render(self, view: View) -> str:
        state = view.sample.state
        roles = linked_roles(state)
        holders = {obj: side for side, obj in state.get("held", {}).items() if obj}
        rows = [
            (name, value, _object_color(view, name),
             " ".join(filter(None, [roles.get(name, ""), f"{holders[name]} hand" if name in holders else ""])))
            for name, value in state["confidence"].items()
        ]
        hands = ", ".join(f"{side}: {obj or '-'}" for side, obj in state.get("held", {}).items())
        return f"<div style='font-size:0.8em'>confidence · body schema ({html.escape(hands)})</div>" + bars_html(rows, 1.0)


class SaliencyPanel(HtmlPanel):
    """The attention system's sorted saliency list with bars, the linked objects and the gaze point."""

    title = "Saliency"

    def has_data(self, view: View) -> bool:
        return "attention" in view.sample.state

    def render(self, view: View) -> str:
        attention = view.sample.state.get("attention")
        if attention is None:
            return _lines_html([], "no attention data at this time")
        saliency = attention["saliency"]
        order = attention["ranking"] + [n for n in saliency if n not in attention["ranking"]]
        roles = linked_roles(view.sample.state)
        rows = [(n, saliency.get(n, 0.0), _object_color(view, n), roles.get(n, "")) for n in order]
        linked = ", ".join(f"{k} = {v or 'world'}" for k, v in sorted(view.sample.state.get("linked", {}).items()))
        gaze, target = attention.get("gaze_point"), attention.get("target")
        gaze_text = "none" if gaze is None else "(" + ", ".join(f"{c:.2f}" for c in gaze) + ") m"
        gaze_text += f" on {target}" if target else ""
        summary = f"linked: {linked or '-'} · gaze point: {gaze_text}"
        return bars_html(rows, max([1.0] + list(saliency.values()))) + _lines_html([summary], "")


class PosturePanel(HtmlPanel):
    """The tutor's recognised posture events up to now, newest last."""

    title = "Postures"

    def has_data(self, view: View) -> bool:
        return bool(view.record.header["postures"])

    def render(self, view: View) -> str:
        events = [f"{t:7.2f} s  {p}" for t, p in view.record.header["postures"] if t <= view.sample.time + 1e-9]
        return _lines_html(events[-8:], "no posture event yet")


class LogPanel(HtmlPanel):
    """The progress log up to the shown time, newest last."""

    title = "Progress log"

    def __init__(self, lines: int = 10) -> None:
        self.lines = lines

    def has_data(self, view: View) -> bool:
        return True

    def render(self, view: View) -> str:
        return _lines_html(view.record.log_until(view.sample.index)[-self.lines :], "no progress yet")


class ListPanel(HtmlPanel):
    """A list of names held in one field of the per-sample state (e.g. active tasks, active states)."""

    def __init__(self, title: str, key: str) -> None:
        self.title = title
        self.key = key

    def has_data(self, view: View) -> bool:
        return self.key in view.sample.state

    def render(self, view: View) -> str:
        return _lines_html(list(view.sample.state.get(self.key, [])), "none")


def draw_detections(frame: RecordedFrame) -> np.ndarray:
    """The frame's image (H, W, 3) with each detection's box, centroid and label drawn on it."""
    image = np.ascontiguousarray(frame.image())
    for detection in frame.detections:
        x0, y0, width, height = (int(round(c)) for c in detection["bbox"])
        u, v = (int(round(c)) for c in detection["centroid"])
        cv2.rectangle(image, (x0, y0), (x0 + width - 1, y0 + height - 1), (255, 255, 0), 1)
        cv2.drawMarker(image, (u, v), (255, 255, 0), cv2.MARKER_CROSS, 8, 1)
        cv2.putText(image, detection["label"], (x0, max(10, y0 - 3)), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (255, 255, 0), 1)
    return image


class CameraPanel(Panel):
    """The head camera's latest frame at the shown time, with its detections drawn on it."""

    title = "Head camera"

    def has_data(self, view: View) -> bool:
        return bool(view.record.camera)

    def build(self, gui: viser.GuiApi) -> None:
        self._image = gui.add_image(np.zeros((24, 32, 3), dtype=np.uint8), format="jpeg")
        self._caption = gui.add_html("")
        self._shown: RecordedFrame | None = None

    def update(self, view: View) -> None:
        frame = view.record.camera_at(view.sample.time)
        if frame is None or frame is self._shown:
            return
        self._image.image = draw_detections(frame)
        labels = ", ".join(d["label"] for d in frame.detections) or "nothing"
        self._caption.content = _lines_html([f"{frame.time:.2f} s · detected: {labels}"], "")
        self._shown = frame


def standard_panels() -> list[Panel]:
    """The panels of every view, in display order."""
    return [
        SaliencyPanel(),
        CameraPanel(),
        MemoryPanel(),
        PosturePanel(),
        ListPanel("Active tasks", "tasks"),
        LogPanel(),
    ]
