"""The online segmenter finds the same demonstrations as the offline one, as they happen."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from tutelage.learning.online_segmentation import OnlineSegmenter
from tutelage.learning.segmentation import segment

# The synthetic tutor streams of the offline segmentation's tests, reused (tests are not a package).
_spec = importlib.util.spec_from_file_location("offline", Path(__file__).with_name("test_learning_segmentation.py"))
offline = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(offline)

RATE = 50.0  # the short-term memory's rate


def _stream(carries, duration, seed):
    times, hand, cup = offline._carry_stream(carries, duration)
    step = int(round(offline.RATE / RATE))
    times, hand, cup = times[::step], hand[::step], cup[::step]
    rng = np.random.default_rng(seed)
    return times, hand + rng.normal(0, 0.002, hand.shape), cup + rng.normal(0, 0.002, cup.shape)


def _online(times, hand, cup, in_air=None, hand_seen=None):
    segmenter = OnlineSegmenter({"right_hand": offline.HAND}, {"cup": (offline.CUP, np.zeros(3))})
    in_air = np.zeros(times.size, dtype=bool) if in_air is None else in_air
    hand_seen = np.ones(times.size, dtype=bool) if hand_seen is None else hand_seen
    events = []
    for t, h, c, up, seen in zip(times, hand, cup, in_air, hand_seen):
        pose = np.eye(4)
        pose[:3, 3] = c
        hands = {"right_hand": h} if seen else {}
        for event in segmenter.push(t, hands, {"cup": pose}, airborne=("cup",) if up else ()):
            events.append((t, event))
    return events


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_online_boundaries_match_the_offline_segmentation(seed):
    carries = [(0.5, [0.5, -0.3, offline.TABLE + 0.06]), (5.0, [0.5, 0.0, offline.TABLE + 0.06])]
    times, hand, cup = _stream(carries, 10.0, seed)
    hand_track, cup_track = offline._tracks(hand, cup, times)
    found = segment(times, [hand_track], [cup_track])
    events = _online(times, hand, cup)
    started = [e for _, e in events if e.kind == "started"]
    ended = [e for _, e in events if e.kind == "ended"]
    assert len(found) == 2 and len(started) == 2 and len(ended) == 2
    for offline_segment, start, end in zip(found, started, ended):
        assert start.time == pytest.approx(offline_segment.start, abs=0.05)
        assert end.time == pytest.approx(offline_segment.end, abs=0.05)
        assert end.start == start.time and (end.hand, end.object) == ("right_hand", "cup")


def test_events_arrive_within_a_velocity_window_and_an_evaluation_period():
    times, hand, cup = _stream([(0.5, [0.5, -0.3, offline.TABLE + 0.06])], 5.0, 0)
    for arrived, event in _online(times, hand, cup):
        lag = arrived - (event.time if event.kind == "ended" else event.start)
        # half a velocity window + one evaluation period, + the minimum duration for a start, the merge gap for an end
        assert lag <= 0.1 + 5 / RATE + (0.3 if event.kind == "started" else 0.8) + 1e-9


def test_a_hand_resting_far_away_gives_no_event():
    times = np.arange(0.0, 3.0, 1.0 / RATE)
    hand = np.tile([0.5, 0.4, 0.9], (times.size, 1))
    cup = np.tile([0.5, 0.0, 0.86], (times.size, 1))
    assert _online(times, hand, cup) == []


def test_samples_must_come_in_time_order():
    segmenter = OnlineSegmenter({"right_hand": offline.HAND}, {"cup": (offline.CUP, np.zeros(3))})
    segmenter.push(1.0, {}, {})
    with pytest.raises(ValueError, match="increasing time"):
        segmenter.push(1.0, {}, {})


def test_a_short_dip_of_the_correlation_does_not_end_the_segment():
    times, hand, cup = _stream([(0.5, [0.5, -0.3, offline.TABLE + 0.06])], 5.0, 0)
    carrying = (times > 1.9) & (times < 2.15)  # the hand and cup pause together mid-carry
    hand[carrying], cup[carrying] = hand[carrying][0], cup[carrying][0]
    kinds = [e.kind for _, e in _online(times, hand, cup)]
    assert kinds == ["started", "ended"]


def test_a_segment_does_not_end_while_its_object_is_held_up():
    times, hand, cup = _stream([(0.5, [0.5, -0.3, offline.TABLE + 0.06])], 6.0, 0)
    # mid-carry, hand and cup hold still in the air for 2 s, as while a bottle trickles out
    k, hold = int(2.2 * RATE), int(2.0 * RATE)
    hand = np.concatenate([hand[:k], np.repeat(hand[k:k + 1], hold, axis=0), hand[k:]])
    cup = np.concatenate([cup[:k], np.repeat(cup[k:k + 1], hold, axis=0), cup[k:]])
    times = np.arange(len(cup)) / RATE
    in_air = cup[:, 2] > cup[0, 2] + 0.015
    paused = [e.kind for _, e in _online(times, hand, cup)]
    held_up = [e.kind for _, e in _online(times, hand, cup, in_air)]
    assert paused == ["started", "ended", "started", "ended"]
    assert held_up == ["started", "ended"]


@pytest.mark.parametrize("lost_from", [1.45, 2.0], ids=["as the lift begins", "mid-carry"])
def test_a_hand_unseen_for_half_a_second_neither_delays_nor_splits_the_segment(lost_from):
    times, hand, cup = _stream([(0.5, [0.5, -0.3, offline.TABLE + 0.06])], 5.0, 0)
    lost = (times > lost_from) & (times < lost_from + 0.5)  # a lost marker, as the tracker's dropouts
    (start, end), gapped = [e for _, e in _online(times, hand, cup)], [e for _, e in _online(times, hand, cup, hand_seen=~lost)]
    assert [e.kind for e in gapped] == ["started", "ended"]
    assert min(lost_from, start.time) - 0.05 <= gapped[0].time <= start.time + 0.05, \
        "a segment that shows right after a gap is stamped where the gap began, as it may have begun in it"
    assert gapped[1].time == pytest.approx(end.time, abs=0.05)
