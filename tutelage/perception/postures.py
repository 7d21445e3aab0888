"""Posture recognition from the tutor model: hands relative to the head (paper Sect. 3.3).

A hand is raised when it is `raise_height` above the head. The posture (one of
POSTURES) must hold for `hold_time` before it counts, so a hand passing up does not
trigger anything. Every confirmed raise emits exactly one event: raising a hand (from
"none"), or raising the second hand (to "both_hands_raised"); lowering emits nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tutelage.memory.pom import TutorState

POSTURES = ("left_hand_raised", "right_hand_raised", "both_hands_raised", "none")


def classify(tutor: TutorState, raise_height: float = 0.08) -> str:
    """The posture the tutor's hands show now, one of POSTURES."""
    head = tutor.parts["head"][2]
    left = tutor.parts["left_hand"][2] > head + raise_height
    right = tutor.parts["right_hand"][2] > head + raise_height
    if left and right:
        return "both_hands_raised"
    if left:
        return "left_hand_raised"
    if right:
        return "right_hand_raised"
    return "none"


@dataclass
class PostureRecognizer:
    """Debounces the tutor's posture and emits one event per raise.

    Attributes:
        raise_height: how far above the head a raised hand is [m].
        hold_time: how long a posture must hold before it counts [s].
        current: the confirmed posture.
        events: (time [s], posture) of every confirmed raise.
    """

    raise_height: float = 0.08
    hold_time: float = 0.3
    current: str = "none"
    events: list[tuple[float, str]] = field(default_factory=list)
    _candidate: str = "none"
    _since: float = 0.0

    def update(self, tutor: TutorState | None, time: float) -> str | None:
        """Feed the latest tutor state; returns a posture name when a raise is confirmed now."""
        seen = classify(tutor, self.raise_height) if tutor is not None else "none"
        if seen != self._candidate:
            self._candidate, self._since = seen, time
            return None
        if seen == self.current or time - self._since < self.hold_time:
            return None
        previous, self.current = self.current, seen
        raised = previous == "none" or (seen == "both_hands_raised" and previous != seen)
        if seen != "none" and raised:
            self.events.append((time, seen))
            return seen
        return None
