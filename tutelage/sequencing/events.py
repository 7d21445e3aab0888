"""The typed events the session's state chart consumes (paper Sect. 2.3, 5.1).

Two sides feed the chart. Perception reports what the tutor and the scene did: a
posture recognised, a movement segment started or ended, the linked objects L1, L2...
bound to other objects, an object lost from view. The primitives report how their
movement went: converged, failed with a reason, timed out. A failure is an event like
any other, never an exception or a bare string, so the chart decides where it leads.

Every event has a `trigger`: the name of the chart event it fires. The session sends
it with `SessionChart.dispatch(event)`; the event itself travels along as the `signal`
keyword, so guards can read its fields (which state's primitive converged, which
objects a segment involved).

A primitive's event names the chart state that started it (`state`): the chart only
reacts to the primitive of a state that is active now, so a late "converged" of a
primitive that was already stopped, or of the gaze beside the movement, moves nothing.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import ClassVar

#: The two linked objects a demonstration of an object movement relates.
LINKED_PAIR = ("L1", "L2")


class Posture(str, enum.Enum):
    """A tutor posture perception recognises. The value is the chart event it fires."""

    LEFT = "left_hand_raised"
    RIGHT = "right_hand_raised"
    BOTH = "both_hands_raised"
    STOP = "stop_signal"


@dataclass(frozen=True)
class ChartEvent:
    """Something that happened at `time` [s] of the session clock; `trigger`: the chart event it fires."""

    trigger: ClassVar[str]
    time: float


# -- perception ------------------------------------------------------------------------


@dataclass(frozen=True)
class PostureRecognised(ChartEvent):
    """The tutor holds `posture`; what it means depends on the chart state."""

    posture: Posture

    def __post_init__(self) -> None:
        object.__setattr__(self, "posture", Posture(self.posture))

    @property
    def trigger(self) -> str:  # type: ignore[override]
        return self.posture.value


@dataclass(frozen=True)
class SegmentStarted(ChartEvent):
    """Segmentation (eq. 3-7) found the start of a tutor's object movement."""

    trigger: ClassVar[str] = "segment_started"


@dataclass(frozen=True)
class SegmentEnded(ChartEvent):
    """Segmentation found the end of the movement that began at `start` [s].

    linked: the linked objects (roles "L1", "L2", ...) the segment moved or related;
    it is a demonstration of an object movement only if it involves both of L1 and L2.
    why: what made the segment no demonstration, if the segmentation found out (an
    object not known throughout it, too little relative motion...).
    """

    trigger: ClassVar[str] = "segment_ended"

    start: float
    linked: tuple[str, ...] = ()
    why: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "linked", tuple(self.linked))
        if self.start > self.time:
            raise ValueError(f"a segment cannot end (t={self.time} s) before it starts (t={self.start} s)")

    @property
    def is_demonstration(self) -> bool:
        """True if the segment involves both linked objects L1 and L2 and nothing made it no demonstration."""
        return self.why is None and set(LINKED_PAIR) <= set(self.linked)


@dataclass(frozen=True)
class LinkedObjectsChanged(ChartEvent):
    """The saliency ranking bound the linked objects anew: role ("L1") -> object name."""

    trigger: ClassVar[str] = "linked_objects_changed"

    linked: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class ObjectLost(ChartEvent):
    """The sensor lost `name` (its confidence, eq. 1, fell below the threshold).

    role: the linked object it is bound to ("L1", "L2"), or None if it is not linked.
    """

    trigger: ClassVar[str] = "object_lost"

    name: str
    role: str | None = None


@dataclass(frozen=True)
class ObjectDropped(ChartEvent):
    """Touch feels nothing in the hand on `side`, where the body schema had object `name`: it dropped.

    role: the linked object it is bound to ("L1"), or None.
    """

    trigger: ClassVar[str] = "object_dropped"

    name: str
    side: str
    role: str | None = None


@dataclass(frozen=True)
class ObjectUnsure(ChartEvent):
    """The robot is not sure enough where linked object `name` (`role`) is to act on it; `why` says why."""

    trigger: ClassVar[str] = "object_unsure"

    name: str
    role: str
    why: str


@dataclass(frozen=True)
class ObjectSure(ChartEvent):
    """Linked object `name` (`role`), unsure before, is sensed well enough again."""

    trigger: ClassVar[str] = "object_sure"

    name: str
    role: str


# -- primitives ------------------------------------------------------------------------


@dataclass(frozen=True)
class PrimitiveEvent(ChartEvent):
    """A primitive's report. state: id of the chart state that started it; primitive: its kind."""

    state: str
    primitive: str


@dataclass(frozen=True)
class PrimitiveConverged(PrimitiveEvent):
    """The primitive reached its last attractor target."""

    trigger: ClassVar[str] = "converged"


@dataclass(frozen=True)
class PrimitiveFailed(PrimitiveEvent):
    """The primitive cannot go on; `reason` says why (e.g. "no contact after closing")."""

    trigger: ClassVar[str] = "failed"

    reason: str = ""

    def __post_init__(self) -> None:
        if not self.reason:
            raise ValueError(f"a failure of {self.primitive} in {self.state} needs a reason")


@dataclass(frozen=True)
class PrimitiveTimedOut(PrimitiveEvent):
    """The primitive did not converge within `limit` [s]."""

    trigger: ClassVar[str] = "timed_out"

    limit: float = 0.0

