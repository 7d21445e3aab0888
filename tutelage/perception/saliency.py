"""Saliency of objects from the tutor's interaction cues, and the linked objects (paper Sect. 3.4-3.5).

Every object gets a saliency in [0, 1] that decays over time and rises with the
tutor's cues, all read from the POM (the tutor model and the objects):

- moving it near a hand (shaking, carrying): rises at `move_gain` per second while the
  object moves faster than `move_speed` within `hand_reach` of a tutor hand;
- tapping it (a hand touches it and it moves): a pulse of `tap_pulse` per touch;
- pointing at it (the ray from a shoulder through the stretched arm's hand passes
  within `point_radius` of it, while that hand has been held still for `point_hold`,
  away from the object, so that a reach for an object is not a point, and holds
  nothing, so that a bottle held still over a glass while it pours is not a point
  either): rises at `point_gain` per second;
- hiding it: once the sensors have missed it (looked where it should be and not found
  it) for `unseen_after`, it decays fast (time constant `hide_tau`); when it is seen
  again it starts from the `baseline` every visible object has, and becomes salient
  again only through new cues. An object that is merely out of view keeps its
  saliency, so the list stays consistent whatever the robot looks at.

The saliency list is sorted with the paper's small hysteresis: an object moves ahead of
one ranked above it only when it is more salient by `hysteresis`. Linked objects L1,
L2, ... are bound by rank to objects above `bind_threshold`; below it a linked object
is unbound (it refers to the world).
"""

from __future__ import annotations

import functools
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from tutelage.memory.pom import PersistentObjectMemory


@dataclass(frozen=True)
class SaliencySettings:
    """The constants of the saliency mechanism (see the module docstring)."""

    decay_tau: float = 25.0
    baseline: float = 0.15
    move_speed: float = 0.08
    move_gain: float = 0.3
    hand_reach: float = 0.15
    tap_pulse: float = 0.2
    touch_distance: float = 0.03
    tap_motion: float = 0.004
    point_gain: float = 0.6
    point_radius: float = 0.08
    point_arm: float = 0.45
    point_still: float = 0.1
    point_hold: float = 0.4
    point_away: float = 0.15
    unseen_after: float = 0.5
    hide_tau: float = 0.5
    hysteresis: float = 0.05
    bind_threshold: float = 0.1
    linked: int = 2


def _norm(vector: np.ndarray) -> float:
    """|vector| of a small float vector: `np.linalg.norm`'s value (it is sqrt(v . v)) without its overhead."""
    return math.sqrt(vector.dot(vector))


PALM_HALF_THICKNESS = 0.02
"""Half the thickness of a human hand [m]: the palm centre is this far from what the hand touches."""


class Saliency:
    """Per-object saliency from interaction cues, the sorted list and the linked objects.

    Args:
        pom: the memory it reads (objects, the tutor) and binds linked objects in.
        settings: the constants.
    """

    def __init__(self, pom: PersistentObjectMemory, settings: SaliencySettings = SaliencySettings()) -> None:
        self.pom = pom
        self.settings = settings
        self.values: dict[str, float] = {}
        self.ranking: list[str] = []
        self._history: dict[str, deque[tuple[float, np.ndarray]]] = {}
        self._touching: dict[str, bool] = {}
        self._touch_start: dict[str, np.ndarray] = {}
        self._time: float | None = None
        self._last_cue: dict[tuple[str, str], float] = {}
        self._still_since: dict[str, float] = {}
        self.cues: list[tuple[float, str, str]] = []
        self._distances: dict[str, np.ndarray] = {}
        self._cylinders: dict[str, tuple[float, float, float]] = {}

    def update(self, time: float) -> dict[str, str | None]:
        """Advance to `time` [s]: decay, apply the cues, re-sort, rebind; returns the linked objects."""
        dt = 0.0 if self._time is None else max(0.0, time - self._time)
        self._time = time
        settings = self.settings
        tutor = self.pom.tutor
        hands = [] if tutor is None else [tutor.parts["left_hand"], tutor.parts["right_hand"]]
        poses = {name: self.pom.pose(name) for name in self.pom.objects}
        self._distances = self._hand_distances(hands, poses)
        arms = []
        if tutor is not None:
            for k, side in enumerate(("left", "right")):
                hand = tutor.parts[f"{side}_hand"]
                speed = _norm(self._velocity(f"tutor.{side}_hand", hand, time))
                if speed >= settings.point_still or self._holds_something(k):
                    self._still_since.pop(side, None)
                elif time - self._still_since.setdefault(side, time) >= settings.point_hold:
                    arms.append((tutor.parts[f"{side}_shoulder"], hand))
        for name, record in self.pom.objects.items():
            value = self.values.get(name, settings.baseline)
            if self.pom.unseen_for(name) > settings.unseen_after:
                self.values[name] = value * math.exp(-dt / settings.hide_tau)
                self._history.pop(name, None)
                continue
            position = poses[name][:3, 3]
            gain = self._pointing(name, position, arms, dt, time)
            if record.last_update < time - settings.unseen_after:
                # Out of view, or covered by the tutor's hand: a hand moving where the
                # object was last seen is handling it.
                if any(self._moving_near(side, tutor, position, time) for side in ("left", "right")):
                    gain += settings.move_gain * dt
                    self._note(time, name, "moved by the tutor")
                self.values[name] = min(1.0, value + gain)
                continue
            value = settings.baseline + (value - settings.baseline) * math.exp(-dt / settings.decay_tau)
            value += gain + self._handling(name, position, dt, time)
            self.values[name] = min(1.0, max(value, settings.baseline))
        self.ranking = self._sorted()
        linked = {
            f"L{k + 1}": (self.ranking[k] if k < len(self.ranking) and self.values[self.ranking[k]] >= settings.bind_threshold else None)
            for k in range(settings.linked)
        }
        self.pom.bind(linked)
        return linked

    # -- cues ----------------------------------------------------------------------------

    def _handling(self, name: str, position: np.ndarray, dt: float, time: float) -> float:
        """Saliency gained from being moved near a tutor hand or tapped (seen objects)."""
        settings = self.settings
        gain = 0.0
        velocity = self._velocity(name, position, time)
        distances = self._distances.get(name, ())
        if any(d < settings.hand_reach for d in distances) and _norm(velocity) > settings.move_speed:
            gain += settings.move_gain * dt
            self._note(time, name, "moved by the tutor")
        touching = any(d < settings.touch_distance for d in distances)
        if touching and not self._touching.get(name, False):
            self._touch_start[name] = position.copy()
        if not touching and self._touching.get(name, False):
            if _norm(position - self._touch_start.pop(name, position)) > settings.tap_motion:
                gain += settings.tap_pulse
                self._note(time, name, "tapped")
        self._touching[name] = touching
        return gain

    def _pointing(self, name: str, position: np.ndarray, arms, dt: float, time: float) -> float:
        """Saliency gained from a pointing arm whose ray passes near the object (seen or not)."""
        if not arms:
            return 0.0
        settings = self.settings
        centre = position + [0.0, 0.0, 0.5 * self.pom.description(name).height]
        gain = 0.0
        for shoulder, hand in arms:
            arm = hand - shoulder
            length = _norm(arm)
            if length < settings.point_arm:
                continue
            ray = arm / length
            target = centre - hand
            along = target @ ray
            if along > settings.point_away and _norm(target - along * ray) < settings.point_radius + 0.08 * along:
                gain += settings.point_gain * dt
                self._note(time, name, "pointed at")
        return gain

    def _holds_something(self, hand: int) -> bool:
        """Whether tutor hand `hand` (0 left, 1 right) touches an object it may be holding
        (a seen one, or one it covers)."""
        return any(distances[hand] < self.settings.touch_distance for distances in self._distances.values())

    def hand_speed(self, side: str) -> float:
        """Speed [m/s] of the tutor's hand on `side` over the last 0.2 s (0 before it is known)."""
        history = self._history.get(f"tutor.{side}_hand")
        if not history or len(history) < 2 or history[-1][0] - history[0][0] < 0.05:
            return 0.0
        return float(_norm(history[-1][1] - history[0][1]) / (history[-1][0] - history[0][0]))

    def _moving_near(self, side: str, tutor, point: np.ndarray, time: float) -> bool:
        """Whether the tutor's hand on `side` moves faster than `move_speed` within `hand_reach` of `point`."""
        if tutor is None:
            return False
        near = _norm(tutor.parts[f"{side}_hand"] - point) <= self.settings.hand_reach + 0.05
        return near and self.hand_speed(side) > self.settings.move_speed

    def _hand_distances(self, hands: list[np.ndarray], poses: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Distance [m] from each tutor hand's palm centre (world (3,) each) to each object's
        bounding cylinder, less the palm's half thickness: object name -> shape (len(hands),).

        `poses` are the objects' world poses (4, 4). Pointing and handling both ask, so it is
        computed once per update, for all objects and hands in one go.
        """
        if not hands or not poses:
            return {}
        names = list(poses)
        stacked = np.array([poses[name] for name in names])
        # Each hand in each object's frame, shape (hands, objects, 3).
        local = np.einsum("nji,hnj->hni", stacked[:, :3, :3], np.array(hands)[:, None, :] - stacked[None, :, :3, 3])
        radius, low, high = np.array([self._cylinder(name) for name in names]).T
        radial = np.maximum(0.0, np.hypot(local[..., 0], local[..., 1]) - radius)
        vertical = np.maximum(0.0, np.maximum(low - local[..., 2], local[..., 2] - high))
        distances = np.maximum(0.0, np.hypot(radial, vertical) - PALM_HALF_THICKNESS)
        return {name: distances[:, k] for k, name in enumerate(names)}

    def _cylinder(self, name: str) -> tuple[float, float, float]:
        """(radius, bottom, top) [m] of the cylinder of object `name`'s proxy about its z axis, in its frame."""
        cylinder = self._cylinders.get(name)
        if cylinder is None:
            proxy = self.pom.description(name).proxy
            half = proxy.shape.size[1]
            cylinder = self._cylinders[name] = (proxy.shape.size[0], proxy.pos[2] - half, proxy.pos[2] + half)
        return cylinder

    def _velocity(self, name: str, position: np.ndarray, time: float) -> np.ndarray:
        """Velocity (3,) [m/s] of an object (or a tutor hand) over the last 0.2 s of its positions."""
        history = self._history.setdefault(name, deque())
        history.append((time, position.copy()))
        while history and time - history[0][0] > 0.2:
            history.popleft()
        if len(history) < 2 or history[-1][0] - history[0][0] < 0.05:
            return np.zeros(3)
        return (history[-1][1] - history[0][1]) / (history[-1][0] - history[0][0])

    def _note(self, time: float, name: str, cue: str) -> None:
        """Log a cue, once per stretch of it (a cue that lapses for 0.5 s is logged again)."""
        last = self._last_cue.get((name, cue))
        if last is None or time - last > 0.5:
            self.cues.append((time, name, cue))
        self._last_cue[(name, cue)] = time

    # -- ranking -------------------------------------------------------------------------

    def _sorted(self) -> list[str]:
        """Objects by saliency, keeping the previous order unless overtaken by more than the hysteresis."""
        previous = {name: rank for rank, name in enumerate(self.ranking)}
        h = self.settings.hysteresis

        def compare(a: str, b: str) -> int:
            ra, rb = previous.get(a, len(previous)), previous.get(b, len(previous))
            sa = self.values[a] + (h if ra < rb else 0.0)
            sb = self.values[b] + (h if rb < ra else 0.0)
            return -1 if sa > sb else (1 if sb > sa else (ra - rb))

        return sorted(self.values, key=functools.cmp_to_key(compare))
