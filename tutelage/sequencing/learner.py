"""Learning from the live stream: demonstrations cut from short-term memory, learned one by one.

A segment of the tutor's hand moving an object becomes a `Demonstration` on the
linked objects L1 and L2 of that moment (`demonstration_from_memory`). The tutor then
confirms it or not; each remembered demonstration goes to `SkillLearner.remember`,
which ranks the task-space pool over all remembered demonstrations (eq. 8), learns the
skill in the best space (from two demonstrations on), and from then on merges each new
demonstration by the direct incremental update while the selection stays; if the best
space changes, the skill is learned anew in it. After each it reports the ranking, the
metric of imitation and, beyond the paper, whether the robot should ask for another
demonstration and why (`LearningReport.request`).

Ignored demonstrations never reach the learner, so they leave no trace in the skill.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tutelage.learning.demonstration import FEATURE_POINTS, Demonstration, ObjectTrack
from tutelage.learning.skill import LearnedSkill
from tutelage.learning.skill_learning import learn_skill, mean_imitation_metric, select_task_space, update_skill
from tutelage.learning.task_space_pool import TaskSpace, project
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.memory.short_term import ShortTermMemory, Window

MIN_DEMONSTRATIONS = 3
"""Fewer remembered demonstrations than this and the robot asks for another."""
CLEAR_LEAD = 1.15
"""The best space is clearly ahead when its score is this many times that of every space outside its mirror pair."""
MIN_DISPLACEMENT = 0.05
"""[m] a demonstration moves L1 at least this far relative to L2 (a shake ends where it began)."""
END_SPREAD = 0.01
"""[m] RMS spread of the demonstrations' end points (in the skill's space) above which the robot asks for more."""
REST_GAP = 0.015
"""[m] a demonstration starts and ends with the moved object standing on something: its
bottom at most this far from the top of the table or of an object under it (not held up
in the air, as at the turns of a shake)."""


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

    `moved` is the object the tutor's hand moved. L1 and L2 are the linked objects at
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
    window = memory.window(start, end)
    tracks = []
    for name in (l1, l2):
        positions, rotations = window.positions.get(name), window.rotations.get(name)
        if positions is None or not np.all(np.isfinite(positions)):
            raise NotADemonstration(f"{label}: {name} was not known throughout {start:.2f}-{end:.2f} s")
        description = pom.description(name)
        features = {f: description.feature_point(f) for f in FEATURE_POINTS}
        tracks.append(ObjectTrack(positions, rotations, features))
    demonstration = Demonstration(window.times, tracks[0], tracks[1], label)
    relation = np.einsum("nji,nj->ni", tracks[1].rotations, tracks[0].positions - tracks[1].positions)
    moved_by = float(np.linalg.norm(relation[-1] - relation[0]))
    if moved_by < MIN_DISPLACEMENT:
        raise NotADemonstration(f"{label}: {l1} ended {moved_by * 100:.1f} cm from where it began relative to {l2}")
    for sample, when in ((0, "began"), (-1, "ended")):
        gap = support_gap(window, pom, moved, sample)
        if gap > REST_GAP:
            raise NotADemonstration(f"{label}: {moved} {when} in the air, {gap * 100:.1f} cm from anything it could stand on")
    return demonstration


def support_gap(window: Window, pom: PersistentObjectMemory, moved: str, sample: int = -1) -> float:
    """[m] how far the bottom of `moved` is from the nearest surface under it, at the window's `sample`.

    The surfaces are the tops of the memory's static elements (the table) and the top
    feature points of the other objects in the window, each where it lies under the
    bottom (within the element's box, within the object's bounding radius); inf if none does.
    """
    bottom = window.rotations[moved][sample] @ pom.description(moved).feature_point("bottom") + window.positions[moved][sample]
    gaps = [np.inf]
    for element in pom.static.values():
        corners = element.part.corners() @ element.pose[:3, :3].T + element.pose[:3, 3]
        low, high = corners.min(axis=0), corners.max(axis=0)
        if np.all(bottom[:2] >= low[:2]) and np.all(bottom[:2] <= high[:2]):
            gaps.append(abs(bottom[2] - high[2]))
    for name, positions in window.positions.items():
        if name == moved or not np.all(np.isfinite(positions[sample])):
            continue
        description = pom.description(name)
        top = window.rotations[name][sample] @ description.feature_point("top") + positions[sample]
        radius = float(np.max(np.hypot(*description.proxy.corners()[:, :2].T)))
        if np.linalg.norm(top[:2] - bottom[:2]) <= radius:
            gaps.append(abs(bottom[2] - top[2]))
    return float(min(gaps))


@dataclass(frozen=True)
class LearningReport:
    """What the learner made of one more remembered demonstration.

    skill: the skill so far (None before two demonstrations, unless a space is forced).
    ranking: every positional space and its score C, best first (empty while unranked).
    metric: the metric of imitation per sample over the remembered demonstrations.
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
    """

    def __init__(self, name: str, task_space: str | None = None, include_angle: bool = False, seed: int = 0) -> None:
        if task_space is not None:
            TaskSpace.parse(task_space)
        self.name = name
        self.task_space = task_space
        self.include_angle = include_angle
        self.seed = seed
        self.demonstrations: list[Demonstration] = []
        self.skill: LearnedSkill | None = None

    def remember(self, demonstration: Demonstration) -> LearningReport:
        """Learn from one more confirmed demonstration; see `LearningReport`."""
        demonstration.check_relative_motion()
        self.demonstrations.append(demonstration)
        demos = self.demonstrations
        ranking: dict[str, float] = {}
        relearned = False
        if len(demos) >= 2:
            selection = select_task_space(demos, include_angle=self.include_angle)
            ranking = {s.name: s.score for s in selection.positions}
        best = self.task_space or (next(iter(ranking)) if ranking else None)
        if best is not None:
            if self.skill is None or self.skill.task_space != best:
                self.skill = self._learn(demos, best)
                relearned = True
            else:
                self.skill = update_skill(self.skill, demonstration)
        metric = mean_imitation_metric(self.skill, demos) if self.skill is not None else None
        return LearningReport(len(demos), self.skill, ranking, metric, self._request(ranking), relearned)

    def _learn(self, demonstrations: list[Demonstration], space: str) -> LearnedSkill:
        if self.task_space is not None:
            return learn_skill(demonstrations, self.name, task_space=space, seed=self.seed)
        return learn_skill(demonstrations, self.name, include_angle=self.include_angle, seed=self.seed)

    def _request(self, ranking: dict[str, float]) -> str | None:
        count = len(self.demonstrations)
        if count < MIN_DEMONSTRATIONS:
            return f"only {count} demonstration{'s' if count > 1 else ''} so far; {MIN_DEMONSTRATIONS} are needed"
        if self.task_space is None:
            best, score = next(iter(ranking.items()))
            mirror = mirror_space(best)
            rival, rival_score = next((n, s) for n, s in ranking.items() if n not in (best, mirror))
            if score < CLEAR_LEAD * rival_score:
                return f"{best} ({score:.1f}) is not clearly ahead of {rival} ({rival_score:.1f})"
        assert self.skill is not None
        space = TaskSpace.parse(self.skill.task_space)
        ends = np.stack([project(d, space)[-1] for d in self.demonstrations])
        spread = float(np.sqrt(ends.var(axis=0, ddof=1).sum()))
        if spread > END_SPREAD:
            return f"the end point still varies by {spread * 100:.1f} cm"
        return None


def mirror_space(name: str) -> str:
    """The same relation seen from the other object: "L1.bottom@L2.top" -> "L2.top@L1.bottom"."""
    space = TaskSpace.parse(name)
    return TaskSpace(space.frame_object, space.frame_feature, space.point_object, space.point_feature).name
