"""Segmentation while the tutor demonstrates: eqs. (3)-(7) on a live stream.

`segment` works on a whole recorded stream. `OnlineSegmenter` is fed one sample at a
time (the short-term memory's rate) and reports a `SegmentEvent` as soon as the
correlation f of a hand and an object rises to the start threshold ("started") or
falls below the end threshold ("ended"), with the same hysteresis and minimum
duration as `threshold_segments`, and two more rules for live use: a dip of f shorter
than `merge_gap` does not end a segment, and no segment ends while its object is held
up in the air (the caller says which objects are, sample by sample): the hand and the
object move little while a bottle trickles its contents out, or at the top of an arc,
but the demonstration goes on until the object stands on something again.

Where a hand or an object was not sensed (a lost marker), f is not judged: such
samples neither start nor end a segment, and a segment found right after such a gap
(no longer than `merge_gap`) is stamped where the gap began, as it may have begun in it.

f at a sample needs the smoothed velocities around it, so a sample is final only once
half a velocity window of later samples has arrived: events come that much late
(0.1 s by default), stamped with the time of the sample that crossed the threshold.
Every `evaluate_every` samples, f is computed over a trailing buffer for the samples
that have become final, for each hand-object pair whose centres are within
`gate_distance` at the latest sample, or already in a segment (farther pairs have f = 0
by eq. (4) and are skipped), over only the samples those need: a few coal distance
queries per sample.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection, Mapping
from dataclasses import dataclass

import numpy as np

from tutelage.description.shapes import Shape
from tutelage.learning.segmentation import BodyTrack, SegmentationParams, hand_object_correlation


@dataclass(frozen=True)
class SegmentEvent:
    """A demonstration boundary: `kind` is "started" or "ended", at `time` (s)."""

    kind: str
    time: float
    hand: str
    object: str
    start: float  # s, when the segment started (== time for "started")


@dataclass
class _Open:
    start: float
    reported: bool
    below_since: float | None = None  # f fell below the end threshold then; the segment may still go on


class OnlineSegmenter:
    """Eqs. (3)-(7) with hysteresis, sample by sample.

    Args:
        hands: hand name -> its shape (hands are tracked as points: identity rotation).
        objects: object name -> (shape, offset (3,) of the shape's centre in the object frame).
        params: the constants and thresholds of `SegmentationParams`.
        evaluate_every: samples between evaluations of f.
        gate_distance: [m] hand-object centre distance beyond which f is taken as 0.
        merge_gap: [s] a segment whose f rises to the start threshold again within this
            long after falling below the end threshold goes on (a human carry slows
            down, e.g. at the top of its arc, without ending); "ended" comes this much
            later, stamped with the time f first fell.
    """

    def __init__(
        self,
        hands: Mapping[str, Shape],
        objects: Mapping[str, tuple[Shape, np.ndarray]],
        params: SegmentationParams = SegmentationParams(),
        evaluate_every: int = 5,
        gate_distance: float = 0.25,
        merge_gap: float = 0.8,
    ) -> None:
        self.merge_gap = merge_gap
        self.hands = dict(hands)
        self.objects = {name: (shape, np.asarray(offset, dtype=float)) for name, (shape, offset) in objects.items()}
        self.params = params
        self.evaluate_every = evaluate_every
        self.gate_distance = gate_distance
        self._times: deque[float] = deque()
        self._hands: deque[dict[str, np.ndarray]] = deque()
        self._objects: deque[dict[str, np.ndarray]] = deque()
        self._airborne: deque[frozenset[str]] = deque()
        self._final_until = -np.inf  # the last time whose f has been judged
        self._open: dict[tuple[str, str], _Open] = {}
        self._pending = 0
        self._last_known: dict[tuple[str, str], float] = {}  # the last time f could be judged, per pair
        self.last_f: dict[tuple[str, str], float] = {}

    @property
    def open_segments(self) -> dict[tuple[str, str], float]:
        """(hand, object) -> start time of every segment under way."""
        return {pair: o.start for pair, o in self._open.items()}

    def push(
        self, time: float, hands: Mapping[str, np.ndarray], objects: Mapping[str, np.ndarray],
        airborne: Collection[str] = (),
    ) -> list[SegmentEvent]:
        """Add one sample: hand positions (3,) and object poses (4, 4), world frame.

        Parts unknown at this instant (not sensed yet, a lost marker, an occluded hand)
        are left out; a pair missing at a sample is not evaluated there, and that sample
        neither starts nor ends its segment (the velocities around it bridge the gap). `airborne` names the objects
        held up off any support at this instant: their segments do not end here. Returns
        the events that became certain with this sample, in time order.
        """
        if self._times and time <= self._times[-1]:
            raise ValueError(f"samples must come in increasing time, got {time} after {self._times[-1]}")
        self._times.append(float(time))
        self._hands.append({n: np.asarray(p, dtype=float) for n, p in hands.items() if np.all(np.isfinite(p))})
        self._objects.append({n: np.asarray(p, dtype=float) for n, p in objects.items() if np.all(np.isfinite(p))})
        self._airborne.append(frozenset(airborne))
        horizon = 2.0 * self.params.velocity_window + self.evaluate_every * self._period()
        while self._times and self._times[0] < time - horizon:
            self._times.popleft()
            self._hands.popleft()
            self._objects.popleft()
            self._airborne.popleft()
        self._pending += 1
        if self._pending < self.evaluate_every or len(self._times) < 5:
            return []
        self._pending = 0
        return self._evaluate()

    def _period(self) -> float:
        if len(self._times) < 2:
            return 0.02
        return (self._times[-1] - self._times[0]) / (len(self._times) - 1)

    def _evaluate(self) -> list[SegmentEvent]:
        times = np.array(self._times)
        final_until = times[-1] - 0.5 * self.params.velocity_window
        judged = (times > self._final_until) & (times <= final_until)
        if not judged.any():
            return []
        # f at the judged samples needs the samples half a velocity window around them, no more
        first = times[judged][0] - self.params.velocity_window
        context = times >= first - 1e-9
        events: list[SegmentEvent] = []
        for hand, hand_shape in self.hands.items():
            for obj, (shape, offset) in self.objects.items():
                f = np.zeros(times.size)
                if self._near(hand, obj, offset) or (hand, obj) in self._open:
                    f[context] = self._correlation(times[context], context, hand, hand_shape, obj, shape, offset)
                held_up = np.array([obj in airborne for airborne in self._airborne])
                events += self._threshold(hand, obj, times, f, held_up, judged)
        self._final_until = float(times[judged][-1])
        return sorted(events, key=lambda e: (e.time, e.hand, e.object))

    def _near(self, hand: str, obj: str, offset: np.ndarray) -> bool:
        """Whether the hand is within the gate distance of the object where each was last known."""
        hand_position = next((sample[hand] for sample in reversed(self._hands) if hand in sample), None)
        pose = next((sample[obj] for sample in reversed(self._objects) if obj in sample), None)
        if hand_position is None or pose is None:
            return False
        return float(np.linalg.norm(hand_position - pose[:3, 3] - pose[:3, :3] @ offset)) <= self.gate_distance

    def _correlation(
        self, times: np.ndarray, rows_in_buffer: np.ndarray, hand: str, hand_shape: Shape, obj: str, shape: Shape,
        offset: np.ndarray,
    ) -> np.ndarray:
        """f at `times` (N,), the buffer's samples where `rows_in_buffer`, for one pair; NaN where not known."""
        f = np.full(times.size, np.nan)
        indices = np.flatnonzero(rows_in_buffer)
        known = np.array([hand in self._hands[i] and obj in self._objects[i] for i in indices])
        if known.sum() < 5:
            return np.where(known, 0.0, np.nan)
        rows = np.flatnonzero(known)
        hand_positions = np.stack([self._hands[indices[i]][hand] for i in rows])
        poses = np.stack([self._objects[indices[i]][obj] for i in rows])
        centres = poses[:, :3, 3] + poses[:, :3, :3] @ offset
        hand_track = BodyTrack(hand, hand_shape, hand_positions, np.broadcast_to(np.eye(3), (rows.size, 3, 3)))
        object_track = BodyTrack(obj, shape, centres, poses[:, :3, :3])
        f[rows] = hand_object_correlation(times[rows], hand_track, object_track, self.params).f
        return f

    def _threshold(
        self, hand: str, obj: str, times: np.ndarray, f: np.ndarray, held_up: np.ndarray, judged: np.ndarray
    ) -> list[SegmentEvent]:
        pair = (hand, obj)
        events = []
        for time, value, in_air in zip(times[judged], f[judged], held_up[judged]):
            if np.isnan(value):
                continue  # the hand or the object was not sensed here: no sign either way
            last_known = self._last_known.get(pair, -np.inf)
            self._last_known[pair] = float(time)
            self.last_f[pair] = float(value)
            segment = self._open.get(pair)
            if segment is None:
                if value >= self.params.start_threshold:
                    # right after a gap in sight, the movement may have begun in the gap
                    after_gap = time - last_known <= self.merge_gap and time - last_known > 2.5 * self._period()
                    self._open[pair] = _Open(last_known if after_gap else float(time), reported=False)
                continue
            if in_air:
                segment.below_since = None
            elif segment.below_since is None:
                if value < self.params.end_threshold:
                    segment.below_since = float(time)
            elif value >= self.params.start_threshold:
                segment.below_since = None
            elif time - segment.below_since > self.merge_gap:
                del self._open[pair]
                if segment.reported:
                    events.append(SegmentEvent("ended", segment.below_since, hand, obj, segment.start))
                continue
            if segment.below_since is None and not segment.reported and time - segment.start >= self.params.min_duration:
                segment.reported = True
                events.append(SegmentEvent("started", segment.start, hand, obj, segment.start))
        return events
