"""The state chart as an inline SVG: nested state boxes, the transitions, the active states.

`chart_svg(document, active)` draws a `chart_document(...)` of tutelage.sequencing.chart.
Every length here is in SVG user units, which are CSS pixels when the SVG is shown at
its `width`.

Layout (computed once per document and width and cached; `active` changes only colours):

- a compound state is a rounded box titled by its id without the prefix it shares with
  its parent ("one_handed_reach" in "one_handed_steps" is "reach"); its children are
  laid out in rows: a compound child takes a row of its own at the full inner width,
  consecutive simple children (atomic, final) share rows, wrapped when the next one does
  not fit. The top level is laid out the same way, without a box;
- a parallel state's regions sit side by side, a dashed line between them; the width is
  split between them so that no name is squeezed and the tallest region is as short, then
  as wide, as can be;
- an initial state has a black dot on its left border, a final state a double border,
  a history state is a circled "H" on its compound's bottom border;
- a transition is drawn between the two siblings holding its source and its target (the
  children of their deepest common ancestor), so one that leaves a compound starts at its
  border; the transitions between the same two boxes share one arrow whose tooltip lists
  them all. Routes: straight between neighbours of a row and between boxes above one
  another in consecutive rows, an S-curve between other boxes of consecutive rows, an arc
  over (rightwards) or under (leftwards) a row between non-neighbours, and a lane of a
  gutter on the parent's right otherwise. Internal and self-transitions are not drawn but
  listed in their state's tooltip;
- an arrow's label (its events, "[guard]" for an eventless one) is drawn only where it
  overlaps no box, no other arrow and no other label; the gap between two neighbours is
  widened for their arrow's label while their row has room.

The active states are filled orange with a bold border, and so are the arrows that leave
an active box; the others are neutral.
"""

from __future__ import annotations

import dataclasses
import functools
import html
import itertools
import json
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

FONT = 10.0
"""Font size of a simple state's name [px]."""
TITLE_FONT = 9.0
"""Font size of a compound state's title [px]."""
LABEL_FONT = 8.0
"""Font size of a transition's label [px]."""
LEAF_HEIGHT = 22.0
"""Height of a simple state's box [px]."""
LEAF_PAD = 5.0
"""Space between a simple state's name and its box's sides [px]."""
MIN_LEAF_WIDTH = 28.0
"""Narrowest simple state's box [px]."""
TITLE_HEIGHT = 15.0
"""Height of a compound state's title strip, above its children [px]."""
PAD = 6.0
"""Space between a compound's border and its children (left, right, bottom) [px]."""
GAP = 8.0
"""Horizontal gap between neighbours in a row with no arrow between them [px]."""
ARROW_GAP = 14.0
"""Horizontal gap between neighbours in a row with an arrow between them [px] (more for a label, if there is room)."""
ROW_GAP = 6.0
"""Vertical gap between rows with no arrow between them [px]."""
ARROW_ROW_GAP = 20.0
"""Vertical gap between rows with an arrow between them [px]."""
ARC = 9.0
"""Height of an arc over or under a row [px]."""
LANE = 5.0
"""Distance between the lanes of a gutter [px]."""
HISTORY_RADIUS = 6.0
"""Radius of a history state's circle [px]."""
MARGIN = 4.0
"""Space around the whole chart [px]."""
REGION_STEP = 4
"""Step of the widths tried when splitting a parallel state between its regions [px]."""

_FONT_FAMILY = "Helvetica, Arial, 'Liberation Sans', Arimo, sans-serif"
_SIMPLE = ("atomic", "final")

# Helvetica's advance widths [1/1000 em].
_ADVANCE = dict(zip("abcdefghijklmnopqrstuvwxyz", (556, 556, 500, 556, 556, 278, 556, 556, 222, 222, 500, 222, 833,
                                                   556, 556, 556, 556, 333, 500, 278, 556, 500, 722, 500, 500, 500)))
_ADVANCE.update(zip("ABCDEFGHIJKLMNOPQRSTUVWXYZ", (667, 667, 722, 722, 667, 611, 778, 722, 278, 500, 667, 556, 833,
                                                   722, 778, 667, 778, 722, 667, 611, 722, 667, 944, 667, 667, 611)))
_ADVANCE.update({c: 556 for c in "0123456789_"} | {c: 278 for c in " .,:;[]!/"} | {c: 333 for c in "()-"})
_ADVANCE["…"] = 1000


def _text_width(text: str, size: float) -> float:
    """Width [px] of `text` set at font size `size` [px] (estimated from Helvetica's widths, 8 % wider)."""
    return 1.08 * size * sum(_ADVANCE.get(c, 600) for c in text) / 1000.0


def _short_name(state_id: str, parent_id: str | None) -> str:
    """The id without the words ("_"-separated) it starts with in common with its parent's id."""
    if parent_id is None:
        return state_id
    words, parent_words = state_id.split("_"), parent_id.split("_")
    shared = next((i for i, (a, b) in enumerate(zip(words, parent_words)) if a != b),
                  min(len(words), len(parent_words)))
    return "_".join(words[shared:]) if 0 < shared < len(words) else state_id


def _describe_transition(transition: dict[str, Any]) -> str:
    """ "event [guard]" of a transition of the document ("(eventless) [guard]" without an event)."""
    guards = f" [{', '.join(transition['guards'])}]" if transition["guards"] else ""
    return (", ".join(_events(transition)) or "(eventless)") + guards


def _events(transition: dict[str, Any]) -> list[str]:
    """The event names, without the aliases that differ only by "." for "_" (done.state.x, done_state_x)."""
    names: dict[str, str] = {}
    for name in transition["events"]:
        names.setdefault(name.replace(".", "_"), name)
    return list(names.values())


def _label(transition: dict[str, Any]) -> str:
    """What an arrow shows of a transition: its events, else its guards in brackets."""
    events = _events(transition)
    if events:
        return ", ".join(events)
    return f"[{', '.join(transition['guards'])}]" if transition["guards"] else "(eventless)"


@dataclass(frozen=True)
class _Edge:
    """The transitions drawn as one arrow, from sibling box `a` to sibling box `b` (the owner of `history`)."""

    a: str
    b: str
    history: str | None
    transitions: tuple[dict[str, Any], ...]


@dataclass(frozen=True)
class _Laid:
    """A state laid out at a width: its size [px], its children's boxes in it, rows and gutter."""

    id: str | None
    w: float
    h: float
    children: tuple[tuple[float, float, _Laid], ...] = ()
    rows: tuple[tuple[str, ...], ...] = ()
    gutter: float = 0.0


@dataclass(frozen=True)
class _Spot:
    """Where an arrow's label may go: its text's anchor point [px] and alignment."""

    x: float
    y: float
    anchor: str


@dataclass(frozen=True)
class _Arrow:
    """A routed arrow: its SVG path, its tip and the point its head points away from [px], and label spots."""

    edge: _Edge
    path: str
    tip: tuple[float, float]
    toward: tuple[float, float]
    spots: tuple[_Spot, ...]
    points: tuple[tuple[float, float], ...]
    """Points along the arrow, a few px apart, which other labels keep clear of."""


class _Chart:
    """The laid-out chart: every state's box (x, y, width, height) [px], the history markers and the arrows.

    `rows[parent]`: the ids of the parent's children (the top level's for None), row by row;
    `inner[parent]`: the rectangle (x0, y0, x1, y1) [px] a label among them must stay in;
    `quiet[source]`: the transitions not drawn (internal, self, into a compound's own history).
    """

    def __init__(self, document: dict[str, Any], width: int) -> None:
        self.states: dict[str, dict[str, Any]] = {}
        self.parent: dict[str, str | None] = {}
        self.history_owner: dict[str, str] = {}
        self.quiet: dict[str, list[dict[str, Any]]] = {}
        self._index(document["states"], None)
        self.edges = self._edges(document["transitions"])
        self._memo: dict[tuple[str, float], _Laid] = {}
        root = self._compound(None, document["states"], width - 2 * MARGIN, boxed=False)
        self.height = root.h + 2 * MARGIN
        self.boxes: dict[str, tuple[float, float, float, float]] = {}
        self.rows: dict[str | None, tuple[tuple[str, ...], ...]] = {}
        self.inner: dict[str | None, tuple[float, float, float, float]] = {}
        self.content_right: dict[str | None, float] = {}
        self.dividers: dict[str, list[tuple[float, float, float]]] = {}
        self._place(root, MARGIN, MARGIN)
        # A history marker sits on its compound's bottom border, near the right, unless an arrow places it.
        self.history_at: dict[str, tuple[float, float]] = {}
        for history, owner in self.history_owner.items():
            x, y, w, h = self.boxes[owner]
            self.history_at[history] = (x + w - 2 * HISTORY_RADIUS, y + h)
        self.arrows = [arrow for parent in self.rows for arrow in self._route(parent)]

    # -- the document ----------------------------------------------------------------------

    def _index(self, states: list[dict[str, Any]], parent: str | None) -> None:
        for state in states:
            self.states[state["id"]] = state
            self.parent[state["id"]] = parent
            self.history_owner.update({h: state["id"] for h in state["history"]})
            self._index(state["children"], state["id"])

    def _path(self, state_id: str) -> list[str]:
        """The ids from the top level down to the state (a history state under its compound)."""
        owner = self.history_owner.get(state_id)
        path = [state_id] if owner is None else [state_id, owner]
        while self.parent.get(path[-1]) is not None:
            path.append(self.parent[path[-1]])
        return path[::-1]

    def _edges(self, transitions: list[dict[str, Any]]) -> list[_Edge]:
        """The transitions grouped into arrows between siblings; those not drawn go to `quiet`."""
        grouped: dict[tuple[str, str, str | None], list[dict[str, Any]]] = {}
        for transition in transitions:
            source, target = self._path(transition["source"]), self._path(transition["target"])
            split = next((i for i, (s, t) in enumerate(zip(source, target)) if s != t), None)
            a, b = (None, None) if split is None else (source[split], target[split])
            if transition["internal"] or a is None or b in self.history_owner:
                self.quiet.setdefault(transition["source"], []).append(transition)
                continue
            history = transition["target"] if self.history_owner.get(transition["target"]) == b else None
            grouped.setdefault((a, b, history), []).append(transition)
        return [_Edge(a, b, history, tuple(ts)) for (a, b, history), ts in grouped.items()]

    def _sibling_edges(self, parent: str | None) -> list[_Edge]:
        return [e for e in self.edges if self.parent[e.a] == parent]

    # -- sizes -----------------------------------------------------------------------------

    def _simple_width(self, state_id: str) -> float:
        return max(MIN_LEAF_WIDTH, _text_width(_short_name(state_id, self.parent[state_id]), FONT) + 2 * LEAF_PAD)

    def _least_width(self, state: dict[str, Any]) -> float:
        """The narrowest width [px] at which no simple state inside is squeezed."""
        if state["kind"] in _SIMPLE:
            return self._simple_width(state["id"])
        widths = [self._least_width(child) for child in state["children"]]
        inner = sum(widths) + GAP * (len(widths) - 1) if state["kind"] == "parallel" else max(widths)
        return inner + 2 * PAD

    def _layout(self, state: dict[str, Any], width: float) -> _Laid:
        key = (state["id"], width)
        if key not in self._memo:
            if state["kind"] in _SIMPLE:
                self._memo[key] = _Laid(state["id"], max(1.0, min(width, self._simple_width(state["id"]))), LEAF_HEIGHT)
            elif state["kind"] == "parallel":
                self._memo[key] = self._parallel(state, width)
            else:
                self._memo[key] = self._compound(state["id"], state["children"], width, boxed=True)
        return self._memo[key]

    def _parallel(self, state: dict[str, Any], width: float) -> _Laid:
        """The regions side by side, splitting the width so that no name is squeezed and the tallest region is as
        short as it can be, and then as wide."""
        regions = state["children"]
        free = int(width - 2 * PAD - GAP * (len(regions) - 1))
        least = [int(self._least_width(region)) + 1 for region in regions]
        if sum(least) > free:
            splits: Iterable[list[int]] = [[free * low // sum(least) for low in least]]
        else:
            ranges = [range(low, free - sum(least) + low + 1, REGION_STEP) for low in least[:-1]]
            splits = ([*head, free - sum(head)] for head in itertools.product(*ranges) if free - sum(head) >= least[-1])
        best: tuple[tuple[bool, float, float], list[_Laid]] | None = None
        for widths in splits:
            laid = [self._layout(region, w) for region, w in zip(regions, widths)]
            top = max(laid, key=lambda r: r.h)
            score = (any(map(self._squeezed, laid)), top.h, -top.w)
            if best is None or score < best[0]:
                best = (score, laid)
        tallest = best[0][1]
        children, x = [], PAD
        for region in best[1]:
            children.append((x, TITLE_HEIGHT, dataclasses.replace(region, h=tallest)))
            x += region.w + GAP
        return _Laid(state["id"], width, TITLE_HEIGHT + tallest + PAD, tuple(children),
                     (tuple(r["id"] for r in regions),))

    def _squeezed(self, laid: _Laid) -> bool:
        """Whether a simple state inside is narrower than its name needs."""
        if not laid.children:
            return laid.w < self._simple_width(laid.id)
        return any(self._squeezed(child) for _, _, child in laid.children)

    def _compound(self, state_id: str | None, children: list[dict[str, Any]], width: float, boxed: bool) -> _Laid:
        """A compound (or, not `boxed`, the top level) at `width` [px], with a gutter as wide as its lanes need."""
        pad = PAD if boxed else 0.0
        edges = self._sibling_edges(state_id)
        gutter = 0.0
        while True:
            placed, rows, height = self._rows(children, width - 2 * pad - gutter, edges)
            lanes = sum(1 for e in edges if abs(rows[e.a][0] - rows[e.b][0]) > 1)
            if (LANE * lanes + 4.0 if lanes else 0.0) <= gutter:
                break
            gutter = LANE * lanes + 4.0
        top = TITLE_HEIGHT if boxed else 0.0
        bottom = max(pad, HISTORY_RADIUS + 2) if boxed and self.states[state_id]["history"] else pad
        order = sorted(rows, key=rows.__getitem__)
        return _Laid(state_id, width, top + height + bottom,
                     tuple((x + pad, y + top, laid) for x, y, laid in placed),
                     tuple(tuple(ids) for _, ids in itertools.groupby(order, key=lambda c: rows[c][0])), gutter)

    def _rows(self, children: list[dict[str, Any]], width: float, edges: list[_Edge]
              ) -> tuple[list[tuple[float, float, _Laid]], dict[str, tuple[int, int]], float]:
        """Children in rows within `width` [px]: their boxes, (row, column) by id, and the height [px]."""
        linked = {frozenset((e.a, e.b)) for e in edges}
        rows: list[list[tuple[float, _Laid]]] = []
        for child in children:
            laid = self._layout(child, width)
            row = rows[-1] if rows else None
            if row and child["kind"] in _SIMPLE and self.states[row[-1][1].id]["kind"] in _SIMPLE:
                x = row[-1][0] + row[-1][1].w + self._gap(row[-1][1].id, child["id"], linked)
                if x + laid.w <= width:
                    row.append((x, laid))
                    continue
            rows.append([(0.0, laid)])
        cells = {laid.id: (r, c) for r, row in enumerate(rows) for c, (_, laid) in enumerate(row)}
        for row in rows:
            self._widen_for_labels(row, width, edges)
        arcs_over = {cells[e.a][0] for e in edges if self._arc(cells, e) and cells[e.a][1] < cells[e.b][1]}
        arcs_under = {cells[e.a][0] for e in edges if self._arc(cells, e) and cells[e.a][1] > cells[e.b][1]}
        placed, y = [], 0.0
        for r, row in enumerate(rows):
            if r:
                joined = any({cells[e.a][0], cells[e.b][0]} == {r - 1, r} for e in edges)
                y += ARROW_ROW_GAP if joined else ROW_GAP
            y += ARC if r in arcs_over else 0.0
            placed += [(x, y, laid) for x, laid in row]
            y += max(laid.h for _, laid in row) + (ARC if r in arcs_under else 0.0)
        return placed, cells, y

    @staticmethod
    def _gap(left: str, right: str, linked: set[frozenset[str]]) -> float:
        return ARROW_GAP if frozenset((left, right)) in linked else GAP

    @staticmethod
    def _arc(cells: dict[str, tuple[int, int]], edge: _Edge) -> bool:
        (ra, ca), (rb, cb) = cells[edge.a], cells[edge.b]
        return ra == rb and abs(ca - cb) > 1

    @staticmethod
    def _widen_for_labels(row: list[tuple[float, _Laid]], width: float, edges: list[_Edge]) -> None:
        """Widen the gaps between neighbours so that their arrows' labels fit, left to right, while there is room."""
        spare = width - (row[-1][0] + row[-1][1].w)
        original, shift = list(row), 0.0
        for i in range(1, len(row)):
            (left_x, left), (x, laid) = original[i - 1], original[i]
            wanted = [_text_width(_label_texts(e)[0], LABEL_FONT) + 8
                      for e in edges if {e.a, e.b} == {left.id, laid.id}]
            extra = max(wanted, default=0.0) - (x - left_x - left.w)
            if 0 < extra <= spare:
                shift += extra
                spare -= extra
            row[i] = (x + shift, laid)

    # -- absolute positions ----------------------------------------------------------------

    def _place(self, laid: _Laid, x: float, y: float) -> None:
        """Record the boxes of `laid` and everything inside it, its box's corner at (x, y) [px]."""
        if laid.id is not None:
            self.boxes[laid.id] = (x, y, laid.w, laid.h)
        if not laid.children:
            return
        top = y + (TITLE_HEIGHT if laid.id is not None else 0.0)
        self.rows[laid.id] = laid.rows
        # A label may reach into the title strip, beside the title.
        self.inner[laid.id] = (x + 1, (top + y) / 2, x + laid.w - 1, y + laid.h - 1)
        self.content_right[laid.id] = x + laid.w - (PAD if laid.id is not None else 0.0) - laid.gutter
        for cx, cy, child in laid.children:
            self._place(child, x + cx, y + cy)
        if self.states.get(laid.id, {}).get("kind") == "parallel":
            self.dividers[laid.id] = [(x + cx - GAP / 2, y + cy, y + cy + child.h)
                                      for cx, cy, child in laid.children[1:]]

    # -- arrows ----------------------------------------------------------------------------

    def _route(self, parent: str | None) -> list[_Arrow]:
        """The arrows among the children of `parent`, by where the two boxes of each sit in its rows."""
        cells = {child: (r, c) for r, row in enumerate(self.rows[parent]) for c, child in enumerate(row)}
        edges = self._sibling_edges(parent)
        pairs: dict[tuple[str, str], list[_Edge]] = {}
        for edge in edges:
            pairs.setdefault(tuple(sorted((edge.a, edge.b), key=cells.__getitem__)), []).append(edge)
        arrows: list[_Arrow] = []
        far = []
        for (p, q), group in pairs.items():
            group.sort(key=lambda e: e.a != p)
            (rp, cp), (rq, cq) = cells[p], cells[q]
            if rp == rq and cq - cp == 1:
                arrows += self._beside(p, q, group)
            elif rp == rq:
                arrows += self._arcs(p, q, group)
            elif rq - rp == 1:
                arrows += self._above(p, q, group)
            else:
                far += group
        return arrows + self._gutter(parent, far, cells)

    def _arrow(self, edge: _Edge, start: tuple[float, float], path: str, points: tuple[tuple[float, float], ...],
               tip: tuple[float, float], toward: tuple[float, float], spots: tuple[_Spot, ...]) -> _Arrow:
        """The routed arrow; one to a history marker not placed by its route goes straight from `start` to it."""
        if edge.history is None:
            return _Arrow(edge, path, tip, toward, spots, points)
        hx, hy = self.history_at[edge.history]
        sx, sy = start
        length = max(1e-9, ((hx - sx) ** 2 + (hy - sy) ** 2) ** 0.5)
        end = (hx + (sx - hx) * HISTORY_RADIUS / length, hy + (sy - hy) * HISTORY_RADIUS / length)
        return _Arrow(edge, f"M{_n(sx)},{_n(sy)}L{_n(end[0])},{_n(end[1])}", end, start, (), _line(start, end))

    def _beside(self, left: str, right: str, group: list[_Edge]) -> list[_Arrow]:
        """Straight arrows across the gap between neighbours of a row, rightwards above leftwards."""
        lx, ly, lw, lh = self.boxes[left]
        rx, ry, rw, rh = self.boxes[right]
        middle = (max(ly, ry) + min(ly + lh, ry + rh)) / 2
        arrows = []
        for i, edge in enumerate(group):
            y = middle + (i - (len(group) - 1) / 2) * 6
            x0, x1 = (lx + lw, rx) if edge.a == left else (rx, lx + lw)
            spot = _Spot((lx + lw + rx) / 2, y - 5.5 if i < len(group) / 2 else y + 5.5, "middle")
            path, points = f"M{_n(x0)},{_n(y)}H{_n(x1)}", _line((x0, y), (x1, y))
            arrows.append(self._arrow(edge, (x0, y), path, points, (x1, y), (x0, y), (spot,)))
        return arrows

    def _arcs(self, left: str, right: str, group: list[_Edge]) -> list[_Arrow]:
        """Arcs between non-neighbours of a row: over the row rightwards, under it leftwards."""
        arrows = []
        for edge in group:
            over = edge.a == left
            sx, sy, sw, sh = self.boxes[edge.a]
            tx, ty, tw, th = self.boxes[edge.b]
            offset = 4 if over else -4
            y0, y1 = (sy, ty) if over else (sy + sh, ty + th)
            x0, x1 = sx + sw / 2 + offset, tx + tw / 2 - offset
            bend = y0 - ARC * 4 / 3 if over else y0 + ARC * 4 / 3
            path = f"M{_n(x0)},{_n(y0)}C{_n(x0)},{_n(bend)} {_n(x1)},{_n(bend)} {_n(x1)},{_n(y1)}"
            spot = _Spot((x0 + x1) / 2, y0 - ARC - 4 if over else y0 + ARC + 4, "middle")
            points = _cubic((x0, y0), (x0, bend), (x1, bend), (x1, y1))
            arrows.append(self._arrow(edge, (x0, y0), path, points, (x1, y1), (x1, bend), (spot,)))
        return arrows

    def _above(self, upper: str, lower: str, group: list[_Edge]) -> list[_Arrow]:
        """Arrows across the gap between consecutive rows: straight where the boxes overlap, else S-curves."""
        ux, uy, uw, uh = self.boxes[upper]
        lx, ly, lw, lh = self.boxes[lower]
        low, high = max(ux, lx) + 4, min(ux + uw, lx + lw) - 4
        bottom, top = uy + uh, ly
        middle = (bottom + top) / 2
        arrows = []
        for i, edge in enumerate(group):
            if high - low >= 6:
                xs = (low + (high - low) * (i + 1) / (len(group) + 1),) * 2
            else:
                offset = (i - (len(group) - 1) / 2) * 8
                xs = (ux + uw / 2 + offset, lx + lw / 2 + offset)
            (x0, y0), (x1, y1) = ((xs[0], bottom), (xs[1], top)) if edge.a == upper else ((xs[1], top), (xs[0], bottom))
            if edge.history is not None:
                # The history marker sits on its compound's border where this arrow meets it.
                self.history_at[edge.history] = (x1, y1)
                y1 += HISTORY_RADIUS if edge.b == upper else -HISTORY_RADIUS
            path = f"M{_n(x0)},{_n(y0)}C{_n(x0)},{_n(middle)} {_n(x1)},{_n(middle)} {_n(x1)},{_n(y1)}"
            mx = (x0 + x1) / 2
            spots = (_Spot(mx + 3, middle, "start"), _Spot(mx - 3, middle, "end"))
            points = _cubic((x0, y0), (x0, middle), (x1, middle), (x1, y1))
            arrows.append(_Arrow(edge, path, (x1, y1), (x1, middle), spots, points))
        return arrows

    def _gutter(self, parent: str | None, edges: list[_Edge], cells: dict[str, tuple[int, int]]) -> list[_Arrow]:
        """Arrows along lanes right of the parent's children, the longest outermost; no labels."""
        edges = sorted(edges, key=lambda e: abs(cells[e.a][0] - cells[e.b][0]))
        ends: dict[str, list[tuple[float, int]]] = {}
        for lane, edge in enumerate(edges):
            for here, there in ((edge.a, edge.b), (edge.b, edge.a)):
                ends.setdefault(here, []).append((self.boxes[there][1], lane))
        attach: dict[tuple[str, int], float] = {}
        for state_id, others in ends.items():
            x, y, w, h = self.boxes[state_id]
            for j, (_, lane) in enumerate(sorted(others)):
                attach[(state_id, lane)] = y + h * (j + 1) / (len(others) + 1)
        arrows = []
        for lane, edge in enumerate(edges):
            x0 = self.boxes[edge.a][0] + self.boxes[edge.a][2]
            x1 = self.boxes[edge.b][0] + self.boxes[edge.b][2]
            y0, y1 = attach[(edge.a, lane)], attach[(edge.b, lane)]
            lane_x = self.content_right[parent] + 4 + LANE * lane
            turn = 4.0 if y1 > y0 else -4.0
            path = (f"M{_n(x0)},{_n(y0)}H{_n(lane_x - 4)}Q{_n(lane_x)},{_n(y0)} {_n(lane_x)},{_n(y0 + turn)}"
                    f"V{_n(y1 - turn)}Q{_n(lane_x)},{_n(y1)} {_n(lane_x - 4)},{_n(y1)}H{_n(x1)}")
            points = _line((x0, y0), (lane_x, y0)) + _line((lane_x, y0), (lane_x, y1)) + _line((lane_x, y1), (x1, y1))
            arrows.append(self._arrow(edge, (x0, y0), path, points, (x1, y1), (lane_x - 4, y1), ()))
        return arrows

    # -- labels ----------------------------------------------------------------------------

    def labels(self) -> list[tuple[_Arrow, str, _Spot]]:
        """Each arrow's label where it fits: in its parent, clear of boxes, markers, other arrows and labels."""
        placed: list[tuple[float, float, float, float]] = []
        out = []
        for arrow in self.arrows:
            parent = self.parent[arrow.edge.a]
            blocked = self._obstacles(parent) + placed
            lines = [p for other in self.arrows if other is not arrow and self.parent[other.edge.a] == parent
                     for p in other.points]
            for text, spot in itertools.product(_label_texts(arrow.edge), arrow.spots):
                rect = _label_rect(text, spot)
                if (_inside(rect, self.inner[parent]) and not any(_overlap(rect, other) for other in blocked)
                        and not any(rect[0] < x < rect[2] and rect[1] < y < rect[3] for x, y in lines)):
                    placed.append(rect)
                    out.append((arrow, text, spot))
                    break
        return out

    def _obstacles(self, parent: str | None) -> list[tuple[float, float, float, float]]:
        """What a label among the children of `parent` must not cover: their boxes and marks, the parent's title."""
        children = [c for row in self.rows[parent] for c in row]
        out = [_corners(self.boxes[c]) for c in children]
        for c in children:
            x, y, w, h = self.boxes[c]
            dot_y = y + (h if self.states[c]["kind"] in _SIMPLE else TITLE_HEIGHT) / 2
            out += [(x - 3, dot_y - 3, x + 3, dot_y + 3)] if self.states[c]["initial"] else []
        out += [(hx - HISTORY_RADIUS, hy - HISTORY_RADIUS, hx + HISTORY_RADIUS, hy + HISTORY_RADIUS)
                for h, (hx, hy) in self.history_at.items() if self.history_owner[h] in children]
        if parent is not None:
            x, y, _, _ = self.boxes[parent]
            title = _short_name(parent, self.parent[parent])
            out.append((x, y, x + 9 + _text_width(title, TITLE_FONT), y + TITLE_HEIGHT))
        return out


def _line(start: tuple[float, float], end: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Points 2 px apart or closer from `start` to `end`."""
    count = max(1, int(((end[0] - start[0]) ** 2 + (end[1] - start[1]) ** 2) ** 0.5 / 2))
    return tuple((start[0] + (end[0] - start[0]) * i / count, start[1] + (end[1] - start[1]) * i / count)
                 for i in range(count + 1))


def _cubic(*controls: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Points along the cubic Bézier curve of the four `controls`."""
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = controls
    count = max(2, int(sum(abs(a[0] - b[0]) + abs(a[1] - b[1]) for a, b in zip(controls, controls[1:])) / 2))
    out = []
    for i in range(count + 1):
        t = i / count
        a, b, c, d = (1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t ** 3
        out.append((a * x0 + b * x1 + c * x2 + d * x3, a * y0 + b * y1 + c * y2 + d * y3))
    return tuple(out)


def _label_texts(edge: _Edge) -> list[str]:
    """The label in full, then its first part and an ellipsis."""
    parts = list(dict.fromkeys(_label(t) for t in edge.transitions))
    return [", ".join(parts)] + ([f"{parts[0]}, …"] if len(parts) > 1 else [])


def _label_rect(text: str, spot: _Spot) -> tuple[float, float, float, float]:
    width = _text_width(text, LABEL_FONT)
    left = {"start": spot.x, "middle": spot.x - width / 2, "end": spot.x - width}[spot.anchor]
    return left - 1, spot.y - LABEL_FONT / 2, left + width + 1, spot.y + LABEL_FONT / 2


def _corners(box: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    x, y, w, h = box
    return x, y, x + w, y + h


def _inside(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return b[0] <= a[0] and a[2] <= b[2] and b[1] <= a[1] and a[3] <= b[3]


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _n(value: float) -> str:
    return f"{value:.1f}".rstrip("0").rstrip(".")


def _e(text: str) -> str:
    return html.escape(text, quote=True)


# -- drawing -------------------------------------------------------------------------------

_BOX_STYLE = {  # (simple, active) -> fill, stroke, stroke width [px], text colour
    (True, False): ("#ffffff", "#9aa0a6", 1.0, "#333333"),
    (True, True): ("#ffa94d", "#d9480f", 2.2, "#1a1a1a"),
    (False, False): ("#f4f5f7", "#b4b9bf", 1.0, "#555555"),
    (False, True): ("#fff0de", "#e8590c", 2.0, "#a63b00"),
}
_ARROW_COLOUR = {False: "#8c8c8c", True: "#d9480f"}
"""An arrow is drawn in the warm colour while the box it starts from is active."""
_LABEL_COLOUR = {False: "#666666", True: "#c2410c"}


def _text(x: float, y: float, text: str, size: float, room: float, anchor: str, extra: str = "") -> str:
    """A text element, squeezed to `room` [px] if it would not fit."""
    squeeze = f' textLength="{_n(room)}" lengthAdjust="spacingAndGlyphs"' if _text_width(text, size) > room else ""
    return (f'<text x="{_n(x)}" y="{_n(y + size * 0.35)}" font-size="{_n(size)}" text-anchor="{anchor}"'
            f'{squeeze}{extra}>{_e(text)}</text>')


def _state_svg(chart: _Chart, state_id: str, active: bool) -> str:
    state = chart.states[state_id]
    x, y, w, h = chart.boxes[state_id]
    simple = state["kind"] in _SIMPLE
    fill, stroke, stroke_width, ink = _BOX_STYLE[(simple, active)]
    name = _short_name(state_id, chart.parent[state_id])
    tooltip = "\n".join([state_id] + [f"{t['source']} → {t['target']}: {_describe_transition(t)} (not drawn)"
                                      for t in chart.quiet.get(state_id, [])])
    parts = [f'<g class="state" data-state="{_e(state_id)}" data-active="{str(active).lower()}">',
             f"<title>{_e(tooltip)}</title>",
             f'<rect x="{_n(x)}" y="{_n(y)}" width="{_n(w)}" height="{_n(h)}" rx="{5 if simple else 6}" '
             f'fill="{fill}" stroke="{stroke}" stroke-width="{_n(stroke_width)}"/>']
    if state["kind"] == "final":
        parts.append(f'<rect x="{_n(x + 3)}" y="{_n(y + 3)}" width="{_n(w - 6)}" height="{_n(h - 6)}" rx="3" '
                     f'fill="none" stroke="{stroke}"/>')
    if simple:
        parts.append(_text(x + w / 2, y + h / 2, name, FONT, w - 2 * LEAF_PAD, "middle", f' fill="{ink}"'))
    else:
        parts.append(_text(x + 7, y + TITLE_HEIGHT / 2 + 0.5, name, TITLE_FONT, w - 14, "start",
                           f' fill="{ink}" font-weight="bold"'))
    for divider_x, top, bottom in chart.dividers.get(state_id, []):
        parts.append(f'<line x1="{_n(divider_x)}" y1="{_n(top)}" x2="{_n(divider_x)}" y2="{_n(bottom)}" '
                     f'stroke="{stroke}" stroke-dasharray="4 3"/>')
    if state["initial"]:
        parts.append(f'<circle cx="{_n(x)}" cy="{_n(y + (h if simple else TITLE_HEIGHT) / 2)}" r="3" fill="#222"/>')
    return "".join(parts) + "</g>"


def _history_svg(chart: _Chart, history_id: str) -> str:
    hx, hy = chart.history_at[history_id]
    return (f'<g class="history" data-state="{_e(history_id)}">'
            f"<title>{_e(history_id)}: history of {_e(chart.history_owner[history_id])}</title>"
            f'<circle cx="{_n(hx)}" cy="{_n(hy)}" r="{_n(HISTORY_RADIUS)}" fill="#ffffff" stroke="#666666"/>'
            + _text(hx, hy, "H", 8.0, 2 * HISTORY_RADIUS, "middle", ' fill="#333333" font-weight="bold"') + "</g>")


def _arrow_svg(arrow: _Arrow, active: bool) -> str:
    colour = _ARROW_COLOUR[active]
    (tx, ty), (fx, fy) = arrow.tip, arrow.toward
    length = max(1e-9, ((tx - fx) ** 2 + (ty - fy) ** 2) ** 0.5)
    dx, dy = (tx - fx) / length, (ty - fy) / length
    bx, by = tx - 5 * dx, ty - 5 * dy
    head = f"{_n(tx)},{_n(ty)} {_n(bx - 2.5 * dy)},{_n(by + 2.5 * dx)} {_n(bx + 2.5 * dy)},{_n(by - 2.5 * dx)}"
    tooltip = "\n".join(f"{t['source']} → {t['target']}: {_describe_transition(t)}" for t in arrow.edge.transitions)
    return (f'<g class="transition" data-source="{_e(arrow.edge.a)}" data-target="{_e(arrow.edge.b)}">'
            f"<title>{_e(tooltip)}</title>"
            f'<path d="{arrow.path}" fill="none" stroke="{colour}" stroke-width="{1.4 if active else 1}"/>'
            f'<polygon points="{head}" fill="{colour}"/></g>')


def _label_svg(text: str, spot: _Spot, active: bool) -> str:
    return _text(spot.x, spot.y, text, LABEL_FONT, _text_width(text, LABEL_FONT), spot.anchor,
                 f' class="transition-label" fill="{_LABEL_COLOUR[active]}" stroke="#ffffff" stroke-width="2.5"'
                 ' paint-order="stroke"')


@dataclass(frozen=True)
class _Drawing:
    """A chart's SVG in pieces, each in both colourings: (id whose activity picks one or None, inactive, active)."""

    head: str
    pieces: tuple[tuple[str | None, str, str], ...]


@functools.lru_cache(maxsize=16)
def _drawing(document_json: str, width: int) -> _Drawing:
    chart = _Chart(json.loads(document_json), width)
    head = (f'<svg xmlns="http://www.w3.org/2000/svg" class="state-chart" width="{width}" '
            f'height="{_n(chart.height)}" viewBox="0 0 {width} {_n(chart.height)}" '
            f'style="max-width:100%;height:auto" font-family="{_e(_FONT_FAMILY)}">')
    pieces = [(s, _state_svg(chart, s, False), _state_svg(chart, s, True)) for s in chart.boxes]
    pieces += [(None, svg, svg) for svg in map(functools.partial(_history_svg, chart), chart.history_at)]
    pieces += [(a.edge.a, _arrow_svg(a, False), _arrow_svg(a, True)) for a in chart.arrows]
    pieces += [(a.edge.a, _label_svg(text, spot, False), _label_svg(text, spot, True))
               for a, text, spot in chart.labels()]
    return _Drawing(head, tuple(pieces))


def chart_svg(document: dict[str, Any], active: Iterable[str], width: int = 440) -> str:
    """The chart of `document` (as `chart_document` gives it) as an inline `<svg>`, `width` px wide.

    Every state is a `<g class="state" data-state=ID data-active="true|false">`; those in
    `active` (the active ids, root to leaf) are filled orange with a bold border. The
    layout is computed once per document and width; later calls only recolour it.
    """
    drawing = _drawing(json.dumps(document, sort_keys=True), int(width))
    active = set(active)
    body = "".join(hot if key in active else cold for key, cold, hot in drawing.pieces)
    return drawing.head + body + "</svg>"
