"""Playback: which recorded time is shown, and the GUI that controls it.

`Player` is plain state (testable without a browser): a shown time, playing or
paused, a speed, and, while a run is live, whether it follows the newest sample.
`PlaybackControls` is its viser folder: play / pause / step buttons, a timeline
slider, a speed choice and, live, a button to return to the newest sample. The
controls are shared by every browser tab.
"""

from __future__ import annotations

import threading

import viser

from tutelage.viewer.run_record import RunRecord

SPEEDS = ("0.25", "0.5", "1", "2", "4")


class Player:
    """The shown time [s] of a record, advanced by the wall clock while playing.

    Args:
        live: the record is still growing; the player starts following its newest sample.
    """

    def __init__(self, live: bool) -> None:
        self.live = live
        self.time = 0.0
        self.playing = True
        self.follow = live
        self.speed = 1.0
        self._lock = threading.Lock()

    def advance(self, wall_seconds: float, duration: float) -> float:
        """Move on by `wall_seconds` of wall time (times the speed) within [0, duration]; returns the time."""
        with self._lock:
            if self.follow:
                self.time = duration
            elif self.playing:
                self.time = min(self.time + wall_seconds * self.speed, duration)
                if self.time >= duration and not self.live:
                    self.playing = False
            self.time = min(max(self.time, 0.0), duration)
            return self.time

    def play(self) -> None:
        """Play on from the shown time (from the start again at the end of a replay)."""
        with self._lock:
            self.playing = True

    def pause(self) -> None:
        """Stop at the shown time (and stop following a live run's end)."""
        with self._lock:
            self.playing = False
            self.follow = False

    def seek(self, time: float) -> None:
        """Show `time` [s]; stops following the live end."""
        with self._lock:
            self.time = max(0.0, float(time))
            self.follow = False

    def step(self, record: RunRecord, samples: int) -> None:
        """Pause and move by `samples` recorded samples (negative: back)."""
        if not len(record):
            return
        index = min(max(record.index_at(self.time) + samples, 0), len(record) - 1)
        self.pause()
        self.seek(record.times[index])

    def go_live(self) -> None:
        """Follow the newest sample of a live run."""
        with self._lock:
            self.follow = self.live
            self.playing = True


class PlaybackControls:
    """The playback folder: a readout, buttons, the timeline slider and the speed."""

    def __init__(self, gui: viser.GuiApi, player: Player, record: RunRecord, order: float = 0.0) -> None:
        self.player = player
        self.record = record
        step = 1.0 / record.header["rate_hz"]
        with gui.add_folder("Playback", order=order):
            self.readout = gui.add_html("")
            buttons = ["◀ step", "play", "pause", "step ▶"] + (["live"] if player.live else [])
            self.buttons = gui.add_button_group("controls", buttons)
            self.slider = gui.add_slider("time [s]", min=0.0, max=max(record.duration, step), step=step,
                                         initial_value=0.0)
            self.speed = gui.add_dropdown("speed", SPEEDS, initial_value="1")
        self.buttons.on_click(self._clicked)
        self.slider.on_update(self._seeked)
        self.speed.on_update(lambda event: setattr(player, "speed", float(event.target.value)))
        self._readout = ""

    def _clicked(self, event: viser.GuiEvent) -> None:
        action = event.target.value
        if action == "play":
            if not self.player.live and self.player.time >= self.record.duration:
                self.player.seek(0.0)
            self.player.play()
        elif action == "pause":
            self.player.pause()
        elif action == "live":
            self.player.go_live()
        else:
            self.player.step(self.record, -1 if action.startswith("◀") else 1)

    def _seeked(self, event: viser.GuiEvent) -> None:
        if event.client is not None:  # a user moved it; our own updates come without a client
            self.player.seek(event.target.value)

    def refresh(self, index: int) -> None:
        """Show the player's state: the slider at the shown time, the readout of sample `index`."""
        duration = self.record.duration
        if duration > self.slider.max + 0.5 * self.slider.step or duration < self.slider.max - self.slider.step:
            self.slider.max = max(duration, self.slider.step)
        self.slider.value = min(round(self.player.time / self.slider.step) * self.slider.step, self.slider.max)
        mode = "live" if self.player.follow else ("playing" if self.player.playing else "paused")
        finished = self.record.header["result"]
        verdict = "" if not finished else (" · run succeeded" if finished.get("success") else " · run failed")
        readout = (f"<b>t = {self.player.time:.2f} s</b> of {duration:.2f} s · sample {index + 1} / {len(self.record)}"
                   f" · {mode}{verdict}")
        if readout != self._readout:
            self.readout.content = f"<div style='font-size:0.85em'>{readout}</div>"
            self._readout = readout
