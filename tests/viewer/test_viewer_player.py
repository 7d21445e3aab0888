"""Playback state: play, pause, step, seek, the end of a replay and following a live run."""

import numpy as np
import pytest

from tutelage.viewer.run_record import RunRecord
from tutelage.viewer.player import Player


def _record(count: int = 11) -> RunRecord:
    record = RunRecord("test", {}, rate_hz=10.0)
    for n in range(count):
        record.add_sample(n / 10.0, [], np.zeros((0, 4, 4)), {"log": 0})
    return record


def test_replay_plays_at_its_speed_and_stops_at_the_end():
    player = Player(live=False)
    assert player.advance(0.3, 1.0) == pytest.approx(0.3)
    player.speed = 2.0
    assert player.advance(0.1, 1.0) == pytest.approx(0.5)
    assert player.advance(5.0, 1.0) == 1.0 and not player.playing
    player.seek(0.2)
    player.play()
    assert player.advance(0.1, 1.0) == pytest.approx(0.4)


def test_pause_step_and_seek():
    record = _record()
    player = Player(live=False)
    player.seek(0.42)
    player.step(record, 1)
    assert not player.playing and player.time == pytest.approx(0.5)
    player.step(record, -3)
    assert player.time == pytest.approx(0.2)
    player.step(record, -10)
    assert player.time == 0.0
    assert player.advance(1.0, record.duration) == 0.0, "paused: the wall clock does not move it"
    player.step(record, 100)
    assert player.time == pytest.approx(1.0)


def test_live_follows_the_newest_sample_until_moved_away():
    player = Player(live=True)
    assert player.advance(0.04, 3.0) == 3.0
    assert player.advance(0.04, 3.5) == 3.5
    player.seek(1.0)
    assert player.advance(0.5, 4.0) == pytest.approx(1.5), "plays on from where the user went"
    assert player.advance(10.0, 4.0) == 4.0 and player.playing, "a live run waits for more at its end"
    player.pause()
    assert player.advance(1.0, 5.0) == 4.0
    player.go_live()
    assert player.advance(0.04, 5.0) == 5.0 and player.follow
