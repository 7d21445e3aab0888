"""The tutor's gestures: what a scripted tutor can do, and how each becomes a movement.

A gesture is data (which object, which hand, how long). When its turn comes, it
*plans* a list of keyframes from the world as it then is: where the head and hands
must be at the end of each keyframe, which hand orientation to keep, and what happens
on arrival (take hold of an object, let go). A hand's target is its palm while it is
empty and the held object's frame (its bottom centre) while it holds one, so carried
objects go exactly where the gesture says. The tutor moves between keyframes along
minimum-jerk paths, as human reaching movements do. Demonstrations carry seeded human
variability: speed, the height of the carrying arc, small end offsets and the approach
direction.

Gestures: tap, shake, point, hide, show, pick_and_place (onto an object or to a table
point; `move` is the same to a point, between demonstrations), pour, raise_hand,
lower_hands, wait.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field, fields
from typing import Protocol

import numpy as np

HANDS = ("left", "right")


@dataclass(frozen=True)
class Grasp:
    """On arrival, the tutor's hand on `side` takes hold of `obj`."""

    side: str
    obj: str


@dataclass(frozen=True)
class Release:
    """On arrival, the tutor's hand on `side` lets go."""

    side: str


@dataclass(frozen=True)
class Fill:
    """On arrival, the world puts the grains of container `container` back into it (no hand does)."""

    container: str


@dataclass(frozen=True)
class Set:
    """On arrival, the world sets `obj` down upright on the table at `at` (x, y) [m] (no hand does)."""

    obj: str
    at: tuple[float, float]


@dataclass(frozen=True)
class Free:
    """The hand's orientation is left to the body's posture."""


@dataclass(frozen=True)
class Level:
    """The fingers are kept level (horizontal), pointing along `fingers` (world (3,)) if given."""

    fingers: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Aligned:
    """The hand turns to the world rotation `rotation` (3, 3), as rows, and keeps it."""

    rotation: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class Hold:
    """The hand keeps the orientation it has when the keyframe starts (e.g. once it holds an object)."""


@dataclass(frozen=True)
class AsTaken:
    """The hand turns back to the orientation it had when it took hold of what it holds, which then
    stands as it stood, turned as it was."""


@dataclass(frozen=True)
class Tilted:
    """The held object's axis (its z) turned from upright by `angle` [rad] about the world `axis` (3,)
    (to pour); its spin about its own axis is left to the arm."""

    axis: tuple[float, float, float]
    angle: float


HandOrientation = Free | Level | Aligned | Hold | AsTaken | Tilted


@dataclass(frozen=True)
class Above:
    """A hand target straight above wherever the hand is when the keyframe starts, at height `z` [m]
    or `by` [m] higher, whichever is higher."""

    z: float = -np.inf
    by: float = 0.0


@dataclass(frozen=True)
class Through:
    """A hand target that moves through `points` (N, 3) (world), evenly spaced in the keyframe's
    progress, from wherever it starts to the last point."""

    points: tuple[tuple[float, float, float], ...]

    def at(self, start: np.ndarray, s: float) -> np.ndarray:
        """The target (3,) a fraction `s` in [0, 1] of the way along, starting at `start` (3,)."""
        path = np.vstack([start, np.asarray(self.points, dtype=float)])
        u = min(max(s, 0.0), 1.0) * (len(path) - 1)
        i = min(int(u), len(path) - 2)
        return path[i] + (u - i) * (path[i + 1] - path[i])


@dataclass
class Keyframe:
    """One stretch of a gesture.

    Attributes:
        duration: how long the movement to this keyframe takes [s].
        head: head-centre target at the end (world, (3,)), or None to keep it.
        hands: hand targets at the end by side (world, (3,) each, or `Above`): the palm,
            or the held object's frame while the hand holds one; others keep theirs.
        orientations: by side, how the hand is oriented from this keyframe on; sides
            not given keep their mode.
        points: by side, the point of the held object (its frame, (3,)) that `hands`
            places from this keyframe on (e.g. a bottle's mouth); after a grasp it is
            the object frame's origin.
        events: what happens when the keyframe is reached.
    """

    duration: float
    head: np.ndarray | None = None
    hands: dict[str, np.ndarray | Above | Through] = field(default_factory=dict)
    orientations: dict[str, HandOrientation] = field(default_factory=dict)
    points: dict[str, np.ndarray] = field(default_factory=dict)
    events: tuple[Grasp | Release | Fill, ...] = ()


class TutorView(Protocol):
    """What a gesture may know when it plans: the world as the tutor sees it."""

    table_height: float
    table_edge: float  # x [m] of the table's edge on the tutor's side

    def object_position(self, name: str) -> np.ndarray: ...

    def object_rotation(self, name: str) -> np.ndarray: ...

    def object_description(self, name: str): ...

    def rest(self) -> tuple[np.ndarray, dict[str, np.ndarray]]: ...

    def shoulder(self, side: str) -> np.ndarray: ...

    def hand_half_width(self, side: str) -> float: ...

    def hidden_place(self, side: str) -> np.ndarray: ...

    def base_position(self) -> np.ndarray: ...

    def holder(self, name: str) -> str | None: ...

    def hand(self, side: str) -> np.ndarray: ...

    def objects(self) -> list[str]: ...

    def robot_hands(self) -> list[np.ndarray]: ...


@dataclass(frozen=True)
class Style:
    """The variability of one execution, drawn from the run's seeded generator.

    Attributes:
        speed: factor on every duration's inverse (1.2 = 20 % faster).
        arc: height of a carrying arc above the higher end point [m].
        offset: small horizontal end offset (2,) [m].
        approach: turn of the approach direction about z [rad].
    """

    speed: float
    arc: float
    offset: np.ndarray
    approach: float

    @classmethod
    def draw(cls, rng: np.random.Generator) -> Style:
        return cls(
            speed=float(rng.uniform(0.8, 1.25)),
            arc=float(rng.uniform(0.07, 0.14)),
            offset=rng.normal(0.0, 0.003, 2),
            approach=float(rng.uniform(-0.3, 0.3)),
        )

    def time(self, seconds: float) -> float:
        return seconds / self.speed


class Gesture(ABC):
    """A tutor gesture. Subclasses are dataclasses whose fields are the script's fields."""

    kind: str = "gesture"

    @abstractmethod
    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        """The keyframes of this gesture, planned from the world as it is now."""

    def objects(self) -> dict[str, str]:
        """The objects this gesture names, by field (checked against the scene)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name in ("object", "onto", "into") and getattr(self, f.name)}

    def hand_for(self, view: TutorView, obj: str) -> str:
        """The hand to use: the one given, else the tutor's hand on the object's side."""
        hand = getattr(self, "hand", None)
        if hand:
            return hand
        # The tutor faces -x, so its right hand is on the world's +y side.
        return "right" if view.object_position(obj)[1] >= view.base_position()[1] else "left"

    def describe(self) -> dict:
        """The gesture as a dict for run records: its kind and fields."""
        out = {"gesture": self.kind}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is not None:
                out[f.name] = list(value) if isinstance(value, tuple) else value
        return out


# -- building blocks -------------------------------------------------------------------


def _approach(view: TutorView, obj: str, side: str, style: Style) -> tuple[np.ndarray, np.ndarray]:
    """How a hand comes to `obj`: the horizontal unit vector from the object to the palm, and the
    level direction its fingers point in, both shape (3,).

    A hand prefers to come from its own side of the object and a little from the
    tutor's side (the tutor faces -x: its right hand from +y, its left from -y), turned
    by the style's jitter, fingers across that direction and away from the tutor. Among
    the directions within 100 degrees of that and not from the robot's side, it takes
    the nearest one for which the whole hand (palm and fingers) keeps clear of every
    other object on the table along its approach, and of the robot's hands too if one
    does (they hover above the table, where a hand that lifts an object may meet them).
    """
    centre = view.object_position(obj)
    towards = view.base_position() - centre
    towards[2] = 0.0
    towards /= np.linalg.norm(towards)
    preferred = np.array([0.0, 1.0 if side == "right" else -1.0, 0.0]) + 0.4 * towards
    radius = view.object_description(obj).proxy.shape.size[0]
    candidates = []
    for turn in sorted(np.radians(np.arange(-100, 101, 10)), key=abs):
        c, s = math.cos(style.approach + turn), math.sin(style.approach + turn)
        direction = np.array([c * preferred[0] - s * preferred[1], s * preferred[0] + c * preferred[1], 0.0])
        direction /= np.linalg.norm(direction)
        if direction @ towards < -0.1:
            continue  # not from the robot's side of the table: too far for the tutor
        across = np.cross([0.0, 0.0, 1.0], direction)
        fingers = across if across @ -towards > 0 or (abs(across @ towards) < 1e-3 and side == "left") else -across
        hand = [centre + direction * (radius + 0.035 + d) + fingers * f for d in (0.0, 0.04, 0.08) for f in (-0.06, 0.0, 0.08)]
        candidates.append((direction, fingers, hand))
    objects = [view.object_position(n) for n in view.objects() if n != obj]
    for others in (objects + view.robot_hands(), objects):
        for direction, fingers, hand in candidates:
            if all(np.hypot(*(p - o)[:2]) > 0.07 for p in hand for o in others):
                return direction, fingers
    raise ValueError(f"no free side to reach {obj!r} from: other objects are in the way")


def _palm_down(view: TutorView, obj: str, side: str) -> Aligned:
    """Palm facing down, fingers level and pointing from the tutor's shoulder towards `obj`."""
    fingers = view.object_position(obj) - view.shoulder(side)
    fingers[2] = 0.0
    fingers /= np.linalg.norm(fingers)
    # The tutor's palms face the hand's local -y (left) and +y (right); fingers along local -z.
    y = np.array([0.0, 0.0, -1.0 if side == "right" else 1.0])
    z = -fingers
    return Aligned(tuple(map(tuple, np.column_stack([np.cross(y, z), y, z]))))


HAND_CLEARANCE = 0.01
"""How high above the table top [m] a level hand's lower edge stays while it holds a container from the side."""


def _grasp(view: TutorView, obj: str, side: str, style: Style) -> tuple[np.ndarray, np.ndarray, HandOrientation]:
    """Where the palm on `side` takes hold of `obj` and where it comes down to it from (world, (3,)
    each), and how the hand is turned.

    Containers are held from the side, fingers level (so that they can be tilted), at
    their grasp height or, on a low one, high enough that the hand's lower edge stays
    `HAND_CLEARANCE` above the table; anything else from above, palm down on its top.
    """
    description = view.object_description(obj)
    if description.container:
        direction, fingers = _approach(view, obj, side, style)
        height = description.grasp.height if description.grasp else 0.6 * description.height
        height = min(max(height, view.hand_half_width(side) + HAND_CLEARANCE), description.height)
        centre = view.object_position(obj) + view.object_rotation(obj) @ np.array([0.0, 0.0, height])
        palm = centre + direction * (description.proxy.shape.size[0] + 0.035)
        return palm, palm + direction * 0.08 + [0.0, 0.0, 0.04], Level(tuple(fingers))
    palm = _top_of(view, obj) + [style.offset[0], style.offset[1], 0.027]
    return palm, palm + [0.0, 0.0, 0.08], _palm_down(view, obj, side)


def _reach_and_grasp(view: TutorView, obj: str, side: str, style: Style) -> tuple[list[Keyframe], np.ndarray]:
    """Keyframes bringing the hand to `obj` (over anything in the way) and taking hold of it
    (`_grasp`), and where the palm takes hold (world, (3,))."""
    palm, approach, orientation = _grasp(view, obj, side, style)
    return _from_rest(view, side, style) + _over_the_way(view, side, approach, orientation, obj, style) + [
        Keyframe(style.time(1.0), head=_head_for(view, approach), hands={side: approach}, orientations={side: orientation}),
        Keyframe(style.time(0.5), hands={side: palm}),
        Keyframe(0.25, events=(Grasp(side, obj),), orientations={side: Hold()}),
    ], palm


def _carry(view: TutorView, side: str, start: np.ndarray, goal: np.ndarray, style: Style) -> list[Keyframe]:
    """Keyframes carrying a held object from `start` up, over an arc and down to `goal` (object frames, world)."""
    top = max(start[2], goal[2]) + style.arc
    lift = np.array([start[0], start[1], top])
    over = np.array([goal[0], goal[1], top])
    return [
        Keyframe(style.time(0.6), head=_head_for(view, lift), hands={side: lift}),
        Keyframe(style.time(1.1), head=_head_for(view, over), hands={side: over}),
        Keyframe(style.time(0.7), hands={side: goal}),
    ]


CLEARANCE = 0.17
"""How high above the table top [m] a hand passes over the table's edge."""
HAND_REACH = 0.09
"""How far [m] a tutor's hand (palm and fingers) reaches from its palm centre, whichever way it is turned."""
PASS_OVER = 0.01
"""How far [m] a hand passing an object stays clear of it, beyond `HAND_REACH`."""


def _way_over(view: TutorView, start: np.ndarray, goal: np.ndarray, ignore: tuple[str, ...] = ()) -> float | None:
    """The height [m] at which a hand travelling from `start` to `goal` (palm, world, (3,) each)
    passes over every object on the table its straight way would touch, or None if it touches none.

    An object is in the way where the way comes within `HAND_REACH` + `PASS_OVER` of its side
    and lower than that above its top; objects in `ignore` are not.
    """
    way = (goal - start)[:2]
    length = float(way @ way)
    height = None
    for name in view.objects():
        if name in ignore:
            continue
        centre = view.object_position(name)
        s = min(max(float((centre - start)[:2] @ way) / length, 0.0), 1.0) if length > 0.0 else 0.0
        passing = start + s * (goal - start)
        gap = math.hypot(*(passing - centre)[:2]) - view.object_description(name).proxy.shape.size[0]
        over = _top_of(view, name)[2] + HAND_REACH + PASS_OVER
        if gap < HAND_REACH + PASS_OVER and passing[2] < over:
            height = over if height is None else max(height, over)
    return height


def _over_the_way(
    view: TutorView, side: str, goal: np.ndarray, orientation: HandOrientation, ignore: str, style: Style
) -> list[Keyframe]:
    """A keyframe taking the hand on `side`, turned to `orientation`, over the objects on its
    straight way to `goal` (palm, world, (3,)) and to straight above it; none if the way is clear.

    The way starts where the hand is headed, or over the table's edge if it rests below it.
    """
    start = view.hand(side)
    start[2] = max(start[2], view.table_height + CLEARANCE)
    height = _way_over(view, start, goal, (ignore,))
    if height is None:
        return []
    above = np.array([goal[0], goal[1], height])
    return [Keyframe(style.time(1.0), head=_head_for(view, above), hands={side: above}, orientations={side: orientation})]


def _from_rest(view: TutorView, side: str, style: Style) -> list[Keyframe]:
    """Lift a hand hanging below the table top up over the table's edge first."""
    if view.hand(side)[2] >= view.table_height + CLEARANCE:
        return []
    return [Keyframe(style.time(0.5), hands={side: Above(view.table_height + CLEARANCE)})]


def _to_rest(
    view: TutorView, sides: tuple[str, ...], style: Style, start: dict[str, np.ndarray] | None = None,
    ignore: tuple[str, ...] = (),
) -> list[Keyframe]:
    """Bring hands straight up clear of the objects, back over the table's edge and down to rest.

    A hand going back from `start` (its palm, world, (3,); by default where it is headed
    now) passes over the objects on its way, but those in `ignore`.
    """
    head, hands = view.rest()
    clear = view.table_height + CLEARANCE
    heights = {}
    for side in sides:
        origin = (start or {}).get(side, view.hand(side)).copy()
        origin[2] = max(origin[2], clear)
        over = hands[side] + [0.0, 0.0, origin[2] - hands[side][2]]
        heights[side] = max(clear, _way_over(view, origin, over, ignore) or clear)
    return [
        Keyframe(style.time(0.4), hands={side: Above(heights[side]) for side in sides}),
        Keyframe(
            style.time(0.6), hands={side: hands[side] + [0.0, 0.0, heights[side] - hands[side][2]] for side in sides},
            orientations={side: Free() for side in sides},
        ),
        Keyframe(style.time(0.5), head=head, hands={side: hands[side] for side in sides}),
    ]


WITHDRAW = 0.05
"""How far [m] a hand that held an object from the side draws back from it after letting go, before it rises."""


def _let_go_and_rest(view: TutorView, side: str, obj: str, at: np.ndarray, palm: np.ndarray, style: Style) -> list[Keyframe]:
    """Hold still a moment (the arm catches up), let go of `obj` standing at `at` (its frame, world,
    (3,)) with the palm at `palm` (world, (3,)), draw back from its side, rise clear of its top,
    and return to rest."""
    settle, let_go = Keyframe(0.35), Keyframe(0.2, events=(Release(side),))
    frames = [settle, let_go]
    if view.object_description(obj).container:  # held from the side: rising straight up would drag it along
        beside = np.array([palm[0] - at[0], palm[1] - at[1], 0.0])
        palm = palm + WITHDRAW * beside / np.linalg.norm(beside)
        frames.append(Keyframe(style.time(0.3), hands={side: palm}, orientations={side: Level()}))
    top = at[2] + _top_of(view, obj)[2] - view.object_position(obj)[2]
    clear = Above(top + HAND_REACH + PASS_OVER, by=0.1)
    frames.append(Keyframe(style.time(0.4), hands={side: clear}, orientations={side: Level()}))
    palm = np.array([palm[0], palm[1], max(clear.z, palm[2] + clear.by)])
    return frames + _to_rest(view, (side,), style, {side: palm}, (obj,))


def _head_for(view: TutorView, hand: np.ndarray) -> np.ndarray:
    """Where the head goes when a hand reaches `hand`: the tutor leans towards far targets."""
    head, _ = view.rest()
    base = view.base_position()
    reach = hand - base
    reach[2] = 0.0
    distance = float(np.linalg.norm(reach))
    lean = min(max(0.0, distance - 0.30), 0.45)
    direction = reach / max(distance, 1e-9)
    return head + lean * direction + [0.0, 0.0, -0.35 * lean]


def _outward(view: TutorView, side: str) -> np.ndarray:
    """Horizontal unit vector from the tutor's middle out through its shoulder on `side`."""
    out = view.shoulder(side) - view.base_position()
    out[2] = 0.0
    return out / np.linalg.norm(out)


def _horizontal(v: np.ndarray) -> np.ndarray:
    """The horizontal unit vector (3,) along `v` (3,)."""
    v = np.array([v[0], v[1], 0.0])
    return v / np.linalg.norm(v)


def _table_point(view: TutorView, xy: tuple[float, float]) -> np.ndarray:
    return np.array([xy[0], xy[1], view.table_height])


def _top_of(view: TutorView, name: str) -> np.ndarray:
    """World position of an object's top feature point, shape (3,)."""
    return view.object_position(name) + view.object_rotation(name) @ view.object_description(name).feature_point("top")


def _over_edge(view: TutorView, hidden: np.ndarray) -> np.ndarray:
    """Just above the tutor's edge of the table, in line with `hidden`."""
    return np.array([view.table_edge + 0.06, hidden[1], view.table_height + CLEARANCE])


# -- the gestures ----------------------------------------------------------------------


@dataclass
class Tap(Gesture):
    """Tap an object from the side with the palm, fingers level, `times` times, nudging it a little."""

    object: str
    hand: str | None = None
    times: int = 2
    kind = "tap"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = self.hand_for(view, self.object)
        description = view.object_description(self.object)
        direction, fingers = _approach(view, self.object, side, style)
        centre = view.object_position(self.object) + [0.0, 0.0, 0.5 * description.height]
        touch = centre + direction * (description.proxy.shape.size[0] + 0.015)
        away = touch + direction * 0.07
        level = Level(tuple(fingers))
        frames = _from_rest(view, side, style) + _over_the_way(view, side, away, level, self.object, style)
        frames.append(Keyframe(style.time(1.0), head=_head_for(view, away), hands={side: away}, orientations={side: level}))
        for k in range(1, self.times + 1):
            push = touch - direction * 0.015 * k  # each tap pushes the object about a centimetre further
            frames += [Keyframe(style.time(0.35), hands={side: push}), Keyframe(style.time(0.3), hands={side: away})]
        return frames + _to_rest(view, (side,), style, {side: away}, (self.object,))


@dataclass
class Shake(Gesture):
    """Pick an object up, shake it side to side for `seconds`, put it back."""

    object: str
    hand: str | None = None
    seconds: float = 2.0
    kind = "shake"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = self.hand_for(view, self.object)
        home = view.object_position(self.object)
        up = home + [0.0, 0.0, 0.10]
        sideways = _approach(view, self.object, side, style)[1]
        frames, palm = _reach_and_grasp(view, self.object, side, style)
        frames.append(Keyframe(style.time(0.5), hands={side: up}))
        strokes = max(2, int(round(self.seconds / 0.2)))
        for i in range(strokes):
            frames.append(Keyframe(0.2, hands={side: up + sideways * (0.04 if i % 2 == 0 else -0.04)}))
        frames += [Keyframe(0.3, hands={side: up}), Keyframe(style.time(0.6), hands={side: home + [0.0, 0.0, 0.003]})]
        return frames + _let_go_and_rest(view, side, self.object, home, palm, style)


@dataclass
class Point(Gesture):
    """Point at an object with the stretched arm for `seconds`."""

    object: str
    hand: str | None = None
    seconds: float = 2.0
    kind = "point"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = self.hand_for(view, self.object)
        shoulder = view.shoulder(side)
        top = view.object_description(self.object).height
        ray = view.object_position(self.object) + [0.0, 0.0, top + 0.05] - shoulder
        hand = shoulder + 0.5 * ray / np.linalg.norm(ray)
        return (
            _from_rest(view, side, style)
            + [Keyframe(style.time(1.0), hands={side: hand}), Keyframe(self.seconds, hands={side: hand})]
            + _to_rest(view, (side,), style, {side: hand})
        )


@dataclass
class Hide(Gesture):
    """Take an object off the table, out of the robot's view, and keep holding it there."""

    object: str
    hand: str | None = None
    kind = "hide"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = self.hand_for(view, self.object)
        hidden = view.hidden_place(side)
        head, _ = view.rest()
        lift = view.object_position(self.object) + [0.0, 0.0, style.arc + 0.05]
        return _reach_and_grasp(view, self.object, side, style)[0] + [
            Keyframe(style.time(0.6), hands={side: lift}),
            Keyframe(style.time(0.8), head=head, hands={side: _over_edge(view, hidden)}),
            Keyframe(style.time(0.7), hands={side: hidden}),
            Keyframe(0.6, hands={side: hidden}),
        ]


@dataclass
class Show(Gesture):
    """Bring a hidden object back onto the table at `at` (x, y), with the hand that holds it, and let go."""

    object: str
    at: tuple[float, float]
    kind = "show"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = view.holder(self.object)
        if side is None:
            raise ValueError(f"show {self.object!r}: the tutor does not hold it (hide it first)")
        edge = _over_edge(view, view.object_position(self.object))
        goal = _table_point(view, self.at) + [0.0, 0.0, 0.003]
        up = Keyframe(style.time(0.7), hands={side: edge})
        # Held from above (what the tutor hides are blocks): the palm lets go over `goal`.
        return [up] + _carry(view, side, edge, goal, style) + _let_go_and_rest(view, side, self.object, goal, goal, style)


@dataclass
class PickAndPlace(Gesture):
    """A demonstration: put `object` onto `onto` (bottom on top) or down at table point `to`."""

    object: str
    onto: str | None = None
    to: tuple[float, float] | None = None
    hand: str | None = None
    kind = "pick_and_place"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = self.hand_for(view, self.object)
        support = _top_of(view, self.onto) if self.onto is not None else _table_point(view, self.to)
        goal = support + [style.offset[0], style.offset[1], 0.003]
        start = view.object_position(self.object)
        frames, palm = _reach_and_grasp(view, self.object, side, style)
        back = _let_go_and_rest(view, side, self.object, goal, palm + goal - start, style)
        return frames + _carry(view, side, start, goal, style) + back


@dataclass
class Move(PickAndPlace):
    """Move an object to table point `to` (between demonstrations)."""

    kind = "move"


@dataclass
class Pour(Gesture):
    """Pour from container `object` into `into`: hold its mouth over the other's rim, tilt, tilt back, put it back.

    From the grasp on, the hand's target is the container's mouth, so the mouth stays
    where it is put however the arm turns the container; tipped back, the target is the
    container's bottom again, so that it is put back where it stood. The mouth is held
    `POUR_HEIGHT` above the other's rim and `POUR_BACK` before its centre, on the side
    of the pouring hand's shoulder; while the container is still nearly upright it is
    held higher, so that its bottom edge stays `CLEARANCE` above that height and clear of
    the rim. It tips the way from its place to the other container, about the axis the
    forearm turns (pronation), not about the palm's normal, whose wrist range is small;
    its spin about its own axis is left to the arm. Tipping it is quick up to
    `TRICKLE_FROM_DEG`, where nothing flows yet, then slow, at about `TRICKLE_DEG_S`: the
    grains trickle out one after another instead of gushing out at once past the rim.
    Meanwhile the tutor leans in (`LEAN`), so that its arm is not stretched when it
    turns the container over.
    """

    object: str
    into: str
    hand: str | None = None
    seconds: float = 2.0
    tilt_deg: float = 140.0
    kind = "pour"

    POUR_HEIGHT = 0.02
    """How high [m] above the rim the mouth is held once the container is tipped past horizontal."""
    POUR_BACK = 0.01
    """How far [m] the mouth is held from the rim's centre towards the pouring hand's shoulder."""
    LEAN = 0.15
    """How much further [m] than the mouth the tutor leans in while it tips the container (its arm then has
    room to turn the container over the rim, not stretched)."""
    TRICKLE_FROM_DEG = 100.0
    """The tilt [deg] up to which the container is tipped quickly (the contents stay inside)."""
    TRICKLE_DEG_S = 15.0
    """Mean tilting speed [deg/s] beyond `TRICKLE_FROM_DEG`."""
    CLEARANCE = 0.03
    """How far [m] the container's lowest edge stays above the mouth's pouring height while it tilts: with
    room for the arm's lag when it tips the container back quickly, its bottom over the other's rim."""

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        side = self.hand_for(view, self.object)
        home = view.object_position(self.object)
        mouth = view.object_description(self.object).feature_point("top")
        rim = _top_of(view, self.into)
        toward, reach = _horizontal(rim - home), _horizontal(rim - view.shoulder(side))
        over = rim + [style.offset[0], style.offset[1], self.POUR_HEIGHT] - self.POUR_BACK * reach
        axis = tuple(np.cross([0.0, 0.0, 1.0], toward))
        radius = view.object_description(self.object).proxy.shape.size[0]

        def mouth_at(angle: float) -> np.ndarray:
            """The mouth over the rim at tilt `angle` [rad], high enough that the container's bottom clears the rim."""
            bottom = float(mouth[2]) * math.cos(angle) + radius * math.sin(angle) + self.CLEARANCE
            return over + [0.0, 0.0, max(0.0, bottom)]

        def tilt(start_deg: float, end_deg: float, seconds: float) -> Keyframe:
            """Tilt from `start_deg` on to `end_deg`, the mouth following `mouth_at` in 5 degree steps."""
            start, end = math.radians(start_deg), math.radians(end_deg)
            steps = max(1, math.ceil(abs(end - start) / math.radians(5.0)))
            path = Through(tuple(tuple(mouth_at(start + (end - start) * k / steps)) for k in range(1, steps + 1)))
            return Keyframe(seconds, hands={side: path}, orientations={side: Tilted(axis, end)})

        frames, palm = _reach_and_grasp(view, self.object, side, style)
        carry = _carry(view, side, home + mouth, mouth_at(0.0), style)
        carry[0].points[side] = mouth
        frames += carry
        quick = min(self.tilt_deg, self.TRICKLE_FROM_DEG)
        frames.append(tilt(0.0, quick, style.time(2.0 * quick / self.TRICKLE_FROM_DEG)))
        frames[-1].head = _head_for(view, over + self.LEAN * reach)
        if self.tilt_deg > quick:
            frames.append(tilt(quick, self.tilt_deg, style.time((self.tilt_deg - quick) / self.TRICKLE_DEG_S)))
        frames.append(Keyframe(self.seconds, hands={side: mouth_at(math.radians(self.tilt_deg))}))
        frames.append(tilt(self.tilt_deg, 0.0, style.time(1.0)))
        # Back by its bottom: carried by its mouth, a container lands as far off its place as
        # the wrist leaves it tilted (4 degrees: 1.5 cm), and drifts away pour by pour. And
        # turned as it was taken: tilting leaves its spin to the arm, which may have brought
        # the hand round to a side where the robot's hands are.
        back = _carry(view, side, mouth_at(0.0) - mouth, home + [0.0, 0.0, 0.003], style)
        back[0].points[side] = np.zeros(3)
        back[0].orientations[side] = AsTaken()
        return frames + back + _let_go_and_rest(view, side, self.object, home, palm, style)


@dataclass
class RaiseHand(Gesture):
    """Raise the left, the right or both hands above the head and keep them there."""

    hand: str
    kind = "raise_hand"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        sides = HANDS if self.hand == "both" else (self.hand,)
        head, _ = view.rest()
        # Out to the side first, then up: the hand stays clear of the tutor's own head.
        outward = {side: _outward(view, side) for side in sides}
        side_up = {side: view.shoulder(side) + 0.3 * outward[side] + [0.0, 0.0, 0.25] for side in sides}
        above = {side: view.shoulder(side) + 0.08 * outward[side] + [0.0, 0.0, 0.58] for side in sides}
        return [Keyframe(style.time(0.5), head=head, hands=side_up), Keyframe(style.time(0.6), hands=above)]


@dataclass
class LowerHands(Gesture):
    """Lower both hands to rest."""

    kind = "lower_hands"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        return _to_rest(view, HANDS, style)


@dataclass
class Refill(Gesture):
    """The world refills container `object` with its grains, then the tutor waits `seconds` while they settle."""

    object: str
    seconds: float = 1.0
    kind = "refill"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        return [Keyframe(0.05, events=(Fill(self.object),)), Keyframe(self.seconds)]


@dataclass
class SetDown(Gesture):
    """The world sets `object` down upright on the table at `at` (x, y) [m], then the tutor waits `seconds`.

    As an obstacle is put in the robot's way after the lesson: nobody's hand does it.
    """

    object: str
    at: tuple[float, float]
    seconds: float = 1.0
    kind = "set_down"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        return [Keyframe(0.05, events=(Set(self.object, tuple(self.at)),)), Keyframe(self.seconds)]


@dataclass
class Wait(Gesture):
    """Stay as you are for `seconds`."""

    seconds: float
    kind = "wait"

    def plan(self, view: TutorView, style: Style) -> list[Keyframe]:
        return [Keyframe(self.seconds)]


GESTURES: dict[str, type[Gesture]] = {
    g.kind: g for g in (Tap, Shake, Point, Hide, Show, PickAndPlace, Move, Pour, Refill, SetDown, RaiseHand, LowerHands,
                        Wait)
}


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) of `angle` [rad] about the unit `axis` (3,)."""
    a = axis / np.linalg.norm(axis)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
