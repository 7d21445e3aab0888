"""The viewer: a viser server on loopback showing a record, live or replayed, in every browser tab.

One scene and one GUI are shared by all tabs (viser's server-level API): a tab that
connects later gets the current state, closing a tab changes nothing for the run or
the other tabs. A render thread picks the shown sample from the player about 25
times a second and redraws the scene and the panels when it changed.
"""

from __future__ import annotations

import contextlib
import io
import math
import sys
import threading
import time as wallclock
import traceback
from collections.abc import Callable

import viser

from tutelage.viewer.run_record import RunRecord, Sample
from tutelage.viewer.chart_panel import ChartPanel
from tutelage.viewer.learning import LearningPanel, MovementPainter, PoolPanel, SegmentationPanel, SkillPainter
from tutelage.viewer.panels import PanelHost, View, standard_panels
from tutelage.viewer.player import PlaybackControls, Player
from tutelage.viewer.scene import ScenePainter
from tutelage.viewer.tutor_painter import TutorPainter
from tutelage.learning import LearnedSkill


class Viewer:
    """Serves `record` on http://HOST:PORT until `stop`.

    Args:
        record: the run to show; a live run's record keeps growing while it is shown.
        live: whether the record is still growing (the player then follows its end).
        port: the port asked for; viser takes the next free one if it is taken
            (`port` then differs from `requested_port`); 0 asks for any free port.
        host: the address to bind, loopback by default.
        skill: a learned skill to draw in the scene, with the pool's scores.
        fps: scene redraws per second at most.
        gui_period: seconds between redraws of the panels while playing, at least.
        redraw: run the render thread; without it the caller calls `render` (tests do).
        environment_map: light the scene with viser's HDRI environment; without it a
            plain sky/ground light, which software WebGL renders many times faster.
    """

    def __init__(self, record: RunRecord, live: bool = False, port: int = 8080, host: str = "127.0.0.1",
                 skill: LearnedSkill | None = None, fps: float = 25.0, gui_period: float = 0.25,
                 redraw: bool = True, environment_map: bool = True) -> None:
        self.record = record
        self.requested_port = port
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints its own banner; we print the address
            self.server = viser.ViserServer(host=host, port=port, label="tutelage", verbose=False)
        self.host = host
        self.port = self.server.get_port()
        self.server.gui.configure_theme(control_width="large")
        # From the robot's right, 1.8 m aside and 1.5 m above the table top: the robot on the left, the
        # tutor on the right, whole, and the objects between them, large, left of the panel in a 1280x860
        # window (the look-at point, between the objects and the tutor, is right of their middle).
        self.server.initial_camera.position = (0.6, -1.8, 2.2)
        self.server.initial_camera.look_at = (0.75, 0.0, 0.9)
        self.server.initial_camera.fov = math.radians(42.0)
        self.server.scene.add_grid("/floor", width=4.0, height=4.0, cell_size=0.25, section_size=1.0)
        if not environment_map:
            self.server.scene.configure_environment_map(None)
            self.server.scene.add_light_hemisphere("/light", sky_color=(255, 255, 255), ground_color=(120, 110, 100),
                                                   intensity=2.0)
        self.player = Player(live)
        self.controls = PlaybackControls(self.server.gui, self.player, record, order=0.0)
        self.painter = ScenePainter(self.server.scene)
        with self.server.gui.add_folder("Scene", order=0.5):
            features = self.server.gui.add_checkbox("feature-point labels", initial_value=False)
            names = self.server.gui.add_checkbox("all object labels", initial_value=False)
        features.on_update(lambda event: self.painter.show_feature_labels(event.target.value))
        names.on_update(lambda event: self.painter.show_all_object_labels(event.target.value))
        self.skill_painter = SkillPainter(self.server.scene, skill)
        self.painters = [self.painter, TutorPainter(self.server.scene), self.skill_painter,
                         MovementPainter(self.server.scene)]
        pool = [PoolPanel(skill)] if skill is not None else []
        panels = [ChartPanel(), LearningPanel(), *standard_panels(), *pool, SegmentationPanel()]
        self.panels = PanelHost(self.server.gui, panels, order=1.0)
        self.period = 1.0 / fps
        self.gui_period = gui_period
        self._shown_index: int | None = None
        self._gui_shown: tuple | None = None
        self._gui_time = -float("inf")
        self._errors: set[str] = set()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="viewer render", daemon=True)
        if redraw:
            self._thread.start()

    @property
    def url(self) -> str:
        """The address served, http://HOST:PORT."""
        return f"http://{self.host}:{self.port}"

    def on_first_client(self, callback: Callable[[], None]) -> None:
        """Call `callback` once, when the first browser tab connects (at once if one is connected)."""
        once = threading.Lock()

        def connected(client: viser.ClientHandle) -> None:
            if once.acquire(blocking=False):
                callback()

        self.server.on_client_connect(connected)

    def address_message(self) -> str:
        """The line to print: the address served, and that the asked port was taken if so."""
        line = f"viewer: {self.url} (open it in a browser; Ctrl-C stops)"
        if self.requested_port not in (0, self.port):
            line += f"\nport {self.requested_port} is taken: viser serves on port {self.port} instead"
        return line

    def stop(self) -> None:
        """Stop redrawing and close the server."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(5.0)
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    def show(self, time: float) -> Sample:
        """Pause at `time` [s] and draw it now (for scripts and tests that drive `render` themselves); its sample."""
        self.player.pause()
        self.player.seek(time)
        self.render(0.0)
        return self.record.sample(self.record.index_at(time))

    def render(self, wall_seconds: float) -> None:
        """Advance the player by `wall_seconds` and redraw what changed.

        The scene follows every sample; the panels and the playback readout, costlier
        for a browser to lay out, follow at most every `gui_period` seconds while playing.
        """
        record = self.record
        if not len(record):
            return
        time = self.player.advance(wall_seconds, record.duration)
        index = record.index_at(time)
        sample = record.sample(index) if index != self._shown_index else None
        if sample is not None:
            with self.server.atomic():
                for painter in self.painters:
                    painter.show(record, sample)
            self._shown_index = index
        key = (index, len(record), len(record.camera), record.header["result"] is not None, self.player.playing,
               self.player.follow)
        now = wallclock.perf_counter()
        due = not self.player.playing or now - self._gui_time >= self.gui_period
        if key != self._gui_shown and due:
            with self.server.atomic():
                self.panels.update(View(record, sample or record.sample(index)))
                self.controls.refresh(index)
            self._gui_shown, self._gui_time = key, now

    def _loop(self) -> None:
        last = wallclock.perf_counter()
        while not self._stop.wait(max(0.0, last + self.period - wallclock.perf_counter())):
            now = wallclock.perf_counter()
            try:
                self.render(now - last)
            except Exception as error:  # keep serving; report each distinct failure once
                message = f"{type(error).__name__}: {error}"
                if message not in self._errors:
                    self._errors.add(message)
                    traceback.print_exc(file=sys.stderr)
            last = now
