"""Learning from the live stream: demonstrations cut from short-term memory, learned one by one.

A segment of the tutor's hand moving an object becomes a `Demonstration` on the
linked objects L1 and L2 of that moment (`demonstration_from_memory`). The tutor then
confirms it or not; each remembered demonstration goes to `SkillLearner.remember`,
which ranks the task-space pool over the remembered demonstrations (eq. 8; the last
`KEPT_DEMONSTRATIONS` of them), learns the skill in the best space (from two
demonstrations on), and from then on merges each new demonstration by the direct
incremental update while the selection stays; if the best space changes, the skill is
learned anew in it. After each it reports the ranking, the
metric of imitation and, beyond the paper, whether the robot should ask for another
demonstration and why (`LearningReport.request`).

Ignored demonstrations never reach the learner, so they leave no trace in the skill.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tutelage.learning.consistency import tied
from tutelage.learning.demonstration import FEATURE_POINTS, Demonstration, ObjectTrack
from tutelage.learning.skill import LearnedSkill
from tutelage.learning.skill_learning import (
    PoolSelection,
    learn_skill,
    mean_imitation_metric,
    select_task_space,
    update_skill,
)
from tutelage.learning.task_space_pool import TaskSpace
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.memory.short_term import ShortTermMemory, Window

MIN_DEMONSTRATIONS = 3
"""Fewer remembered demonstrations than this and the robot asks for another."""
KEPT_DEMONSTRATIONS = 10
"""The learner keeps the last this many remembered demonstrations: the pool is ranked, a skill learned
anew and the metric taken over them; older ones live on in the skill through its incremental updates.
Bounds a long session's memory, and the time a demonstration takes to learn from (the ranking's DTW
grows faster than their number: 0.7 s for 10 synthetic stackings, 3.5 s for 22)."""
CLEAR_LEAD = 1.15
"""The best space is clearly ahead when its score is this many times that of every space outside its
mirror pair (and the spaces that tie with either: the same relation up to a constant offset)."""
MIN_DISPLACEMENT = 0.05
"""[m] a demonstration moves L1 at least this far relative to L2, along the world's axes (a shake
ends where it began)..."""
MIN_TURN = np.radians(45.0)
"""[rad] ...or turns it at least this far on the way (a pour may put the bottle back where it stood)."""
AGREEMENT_SPREAD = 0.01
"""[m] the robot asks for more while the demonstrations, aligned in the skill's space, agree
nowhere closer than this (RMS spread): where a stacking ends, while a pour pours (it ends back
where each bottle stood)."""
REST_GAP = 0.015
"""[m] a demonstration starts and ends with the moved object standing on something: its
bottom at most this far from the top of the table or of an object under it (not held up
in the air, as at the turns of a shake)."""
LOOK_BACK = 1.0
"""[s] a demonstration's window reaches back at most this far before its segment started, to
where the moved object last stood on something (the hand's correlation with it rises only
once the lift is under way)."""
STANDING_TILT = np.radians(30.0)
"""[rad] an object tilted further than this does not stand on another object (it may lie on the table)."""
UNDERSIDE_BAND = 0.005
"""[m] the corners of an object's proxy this close to its lowest one make up its underside."""


class NotADemonstration(ValueError):
    """A segment that cannot be learned from (e.g. it does not involve two linked objects)."""


def demonstration_from_memory(
    memory: ShortTermMemory,
    pom: PersistentObjectMemory,
    start: float,
    end: float,
    moved: str,
    label: str,
    linked_at: float | None = None,
) -> Demonstration:
    """The window [start, end] s of short-term memory as a demonstration on L1 and L2.

    The window reaches back from `start` to where the moved object last stood on
    something (`last_rest`). `moved` is the object the tutor's hand moved. L1 and L2 are the linked objects at
    time `linked_at` (the end of the window if None); the moved object must be one of them.

    Raises:
        NotADemonstration: naming why (an unlinked object, objects unknown in the window).
    """
    linked = memory.linked_at(end if linked_at is None else linked_at)
    l1, l2 = linked.get("L1"), linked.get("L2")
    if l1 is None or l2 is None:
        raise NotADemonstration(f"{label}: {moved} was moved while fewer than two objects were linked")
    if moved not in (l1, l2):
        raise NotADemonstration(f"{label}: {moved} was moved, but the linked objects are L1 = {l1}, L2 = {l2}")
    window = memory.window(last_rest(memory, pom, moved, start), end)
    tracks = []
    for name in (l1, l2):
        positions = window.positions.get(name)
        if positions is None or not np.all(np.isfinite(positions)):
            raise NotADemonstration(f"{label}: {name} was not known throughout {start:.2f}-{end:.2f} s")
        try:
            positions, rotations = window.bridged(name)  # a lost marker's gap, not the POM's held pose
        except ValueError as why:
            raise NotADemonstration(f"{label}: {why}") from None
        description = pom.description(name)
        features = {f: description.feature_point(f) for f in FEATURE_POINTS}
        tracks.append(ObjectTrack(positions, rotations, features))
    demonstration = Demonstration(window.times, tracks[0], tracks[1], label)
    # World axes, not L2's: a seen L2's rotation may wobble by degrees (a camera's box yaw), which
    # would swing a still L1 some centimetres about it.
    relation = tracks[0].positions - tracks[1].positions
    moved_by = float(np.linalg.norm(relation[-1] - relation[0]))
    up = np.einsum("nji,nj->ni", tracks[1].rotations, tracks[0].rotations[:, :, 2])  # L1's axis in L2's frame
    turned = float(np.arccos(np.clip(up @ up[0], -1.0, 1.0)).max())
    if moved_by < MIN_DISPLACEMENT and turned < MIN_TURN:
        raise NotADemonstration(f"{label}: {l1} ended {moved_by * 100:.1f} cm from where it began relative to {l2}"
                                f" and never turned more than {np.degrees(turned):.0f} deg")
    poses = world_poses(window)
    for sample, when in ((0, "began"), (-1, "ended")):
        gap = support_gap_at(pom, moved, {name: track[sample] for name, track in poses.items()})
        if gap > REST_GAP:
            raise NotADemonstration(f"{label}: {moved} {when} in the air, {gap * 100:.1f} cm from anything it could stand on")
    return demonstration


def last_rest(memory: ShortTermMemory, pom: PersistentObjectMemory, moved: str, start: float) -> float:
    """The latest snapshot time [s] in [start - `LOOK_BACK`, start] at which `moved` stood on something; start if none.

    The poses are those of `world_poses`: a pose the POM merely held while a marker was
    lost is no evidence that the object still stood there.
    """
    try:
        window = memory.window(start - LOOK_BACK, start)
    except ValueError:
        return start
    poses = world_poses(window)
    if moved not in poses:
        return start
    for sample in range(len(window.times) - 1, -1, -1):
        if support_gap_at(pom, moved, {name: track[sample] for name, track in poses.items()}) <= REST_GAP:
            return float(window.times[sample])
    return start


def world_poses(window: Window) -> dict[str, np.ndarray]:
    """Every object's world poses (N, 4, 4) over `window`, its gaps in sight bridged (`Window.bridged`).

    An object no sensor saw in the window keeps the poses the POM held (NaN where it did
    not know it yet); one it never knew there is left out.
    """
    poses = {}
    for name, positions in window.positions.items():
        if not np.isfinite(positions).any():
            continue
        try:
            positions, rotations = window.bridged(name)
        except ValueError:
            rotations = window.rotations[name]
        track = np.broadcast_to(np.eye(4), (len(window.times), 4, 4)).copy()
        track[:, :3, :3], track[:, :3, 3] = rotations, positions
        poses[name] = track
    return poses


def support_gap_at(pom: PersistentObjectMemory, moved: str, poses: Mapping[str, np.ndarray]) -> float:
    """[m] how far the underside of `moved` is from the nearest surface under it; inf if none is.

    `poses` are the world poses (4, 4) of the objects at one instant (`moved` among them).
    The underside is the middle of the lowest corners of its bounding proxy: the bottom
    of an upright object, the edge of one knocked over (it lies, it is not held up). The
    surfaces are the tops of the memory's static elements (the table) and the top feature
    points of the other objects, each where it lies under the underside (within the
    element's box, within the object's bounding radius); an object stands on another
    only upright (within `STANDING_TILT`: a bottle tipped over a glass's rim is poured, not put down).
    """
    pose = poses[moved]
    corners = pom.description(moved).proxy.corners() @ pose[:3, :3].T + pose[:3, 3]
    underside = corners[corners[:, 2] <= corners[:, 2].min() + UNDERSIDE_BAND].mean(axis=0)
    gaps = [np.inf]
    for element in pom.static.values():
        box = element.part.corners() @ element.pose[:3, :3].T + element.pose[:3, 3]
        low, high = box.min(axis=0), box.max(axis=0)
        if np.all(underside[:2] >= low[:2]) and np.all(underside[:2] <= high[:2]):
            gaps.append(abs(underside[2] - high[2]))
    for name, other in poses.items():
        if name == moved or pose[2, 2] < np.cos(STANDING_TILT):
            continue
        description = pom.description(name)
        top = other[:3, :3] @ description.feature_point("top") + other[:3, 3]
        radius = float(np.max(np.hypot(*description.proxy.corners()[:, :2].T)))
        if np.linalg.norm(top[:2] - underside[:2]) <= radius:
            gaps.append(abs(underside[2] - top[2]))
    return float(min(gaps))


@dataclass(frozen=True)
class LearningReport:
    """What the learner made of one more remembered demonstration.

    skill: the skill so far (None before two demonstrations, unless a space is forced).
    ranking: every positional space and its score C, best first (empty while unranked).
    count: how many demonstrations have been remembered so far.
    metric: the metric of imitation per sample over the kept demonstrations.
    request: why the robot wants another demonstration, or None when it has enough.
    """

    count: int
    skill: LearnedSkill | None
    ranking: dict[str, float]
    metric: float | None
    request: str | None
    relearned: bool


class SkillLearner:
    """Learns one skill incrementally from the demonstrations the tutor confirms.

    Args:
        name: the skill's name (and its file's, in skill memory).
        task_space: force this positional space instead of selecting one (ablation).
        include_angle: also select and model an angle space (pouring, footnote 1).
        seed: seeds the k-means initialisation.
        kept: how many of the last remembered demonstrations it keeps (`KEPT_DEMONSTRATIONS`).
    """

    def __init__(self, name: str, task_space: str | None = None, include_angle: bool = False, seed: int = 0,
                 kept: int = KEPT_DEMONSTRATIONS) -> None:
        if task_space is not None:
            TaskSpace.parse(task_space)
        self.name = name
        self.task_space = task_space
        self.include_angle = include_angle
        self.seed = seed
        if kept < MIN_DEMONSTRATIONS:
            raise ValueError(f"the learner must keep at least {MIN_DEMONSTRATIONS} demonstrations, got {kept}")
        self.demonstrations: deque[Demonstration] = deque(maxlen=kept)
        """The last `kept` remembered demonstrations."""
        self.remembered = 0
        """How many demonstrations it has remembered in all."""
        self.skill: LearnedSkill | None = None
        self.selection: PoolSelection | None = None
        """The pool scored over the remembered demonstrations (from two on)."""

    def remember(self, demonstration: Demonstration) -> LearningReport:
        """Learn from one more confirmed demonstration; see `LearningReport`."""
        demonstration.check_relative_motion()
        self.demonstrations.append(demonstration)
        self.remembered += 1
        demos = list(self.demonstrations)
        ranking: dict[str, float] = {}
        relearned = False
        selection = None
        if len(demos) >= 2:
            selection = select_task_space(demos, include_angle=self.include_angle)
            ranking = {s.name: s.score for s in selection.positions}
            self.selection = selection
        best = self.task_space or (next(iter(ranking)) if ranking else None)
        if best is not None:
            if self.skill is None or self.skill.task_space != best:
                self.skill = self._learn(demos, best)
                relearned = True
            else:
                self.skill = update_skill(self.skill, demonstration)
        metric = mean_imitation_metric(self.skill, demos) if self.skill is not None else None
        return LearningReport(self.remembered, self.skill, ranking, metric, self._request(selection), relearned)

    def _learn(self, demonstrations: list[Demonstration], space: str) -> LearnedSkill:
        if self.task_space is not None:
            return learn_skill(demonstrations, self.name, task_space=space, seed=self.seed)
        return learn_skill(demonstrations, self.name, include_angle=self.include_angle, seed=self.seed)

    def _request(self, selection: PoolSelection | None) -> str | None:
        count = self.remembered
        if count < MIN_DEMONSTRATIONS or selection is None:
            return f"only {count} demonstration{'s' if count > 1 else ''} so far; {MIN_DEMONSTRATIONS} are needed"
        ranking = {s.name: s.score for s in selection.positions}
        if self.task_space is None:
            best, score = next(iter(ranking.items()))
            mirror = ranking[mirror_space(best)]
            rival, rival_score = next((n, s) for n, s in ranking.items() if not (tied(s, score) or tied(s, mirror)))
            if score < CLEAR_LEAD * rival_score:
                return f"{best} ({score:.1f}) is not clearly ahead of {rival} ({rival_score:.1f})"
        assert self.skill is not None
        aligned = selection.alignments[self.skill.task_space].trajectories  # (n, T, 3)
        spread = float(np.sqrt(aligned.var(axis=0, ddof=1).sum(axis=1).min()))
        if spread > AGREEMENT_SPREAD:
            return f"the demonstrations agree nowhere closer than {spread * 100:.1f} cm"
        return None


def mirror_space(name: str) -> str:
    """The same relation seen from the other object: "L1.bottom@L2.top" -> "L2.top@L1.bottom"."""
    return TaskSpace.parse(name).mirror.name
