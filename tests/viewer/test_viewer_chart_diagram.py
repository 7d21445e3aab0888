"""The state chart drawn as SVG (`chart_diagram`) and its panel (`chart_panel`), on the shipped charts.

The SVG is parsed as XML; a state's box is the first `rect` of its `g.state`, in pixels.
"""

import copy
import html
import itertools
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tutelage.memory.procedural import ProceduralMemory
from tutelage.sequencing.chart import chart_document, session_chart_class
from tutelage.viewer.chart_diagram import chart_svg
from tutelage.viewer.chart_panel import ChartPanel
from tutelage.viewer.panels import View
from tutelage.viewer.run_record import RunRecord

NS = "{http://www.w3.org/2000/svg}"
TASKS = ["stacking", "pouring"]


@pytest.fixture(scope="module", params=TASKS)
def document(request):
    return chart_document(session_chart_class(ProceduralMemory.shipped(request.param)))


def walk(states, parent=None):
    """(state, parent id) of every state of a document, parents first."""
    for state in states:
        yield state, parent
        yield from walk(state["children"], state["id"])


def reproducing(document) -> list[str]:
    """Active ids, root to leaf, while the first sequence runs its learned skill and the gaze is on L2."""
    parents = {state["id"]: parent for state, parent in walk(document["states"])}
    movement = next(s for s, _ in walk(document["states"]) if s["id"] == "movement")
    sequence = movement["children"][0]["id"]
    leaf = f"{sequence}_skill"
    path = [leaf]
    while parents[path[-1]] is not None:
        path.append(parents[path[-1]])
    return path[::-1] + ["gaze", "gaze_L2"]


def parse(svg: str) -> ET.Element:
    return ET.fromstring(svg)


def groups(root: ET.Element) -> dict[str, ET.Element]:
    return {g.get("data-state"): g for g in root.iter(f"{NS}g") if g.get("class") == "state"}


def boxes(root: ET.Element) -> dict[str, tuple[float, float, float, float]]:
    """(x0, y0, x1, y1) of every state's box [px]."""
    out = {}
    for state_id, group in groups(root).items():
        rect = group.find(f"{NS}rect")
        x, y, w, h = (float(rect.get(k)) for k in ("x", "y", "width", "height"))
        out[state_id] = (x, y, x + w, y + h)
    return out


def test_the_svg_is_well_formed_with_one_group_per_state(document):
    root = parse(chart_svg(document, []))
    ids = [state["id"] for state, _ in walk(document["states"])]
    drawn = [g.get("data-state") for g in root.iter(f"{NS}g") if g.get("class") == "state"]
    assert root.tag == f"{NS}svg" and root.get("width") == "440"
    assert sorted(drawn) == sorted(ids) and len(drawn) == len(set(drawn))
    for state_id, group in groups(root).items():
        assert group.find(f"{NS}title").text.split("\n")[0] == state_id


def test_exactly_the_active_states_are_highlighted(document):
    for active in (reproducing(document), ["observing", "segmenting"], ["failure", "grasp_failed"]):
        root = parse(chart_svg(document, active))
        flagged = {state_id for state_id, g in groups(root).items() if g.get("data-active") == "true"}
        assert flagged == set(active)
        assert all(g.get("data-active") == "false" for state_id, g in groups(root).items() if state_id not in active)
        fills = {state_id: g.find(f"{NS}rect").get("fill") for state_id, g in groups(root).items()}
        widths = {state_id: float(g.find(f"{NS}rect").get("stroke-width")) for state_id, g in groups(root).items()}
        for state_id in fills:
            if state_id in active:
                assert widths[state_id] >= 2.0, state_id
                assert int(fills[state_id][1:3], 16) > int(fills[state_id][5:7], 16), f"{state_id} is not warm"
            else:
                assert widths[state_id] == 1.0, state_id
                assert int(fills[state_id][1:3], 16) <= int(fills[state_id][5:7], 16), f"{state_id} is warm"


def test_only_the_colours_change_with_the_active_states(document):
    def geometry(svg: str) -> str:
        return re.sub(r'(data-active|fill|stroke|stroke-width)="[^"]*"', "", svg)

    moving, watching = chart_svg(document, reproducing(document)), chart_svg(document, ["observing", "watching"])
    assert moving != watching and geometry(moving) == geometry(watching)
    assert chart_svg(copy.deepcopy(document), reproducing(document)) == moving


@pytest.mark.parametrize("width", [440, 360, 320])
def test_every_box_lies_in_its_parent_and_the_chart_fits_the_width(document, width):
    root = parse(chart_svg(document, [], width))
    box = boxes(root)
    height = float(root.get("height"))
    assert root.get("viewBox") == f"0 0 {width} {root.get('height')}"
    for state, parent in walk(document["states"]):
        x0, y0, x1, y1 = box[state["id"]]
        assert 0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height, state["id"]
        if parent is not None:
            px0, py0, px1, py1 = box[parent]
            assert px0 < x0 and x1 < px1 and py0 < y0 and y1 < py1, f"{state['id']} leaves {parent}"


def test_no_two_siblings_overlap(document):
    box = boxes(parse(chart_svg(document, [])))
    siblings: dict = {}
    for state, parent in walk(document["states"]):
        siblings.setdefault(parent, []).append(state["id"])
    for ids in siblings.values():
        for a, b in itertools.combinations(ids, 2):
            (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = box[a], box[b]
            assert ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0, f"{a} overlaps {b}"


def test_the_regions_of_the_parallel_state_sit_side_by_side(document):
    root = parse(chart_svg(document, []))
    box = boxes(root)
    reproduce = next(s for s, _ in walk(document["states"]) if s["kind"] == "parallel")
    regions = [child["id"] for child in reproduce["children"]]
    assert regions == ["movement", "gaze"]
    (mx0, my0, mx1, my1), (gx0, gy0, gx1, gy1) = box["movement"], box["gaze"]
    assert mx1 < gx0 and my0 < gy1 and gy0 < my1
    divider = groups(root)["reproduce"].find(f"{NS}line")
    assert divider.get("stroke-dasharray") and mx1 < float(divider.get("x1")) < gx0


def test_initial_final_and_history_states_are_marked(document):
    root = parse(chart_svg(document, []))
    for state, _ in walk(document["states"]):
        group = groups(root)[state["id"]]
        assert (group.find(f"{NS}circle") is not None) == state["initial"], state["id"]
        assert len(group.findall(f"{NS}rect")) == (2 if state["kind"] == "final" else 1), state["id"]
    histories = {g.get("data-state"): g for g in root.iter(f"{NS}g") if g.get("class") == "history"}
    expected = {h for state, _ in walk(document["states"]) for h in state["history"]}
    assert set(histories) == expected and len(expected) >= 1
    assert all(g.find(f"{NS}text").text == "H" and g.find(f"{NS}circle") is not None for g in histories.values())


def test_transitions_between_siblings_are_arrows_with_their_events(document):
    root = parse(chart_svg(document, []))
    parents = {state["id"]: parent for state, parent in walk(document["states"])}
    owners = {h: state["id"] for state, _ in walk(document["states"]) for h in state["history"]}
    arrows = {}
    for g in root.iter(f"{NS}g"):
        if g.get("class") == "transition":
            # two arrows may join the same siblings: into a compound, and into its history marker
            arrows.setdefault((g.get("data-source"), g.get("data-target")), []).extend(g.find(f"{NS}title").text.split("\n"))
    for transition in document["transitions"]:
        source, target = transition["source"], owners.get(transition["target"], transition["target"])
        if transition["internal"] or source == target or parents[source] != parents[target]:
            continue
        names: dict = {}
        for event in transition["events"]:  # done.state.x is the alias of done_state_x
            names.setdefault(event.replace(".", "_"), event)
        events = ", ".join(names.values()) or "(eventless)"
        guards = f" [{', '.join(transition['guards'])}]" if transition["guards"] else ""
        assert f"{transition['source']} → {transition['target']}: {events}{guards}" in arrows[(source, target)]
    # A transition out of a compound is drawn from the sibling holding it: the steps' failures leave reproduce.
    into_failure = arrows[("reproduce", "failure")]
    assert any(line.endswith("_reach → reach_failed: failed [is_own]") for line in into_failure)
    labels = [t.text for t in root.iter(f"{NS}text") if t.get("class") == "transition-label"]
    assert "segment_started" in labels and "converged" in labels


def panel_view(document, time: float) -> View:
    """A record of a short session holding the real chart: samples at 0.5, 5 and 6 s, with transitions."""
    record = RunRecord("stacking", {"seed": 0}, 20.0)
    record.header["chart"] = document
    sequence = reproducing(document)[2]
    record.header["chart_transitions"] = [
        {"t": 1.0, "event": "segment_started", "source": "watching", "target": "segmenting"},
        {"t": 2.5, "event": "segment_ended", "source": "segmenting", "target": "confirm"},
        {"t": 3.0, "event": "left_hand_raised", "source": "confirm", "target": "learn"},
        {"t": 3.0, "event": None, "source": "learn", "target": "await_instruction"},
        {"t": 4.0, "event": "left_hand_raised", "source": "await_instruction", "target": sequence},
        {"t": 4.5, "event": "converged", "source": f"{sequence}_reach", "target": f"{sequence}_grasp"},
        {"t": 5.0, "event": "converged", "source": f"{sequence}_grasp", "target": f"{sequence}_lift"},
        {"t": 6.0, "event": "converged", "source": f"{sequence}_lift", "target": f"{sequence}_skill"},
    ]
    lifting = [s.replace("_skill", "_lift") for s in reproducing(document)[:-1]] + ["gaze_L1"]
    for t, states in ((0.5, ["observing", "watching"]), (5.0, lifting), (6.0, reproducing(document))):
        record.add_sample(t, [], np.zeros((0, 4, 4)), {"states": states})
    return View(record, record.sample(record.index_at(time)))


def panel_text(content: str) -> list[str]:
    return html.unescape(re.search(r"<pre[^>]*>(.*)</pre>", content, re.S).group(1)).split("\n")


def test_the_chart_panel_shows_the_chart_and_the_last_transitions_up_to_the_shown_time(document):
    panel = ChartPanel()
    view = panel_view(document, 5.0)
    sequence = reproducing(document)[2]
    assert panel.title == "State chart" and panel.has_data(view)
    content = panel.render(view)
    svg = parse(content[: content.index("</svg>") + len("</svg>")])
    flagged = {state_id for state_id, g in groups(svg).items() if g.get("data-active") == "true"}
    assert flagged == set(view.sample.state["states"]) and f"{sequence}_lift" in flagged
    assert panel_text(content) == [
        "2.50 s  segment_ended: segmenting → confirm",
        "3.00 s  left_hand_raised: confirm → learn",
        "3.00 s  (eventless): learn → await_instruction",
        f"4.00 s  left_hand_raised: await_instruction → {sequence}",
        f"4.50 s  converged: {sequence}_reach → {sequence}_grasp",
        f"5.00 s  converged: {sequence}_grasp → {sequence}_lift",
        f"active: reproduce › movement › {sequence} › {sequence}_steps › {sequence}_lift;"
        " reproduce › gaze › gaze_L1",
    ]
    at_start = panel_text(panel.render(panel_view(document, 0.5)))
    assert at_start == ["no transition yet", "active: observing › watching"]
    assert panel_text(panel.render(panel_view(document, 6.0)))[-2].startswith("6.00 s  converged")


def test_the_chart_panel_has_no_data_without_a_chart(document):
    view = panel_view(document, 5.0)
    view.record.header["chart"] = None
    assert not ChartPanel().has_data(view)
    del view.record.header["chart"]
    assert not ChartPanel().has_data(view)
