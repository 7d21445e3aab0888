"""The state-chart panel: the session's chart drawn with its active states, and the last transitions taken.

It reads the record's header "chart" (a `chart_document`) and "chart_transitions"
(`{"t": s, "event": name or None, "source": id, "target": id}`, in time order), and the
shown sample's "states" (the active ids, root to leaf).
"""

from __future__ import annotations

import bisect
import html
from typing import Any

from tutelage.viewer.chart_diagram import chart_svg
from tutelage.viewer.panels import HtmlPanel, View


def _active_paths(document: dict[str, Any], active: list[str]) -> list[list[str]]:
    """The path from the top level to each active leaf (an active state with no active child), in `active` order."""
    parent: dict[str, str | None] = {}
    pending: list[tuple[dict[str, Any], str | None]] = [(state, None) for state in document["states"]]
    while pending:
        state, above = pending.pop()
        parent[state["id"]] = above
        pending += [(child, state["id"]) for child in state["children"]]
    inner = {parent.get(state_id) for state_id in active}
    paths = []
    for leaf in (state_id for state_id in active if state_id not in inner):
        path = [leaf]
        while parent.get(path[-1]) is not None:
            path.append(parent[path[-1]])
        paths.append(path[::-1])
    return paths


class ChartPanel(HtmlPanel):
    """The state chart at the shown time, the last transitions up to it (newest last) and the active paths."""

    title = "State chart"

    def __init__(self, transitions: int = 6, width: int = 360) -> None:
        """transitions: how many of the last are listed; width [px] of the chart, 360 by default: the
        content of viser's "large" control panel (24 em of 16 px, less its padding), so it is not scaled down."""
        self.transitions = transitions
        self.width = width

    def has_data(self, view: View) -> bool:
        return bool(view.record.header.get("chart"))

    def render(self, view: View) -> str:
        document = view.record.header["chart"]
        active = list(view.sample.state.get("states", []))
        taken = view.record.header.get("chart_transitions", [])
        shown = taken[: bisect.bisect_right(taken, view.sample.time + 1e-9, key=lambda t: t["t"])][-self.transitions :]
        lines = [f"{t['t']:.2f} s  {t['event'] or '(eventless)'}: {t['source']} → {t['target']}" for t in shown]
        paths = "; ".join(" › ".join(path) for path in _active_paths(document, active))
        lines = (lines or ["no transition yet"]) + [f"active: {paths or '-'}"]
        text = html.escape("\n".join(lines))
        return (chart_svg(document, active, self.width)
                + f'<pre style="font-size:0.72em;white-space:pre-wrap;margin:4px 0 0">{text}</pre>')
