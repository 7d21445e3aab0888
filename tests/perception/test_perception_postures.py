"""Posture recognition: hands relative to the head, debounced, one event per raise."""

import numpy as np

from tutelage.memory.pom import TutorState
from tutelage.perception.postures import PostureRecognizer, classify


def _tutor(left_z: float, right_z: float, head_z: float = 1.6) -> TutorState:
    parts = {
        "head": np.array([1.0, 0.0, head_z]),
        "left_hand": np.array([0.9, -0.2, left_z]),
        "right_hand": np.array([0.9, 0.2, right_z]),
        "left_shoulder": np.array([1.0, -0.19, 1.4]),
        "right_shoulder": np.array([1.0, 0.19, 1.4]),
    }
    return TutorState(0.0, np.zeros(19), np.eye(4), parts, frozenset(parts))


def test_classify():
    assert classify(_tutor(1.8, 0.8)) == "left_hand_raised"
    assert classify(_tutor(0.8, 1.8)) == "right_hand_raised"
    assert classify(_tutor(1.8, 1.8)) == "both_hands_raised"
    assert classify(_tutor(1.65, 0.8)) == "none", "a hand just at head height is not raised"


def _feed(recognizer: PostureRecognizer, poses, dt: float = 0.01):
    events = []
    t = 0.0
    for tutor, seconds in poses:
        for _ in range(int(round(seconds / dt))):
            t += dt
            event = recognizer.update(tutor, t)
            if event:
                events.append(event)
    return events


def test_one_event_per_raise_and_none_for_a_brief_pass():
    recognizer = PostureRecognizer()
    down, left, both = _tutor(0.8, 0.8), _tutor(1.8, 0.8), _tutor(1.8, 1.8)
    events = _feed(recognizer, [(down, 1.0), (left, 0.15), (down, 1.0), (left, 2.0), (down, 1.0), (both, 2.0), (down, 1.0)])
    assert events == ["left_hand_raised", "both_hands_raised"]
    assert [p for _, p in recognizer.events] == events


def test_raising_the_second_hand_counts_lowering_one_does_not():
    recognizer = PostureRecognizer()
    down, left, both = _tutor(0.8, 0.8), _tutor(1.8, 0.8), _tutor(1.8, 1.8)
    assert _feed(recognizer, [(left, 1.0), (both, 1.0), (left, 1.0), (down, 1.0)]) == ["left_hand_raised", "both_hands_raised"]


def test_no_tutor_no_posture():
    recognizer = PostureRecognizer()
    assert recognizer.update(None, 1.0) is None and recognizer.current == "none"


def _unseen(tutor: TutorState, *hands: str, sag: float = 0.9) -> TutorState:
    """The tutor model while the markers of `hands` are lost: those arms sink to `sag` [m]."""
    parts = dict(tutor.parts)
    for hand in hands:
        parts[hand] = parts[hand] * np.array([1.0, 1.0, 0.0]) + np.array([0.0, 0.0, sag])
    return TutorState(tutor.time, tutor.q, tutor.base, parts, tutor.seen - set(hands))


def test_a_lost_marker_neither_lowers_nor_raises_a_hand():
    recognizer = PostureRecognizer()
    down, left = _tutor(0.8, 0.8), _tutor(1.8, 0.8)
    lost_while_raised = _unseen(left, "left_hand")
    brief_sighting = [(down, 1.0), (left, 0.2), (lost_while_raised, 0.5), (left, 0.05), (down, 1.0)]
    assert _feed(recognizer, brief_sighting) == ["left_hand_raised"], "a raise held while its marker is lost counts"
    lost_mid_raise = [(left, 1.0), (lost_while_raised, 0.5), (left, 1.0), (down, 1.0)]
    assert _feed(recognizer, lost_mid_raise) == ["left_hand_raised"], "one raise, whatever the marker did during it"
    lost_while_down = _unseen(_tutor(0.8, 0.8), "left_hand", sag=1.9)
    assert _feed(recognizer, [(lost_while_down, 1.0)]) == [], "an unseen hand the model puts high is not a raise"
