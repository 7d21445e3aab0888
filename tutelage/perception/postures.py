"""Posture recognition from the tutor model: hands relative to the head (paper Sect. 3.3).

A hand is raised when it is `raise_height` above the head. The posture (one of
POSTURES) must hold for `hold_time` before it counts, so a hand passing up does not
trigger anything. Every confirmed raise emits exactly one event: raising a hand (from
"none"), or raising the second hand (to "both_hands_raised"); lowering emits nothing.

Only a hand the sensors see now is judged. While a hand's marker is lost, the tutor
model lets that arm sink towards its rest posture, which is a guess, not a sighting:
the recognizer keeps the hand as it was last seen, so a lost marker neither lowers a
raised hand (and raises it again, a second event) nor ends a raise before it counts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tutelage.memory.pom import TutorState

POSTURES = ("left_hand_raised", "right_hand_raised", "both_hands_raised", "none")


HANDS = ("left_hand", "right_hand")


def raised_hands(tutor: TutorState, raise_height: float = 0.08, unseen: dict[str, bool] | None = None) -> dict[str, bool]:
    """Whether each hand of HANDS is raised; a hand not in `tutor.seen` takes its value from `unseen` if given."""
    head = tutor.parts["head"][2]
    return {
        hand: unseen[hand] if unseen is not None and hand not in tutor.seen else bool(tutor.parts[hand][2] > head + raise_height)
        for hand in HANDS
    }


def posture_of(raised: dict[str, bool]) -> str:
    """The posture, one of POSTURES, of hands raised or not ({"left_hand": bool, "right_hand": bool})."""
    left, right = raised["left_hand"], raised["right_hand"]
    if left and right:
        return "both_hands_raised"
    if left:
        return "left_hand_raised"
    if right:
        return "right_hand_raised"
    return "none"


def classify(tutor: TutorState, raise_height: float = 0.08) -> str:
    """The posture the tutor model's hands show now, one of POSTURES, seen or not."""
    return posture_of(raised_hands(tutor, raise_height))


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
    _raised: dict[str, bool] = field(default_factory=lambda: dict.fromkeys(HANDS, False))

    def update(self, tutor: TutorState | None, time: float) -> str | None:
        """Feed the latest tutor state; returns a posture name when a raise is confirmed now."""
        if tutor is not None:
            self._raised = raised_hands(tutor, self.raise_height, unseen=self._raised)
        seen = posture_of(self._raised) if tutor is not None else "none"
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
