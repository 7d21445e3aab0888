"""The viewer in a real browser: headless Chromium driven over the DevTools protocol.

The live attention run (head camera: the tutor taps, shakes, points; the robot
attends) with a skill learned from synthesised demonstrations is served on a loopback
port the server binds itself (port 0) and opened in two browser windows of Chromium,
whose DevTools port is likewise chosen by Chromium (tabs of one window would be
throttled in the background). The test waits for the panels, closes one window and
checks that the run and the other window go on, pauses and steps back with the page's
buttons, shows the still scene at 1 s and reads the panels' text (the camera panel's
caption names the session's own detections) and the scene tree from the page and checks
the screenshot's 3-D canvas (not blank, the red and green objects in it), then returns
to the live end.

The second test drives a learned session: `tutelage view short_lesson.toml --learn
stacking` (two demonstrations remembered, a third asked for, then the one-handed
stacking), its run waiting for the page to connect. While it runs, the states the chart
panel's diagram highlights are read as they change (observing, segmenting, confirm, ...,
reproduce); then, paused at three moments (a demonstration under way, the skill just
learned, the learned movement), the test checks the highlight against the session's
configuration, the learning panel's remembered demonstrations and request, the scene's
skill, tracked path and tutor body, and that the screenshots differ in the panels and
the 3-D view. Every wait is on a condition, with a bound. The screenshots stay in the
test's temporary directory (their paths are printed).
"""

import base64
import json
import shutil
import subprocess
import time
import urllib.request

import cv2
import numpy as np
import pytest
from websockets.sync.client import connect

from tutelage import cli
from tutelage.architecture.cli import plan_run
from tutelage.architecture.scenario_runs import SCENARIOS
from tutelage.viewer.app import Viewer
from tutelage.viewer.learning import load_skill_source
from tutelage.viewer.recorder import RunRecorder
from tutelage.viewer.scenarios import LiveRun

CHROMIUM = shutil.which("chromium")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed (.ci/run installs it)"),
]
WIDTH, HEIGHT = 1280, 860
PANELS = ["Playback", "Saliency", "Head camera", "Memory (POM)", "Active tasks", "Progress log",
          "Task-space pool (eq. 8)", "Segmentation f(t)"]
RUN_GOES_ON = 20
"""Samples (1 s of simulated time at 20 Hz) the run must record after a tab closed."""


def wait_until(predicate, what: str, timeout: float = 45.0, poll: float = 0.1):
    """`predicate()`'s first truthy value, polled until `timeout` [s] of wall time; else an AssertionError."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(poll)


class Tab:
    """One page target, driven over its DevTools WebSocket."""

    def __init__(self, target: dict) -> None:
        self.id = target["id"]
        self.socket = connect(target["webSocketDebuggerUrl"], max_size=64 * 1024 * 1024, open_timeout=10)
        self._next = 0

    def call(self, method: str, **params) -> dict:
        self._next += 1
        self.socket.send(json.dumps({"id": self._next, "method": method, "params": params}))
        while True:
            message = json.loads(self.socket.recv(timeout=60))
            if message.get("id") == self._next:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message["result"]

    def evaluate(self, expression: str):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def text(self) -> str:
        """The page's text (textContent of the app's root: no layout, cheap while the scene moves)."""
        return self.evaluate("(() => { const root = document.getElementById('root'); return root ? root.textContent : ''; })()")

    def wait_for(self, predicate, what: str, timeout: float = 45.0):
        try:
            return wait_until(predicate, what, timeout, poll=0.25)
        except AssertionError as error:
            raise AssertionError(f"{error}; page text:\n{self.text()}") from None

    def click(self, label: str) -> None:
        clicked = self.evaluate(
            "(() => { const b = [...document.querySelectorAll('button')].find(b => b.innerText.trim() === "
            f"{json.dumps(label)}); if (b) b.click(); return !!b; }})()")
        assert clicked, f"no button {label!r} on the page"

    def screenshot(self, path) -> np.ndarray:
        png = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        path.write_bytes(png)
        print(f"screenshot: {path}")
        return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]

    def close(self) -> None:
        self.socket.close()


class Chromium:
    """Headless Chromium with a fresh profile and DevTools on a loopback port of its choosing.

    With `--remote-debugging-port=0` Chromium binds a free port itself and writes it to
    `DevToolsActivePort` in the profile (first line), so no other process can take it
    between choosing and binding.
    """

    def __init__(self, profile) -> None:
        active_port = profile / "DevToolsActivePort"
        self.process = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run",
             "--enable-unsafe-swiftshader",  # WebGL on the CPU (newer Chromium no longer falls back silently)
             f"--user-data-dir={profile}", "--remote-debugging-port=0",
             "--remote-debugging-address=127.0.0.1", f"--window-size={WIDTH},{HEIGHT}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            self.port = wait_until(lambda: self._devtools_port(active_port), "chromium's DevTools port", 30.0)
            version = self._get("/json/version")
        except BaseException:
            self._end_process()
            raise
        self.browser = Tab({"id": "browser", "webSocketDebuggerUrl": version["webSocketDebuggerUrl"]})

    def _devtools_port(self, active_port) -> int | None:
        """The port in `active_port` once Chromium has written it; None before."""
        if self.process.poll() is not None:
            raise RuntimeError(f"chromium exited with status {self.process.returncode} before opening DevTools")
        try:
            first = active_port.read_text().splitlines()[0]
        except (OSError, IndexError):
            return None
        return int(first) if first.isdigit() else None

    def _get(self, path: str):
        with urllib.request.urlopen(f"http://127.0.0.1:{self.port}{path}", timeout=10) as response:
            return json.loads(response.read().decode())

    def open(self, url: str, width: int = WIDTH, height: int = HEIGHT) -> Tab:
        """`url` in a new window (a background tab of a window would be throttled)."""
        target = self.browser.call("Target.createTarget", url=url, newWindow=True)["targetId"]
        tab = Tab(next(t for t in self._get("/json/list") if t["id"] == target))
        tab.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)
        return tab

    def close_tab(self, tab: Tab) -> None:
        tab.close()
        self.browser.call("Target.closeTarget", targetId=tab.id)

    def quit(self) -> None:
        self.browser.close()
        self._end_process()

    def _end_process(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


@pytest.fixture
def live_viewer():
    """The live attention run (head camera) and a synthetic skill, served on a port the server binds (0)."""
    options = {"sensor": "camera", "seed": 0}
    recorder = RunRecorder("attention", options)
    live = LiveRun(SCENARIOS["attention"], options, recorder, speed=1.0, echo=None)
    # software WebGL: plain lighting (the HDRI environment stalls it for seconds) and 10 scene updates a second
    viewer = Viewer(recorder.record, live=True, port=0, skill=load_skill_source("synthetic:stacking"), fps=10.0,
                    environment_map=False)
    live.start()
    yield viewer, live
    live.stop()
    viewer.stop()


def _scene_state(tab: Tab) -> dict:
    """Scene node name -> label text (or "") from the page's scene tree (viser's test hook)."""
    return tab.evaluate(
        "(() => { const t = window.__viserSceneTree; if (!t) return null; const s = t.getState(); const out = {};"
        " for (const k of Object.keys(s)) { const p = s[k] && s[k].message && s[k].message.props;"
        " out[k] = (p && typeof p.text === 'string') ? p.text : ''; } return out; })()") or {}


def _canvas_checks(image: np.ndarray) -> dict:
    """Of the 3-D view left of the panel, below the notification: spread, colours, red and green pixels."""
    view = image[int(0.2 * HEIGHT): int(0.95 * HEIGHT), : int(0.6 * WIDTH)].astype(int)
    r, g, b = view[..., 0], view[..., 1], view[..., 2]
    return {
        "std": float(view.std()),
        "colours": len(np.unique(view.reshape(-1, 3), axis=0)),
        "red": int(((r > 150) & (g < 80) & (b < 80)).sum()),
        "green": int(((g > 120) & (r < 90) & (b < 110)).sum()),
    }


def _still_canvas(tab: Tab, path, timeout: float = 30.0) -> dict:
    """The `_canvas_checks` of screenshots of a still page until it is drawn with red and green, or `timeout` [s].

    The software renderer takes seconds to draw a still scene on a loaded machine; the
    last screenshot stays at `path`.
    """
    deadline = time.monotonic() + timeout
    while True:
        checks = _canvas_checks(tab.screenshot(path))
        drawn = checks["std"] > 15 and checks["colours"] > 300 and checks["red"] > 30 and checks["green"] > 30
        if drawn or time.monotonic() > deadline:
            return checks
        time.sleep(0.5)


def test_live_view_in_two_tabs(tmp_path, live_viewer):
    viewer, live = live_viewer
    chromium = Chromium(tmp_path / "profile")
    try:
        started = time.monotonic()
        first = chromium.open(viewer.url)
        second = chromium.open(viewer.url, width=640, height=480)
        for tab in (first, second):
            tab.wait_for(lambda tab=tab: "Progress log" in tab.text(), "the panels")
        print(f"panels after {time.monotonic() - started:.1f} s, at sim {viewer.record.duration:.1f} s")

        chromium.close_tab(second)
        samples, shown = len(viewer.record), first.text()
        wait_until(lambda: live.done or len(viewer.record) > samples + RUN_GOES_ON, "the run to go on after a tab closed")
        assert live.error is None and not live.done, "the run is still going"
        first.wait_for(lambda: first.text() != shown, "the other tab to keep updating")

        first.click("pause")  # a still page answers the reads below quickly
        first.wait_for(lambda: "· paused" in first.text(), "the pause")
        first.wait_for(lambda: all(p in first.text() for p in PANELS), "every panel")
        first.wait_for(lambda: "/objects/red" in _scene_state(first), "the objects in the scene")
        index = int(first.text().split("sample ")[1].split(" /")[0])
        first.click("◀ step")
        first.wait_for(lambda: f"sample {index - 1} /" in first.text(), "a step back")

        viewer.player.seek(1.0)  # a still view early in the run, before the tutor's hands reach the objects
        first.wait_for(lambda: "t = 1.00 s" in first.text(), "the view at 1 s")
        sample = viewer.record.sample(viewer.record.index_at(1.0))
        frame = viewer.record.camera_at(sample.time)
        detected = "detected: " + (", ".join(d["label"] for d in frame.detections) or "nothing")
        first.wait_for(lambda: detected in first.text(), f"the camera panel's caption {detected!r}")
        at_one = sample.state
        linked = ", ".join(f"{role} = {name or 'world'}" for role, name in sorted(at_one["linked"].items()))
        text = first.text()
        for expected in ["L2.top@L1.bottom", "selected", "hand ~ red", "start 0.8", f"linked: {linked}"]:
            assert expected in text, f"{expected!r} not on the page"
        scene = _scene_state(first)
        for node in ["/robot/l_hand", "/robot/torso", "/camera", "/objects/green", "/objects/blue", "/features/red/top",
                     "/static/table", "/gaze/point", "/skill/envelope", "/schema/left", "/tutor/tutor.head",
                     "/tutor/bones"]:
            assert node in scene, f"scene node {node} missing"
        for role, name in at_one["linked"].items():
            if name is not None:
                assert scene[f"/objects/{name}/label"] == f"{name} · {role}", "the bound objects' labels"
        assert scene["/features/red/top/label"] == "top" and scene["/tutor/tutor.head/label"] == "tutor"
        assert scene["/gaze/point/label"].startswith("gaze: ")
        checks = _still_canvas(first, tmp_path / "still.png")
        print(f"still after {time.monotonic() - started:.1f} s, canvas: {checks}")
        assert checks["std"] > 15 and checks["colours"] > 300, f"the 3-D canvas looks blank: {checks}"
        assert checks["red"] > 30 and checks["green"] > 30, f"red and green are not in the view: {checks}"

        first.click("live")
        first.wait_for(lambda: "· live" in first.text(), "following the live run again")
        first.screenshot(tmp_path / "live.png")
        print(f"done after {time.monotonic() - started:.1f} s")
    finally:
        chromium.quit()


LESSON = ["view", "short_lesson.toml", "--learn", "stacking", "--port", "0", "--plain-lighting"]
"""The learned session the second test drives: two demonstrations remembered, a third asked for, one-handed stacking."""
LESSON_SPEED = 2.0
"""Times real time: slow enough that the page, drawn by software WebGL on the same two cores, shows
each step of the reproduction (about 2 s of wall time for the shortest)."""


def _highlighted(tab: Tab) -> tuple[str, ...]:
    """The states the chart panel's diagram highlights, root to leaf."""
    return tuple(tab.evaluate(
        "[...document.querySelectorAll('g.state[data-active=\"true\"]')].map(g => g.dataset.state)") or ())


def _shown_nodes(tab: Tab) -> set[str]:
    """The scene nodes the page shows (their own and their parents' visibility on)."""
    return set(tab.evaluate(
        "(() => { const s = window.__viserSceneTree.getState(); return Object.keys(s).filter(k => s[k] &&"
        " (s[k].effectiveVisibility ?? s[k].visibility)); })()") or ())


def _panel_text(tab: Tab, title: str) -> str:
    """The text of the GUI folder titled `title` (a Mantine paper whose first child is its title)."""
    return tab.evaluate(
        "(() => { const f = [...document.querySelectorAll('.mantine-Paper-root')].find(e => e.firstElementChild"
        f" && e.firstElementChild.textContent.trim() === {json.dumps(title)}); return f ? f.textContent : ''; }})()") or ""


@pytest.fixture
def lesson_viewer():
    """The short lesson served live (port 0), its run waiting for the first browser to connect."""
    args = cli.parser().parse_args(LESSON)
    args.seed = 0
    plan = plan_run(args, live=True)
    recorder = RunRecorder(plan.scenario.name, plan.options)
    live = LiveRun(plan.scenario, plan.options, recorder, speed=LESSON_SPEED, echo=None)
    viewer = Viewer(recorder.record, live=True, port=0, fps=10.0, environment_map=False)
    viewer.on_first_client(live.start)
    yield viewer, live
    live.stop()
    viewer.stop()


def test_a_learned_session_live_in_the_browser(tmp_path, lesson_viewer):
    viewer, live = lesson_viewer
    chromium = Chromium(tmp_path / "profile")
    try:
        time.sleep(1.0)
        assert len(viewer.record) == 0, "the run waits for a browser"
        tab = chromium.open(viewer.url)
        started = time.monotonic()
        tab.wait_for(lambda: "State chart" in tab.text(), "the chart panel")
        seen: list[tuple[str, ...]] = []
        deadline = time.monotonic() + 400
        while not live.done and time.monotonic() < deadline:  # the diagram's highlight as the run goes
            highlighted = _highlighted(tab)
            if highlighted and (not seen or seen[-1] != highlighted):
                seen.append(highlighted)
            time.sleep(0.2)
        assert live.done and live.error is None and live.result["success"], live.result or live.error
        print(f"run done after {time.monotonic() - started:.1f} s; highlighted configurations, in order: {seen}")
        reproducing = [i for i, h in enumerate(seen) if "reproduce" in h]
        assert reproducing, "the page showed the chart in reproduce"
        assert "observing" in seen[0] and any("segmenting" in h for h in seen[:reproducing[0]])
        assert any("confirm" in h for h in seen[:reproducing[0]]), "it asked to confirm a demonstration"
        assert any("one_handed" in h for h in seen[reproducing[0]:]), "the one-handed sequence it was asked for"
        tab.wait_for(lambda: _highlighted(tab) == ("observing", "watching"), "done: the chart watches again")

        tab.click("pause")
        tab.wait_for(lambda: "· paused" in tab.text(), "the pause")
        record, result = viewer.record, live.result
        transitions = record.header["chart_transitions"]
        remembered = [t["t"] for t in transitions if t["source"] == "confirm" and t["target"] == "learn"]
        confirmed = [t["t"] for t in transitions if t["target"] == "confirm"]
        carrying = max(t["t"] for t in transitions if t["target"] == "segmenting" and t["t"] < confirmed[1]) + 1.0
        skill_state = next(t["t"] for t in transitions if t["target"] == "one_handed_skill") + 2.0
        moments = {"demonstrating": carrying, "learned": remembered[1] + 3.0, "reproducing": skill_state}
        images = []
        for name, at in moments.items():
            viewer.player.seek(at)
            tab.wait_for(lambda at=at: f"t = {at:.2f} s" in tab.text(), f"the view at {at:.2f} s")
            state = record.sample(record.index_at(at)).state
            active = state["states"]
            tab.wait_for(lambda active=active: _highlighted(tab) == tuple(active), f"the chart at {name}: {active}")
            learning, shown = _panel_text(tab, "Learning"), _shown_nodes(tab)
            checks = _still_canvas(tab, tmp_path / f"{name}.png")
            print(f"{name} at {at:.2f} s: {active}, canvas {checks}")
            images.append(cv2.imread(str(tmp_path / f"{name}.png"))[:, :, ::-1].astype(int))
            linked = ", ".join(f"{role} = {obj or 'world'}" for role, obj in sorted(state["linked"].items()))
            assert f"linked: {linked}" in _panel_text(tab, "Saliency"), "who is salient, and bound"
            if name == "demonstrating":
                assert "segmenting" in active and "remembered as demonstration 1" in learning
                assert "remembered as demonstration 2" not in learning and "/skill" not in shown, "one: no skill yet"
            elif name == "learned":
                assert "remembered as demonstration 2" in learning and "Pool after 2 demonstrations" in learning
                assert result["requests"][-1]["reason"] in learning, "why it asks for more"
                assert f"{result['selected_space']} ({result['pool_scores'][result['selected_space']]:.1f})" in learning
                assert {"/skill", "/skill/envelope"} <= shown and "/movement" not in shown
            else:
                assert "one_handed_skill" in active and {"/movement", "/movement/path"} <= shown
            assert "/tutor_model/l_forearm" in shown and "/tutor/bones" not in shown, "the tutor's body"
        for a, b in ((0, 1), (1, 2), (0, 2)):
            panel = np.abs(images[a][:, int(0.6 * WIDTH):] - images[b][:, int(0.6 * WIDTH):]).mean()
            view = np.abs(images[a][:, : int(0.6 * WIDTH)] - images[b][:, : int(0.6 * WIDTH)]).mean()
            print(f"screenshots {a} and {b}: mean difference {panel:.1f} in the panels, {view:.1f} in the 3-D view")
            assert panel > 1.0 and view > 1.0, "the panels and the scene change between the moments"
    finally:
        chromium.quit()
