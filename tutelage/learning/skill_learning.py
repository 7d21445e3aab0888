"""From demonstrations to a learned skill: sections 4.2 and 4.3 end to end.

`learn_skill` projects every demonstration into every task space of the pool, puts
them on a common time base of T steps by DTW (per space, onto that space's medoid
demonstration), scores each space by eq. (8), selects the most consistent positional
space (and, when asked, the most consistent angle space), and fits a GMM over
(time, task-space coordinates) with the number of Gaussians chosen by BIC. The time
axis of the model is seconds, 0 to the mean demonstration duration. A skill's
positional and angle models share one time base: for them, the demonstrations are
warped in both spaces together.

`update_skill` merges one more demonstration into a learned skill without the old
ones (the direct update of `tutelage.learning.incremental`), after warping it onto
the skill's time base by DTW against the skill's own reproduction (in both its spaces
together).

All randomness (k-means seeding) comes from `numpy.random.default_rng(seed)`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.learning.consistency import ANGLE_SCALE, POSITION_SCALE, SpaceScore, rank, score_space
from tutelage.learning.demonstration import Demonstration
from tutelage.learning.dtw import TimeAlignment, align_sets, resample, warp_onto
from tutelage.learning.gmr import regress
from tutelage.learning.imitation_metric import imitation_metric
from tutelage.learning.incremental import direct_update
from tutelage.learning.skill import LearnedSkill, SpaceModel
from tutelage.learning.task_space_pool import CAMERA_AXIS, TaskSpace, project, task_space_pool
from tutelage.learning.trajectory_learning import fit_trajectory_model, time_data
from tutelage.learning.validation import at_least

ANGLE_IN_METRES = float(np.sqrt(ANGLE_SCALE / POSITION_SCALE))
"""[m/rad] how an angle weighs against a position when both are aligned in time: 0.1 rad as
1 cm, the spreads at which the consistency score (eq. 8) halves in the two kinds of space."""


@dataclass(frozen=True, eq=False)
class PoolSelection:
    """The scored pool: positional spaces and (optionally) angle spaces, each best first.

    alignments: space name -> the demonstrations on the common time base (n, T, D).
    duration: mean demonstration duration in seconds (the time base spans 0..duration).
    """

    positions: list[SpaceScore]
    angles: list[SpaceScore]
    alignments: dict[str, TimeAlignment]
    duration: float

    @property
    def best(self) -> str:
        """The most consistent positional space."""
        return self.positions[0].name

    def scores(self) -> dict[str, float]:
        """Every space's score C, positional spaces first, each group best first."""
        return {s.name: s.score for s in self.positions + self.angles}


def _checked(demonstrations: Sequence[Demonstration], minimum: int, purpose: str) -> list[Demonstration]:
    demonstrations = list(demonstrations)
    if len(demonstrations) < minimum:
        raise ValueError(f"{purpose} needs at least {minimum} demonstrations, got {len(demonstrations)}")
    for k, demonstration in enumerate(demonstrations):
        if not isinstance(demonstration, Demonstration):
            raise ValueError(f"demonstration {k} must be a Demonstration, got {type(demonstration).__name__}")
        demonstration.check_relative_motion()
    return demonstrations


def _resampled(
    demonstrations: list[Demonstration], space: TaskSpace, time_steps: int, camera_axis: Sequence[float]
) -> np.ndarray:
    """The demonstrations projected into `space`, each resampled to T steps: (n, T, D)."""
    return np.stack([resample(d.times, project(d, space, camera_axis), time_steps) for d in demonstrations])


def _aligned_pool(
    demonstrations: list[Demonstration],
    spaces: Sequence[TaskSpace],
    time_steps: int,
    window: int | None,
    camera_axis: Sequence[float],
) -> dict[str, TimeAlignment]:
    sets = [_resampled(demonstrations, space, time_steps, camera_axis) for space in spaces]
    return {space.name: alignment for space, alignment in zip(spaces, align_sets(sets, window), strict=True)}


def _jointly_aligned(
    demonstrations: list[Demonstration],
    position: str,
    angle: str,
    time_steps: int,
    window: int | None,
    camera_axis: Sequence[float],
) -> tuple[np.ndarray, np.ndarray]:
    """The demonstrations in a positional and an angle space on one time base: (n, T, 3) and (n, T, 1).

    Aligned each on its own, the two would put different phases at the same time (a pour
    holds the bottle's mouth still while it tips the bottle: the position alone cannot
    time the tipping), and the robot would tip the bottle where the tutor was still
    lifting it. So they are warped together by DTW on (x, angle * `ANGLE_IN_METRES`).
    """
    joint = np.concatenate([
        _resampled(demonstrations, TaskSpace.parse(position), time_steps, camera_axis),
        ANGLE_IN_METRES * _resampled(demonstrations, TaskSpace.parse(angle), time_steps, camera_axis),
    ], axis=2)
    aligned = align_sets([joint], window)[0].trajectories
    return aligned[:, :, :3], aligned[:, :, 3:] / ANGLE_IN_METRES


def select_task_space(
    demonstrations: Sequence[Demonstration],
    time_steps: int = 100,
    include_angle: bool = False,
    position_scale: float = POSITION_SCALE,
    angle_scale: float = ANGLE_SCALE,
    window: int | None = None,
    camera_axis: Sequence[float] = CAMERA_AXIS,
) -> PoolSelection:
    """Score the whole pool by eq. (8) after DTW alignment; needs at least 2 demonstrations."""
    demonstrations = _checked(demonstrations, 2, "task-space selection")
    spaces = task_space_pool(include_angle)
    alignments = _aligned_pool(demonstrations, spaces, at_least("time_steps", time_steps, 2), window, camera_axis)
    positions = [score_space(s.name, alignments[s.name].trajectories, position_scale) for s in spaces if not s.is_angle]
    angles = [score_space(s.name, alignments[s.name].trajectories, angle_scale) for s in spaces if s.is_angle]
    duration = float(np.mean([d.duration for d in demonstrations]))
    return PoolSelection(_ranked(positions), _ranked(angles), alignments, duration)


def _ranked(scores: list[SpaceScore]) -> list[SpaceScore]:
    """Best first; tied spaces ordered by their mirrors' scores.

    In its own frame an object that is the same in every demonstration (the one bottle of
    all pours) scores alike at each of its feature points: `L2.top@L1.top`, `@L1.center`
    and `@L1.bottom` tie. The mirror relates that object's feature point from the other
    object's frame, where it does tell them apart.
    """
    by_name = {s.name: s.score for s in scores}
    return rank(scores, tie_break=lambda s: by_name[TaskSpace.parse(s.name).mirror.name])


def _space_model(
    space: str, aligned: np.ndarray, duration: float, rng: np.random.Generator, max_components: int
) -> SpaceModel:
    model = fit_trajectory_model(aligned, duration, rng, max_components).result.model
    return SpaceModel(space, model, model.weights * aligned.shape[0] * aligned.shape[1])


def learn_skill(
    demonstrations: Sequence[Demonstration],
    name: str = "skill",
    time_steps: int = 100,
    task_space: str | None = None,
    include_angle: bool = False,
    max_components: int = 8,
    seed: int = 0,
    window: int | None = None,
    position_scale: float = POSITION_SCALE,
    angle_scale: float = ANGLE_SCALE,
    camera_axis: Sequence[float] = CAMERA_AXIS,
) -> LearnedSkill:
    """Learn a skill from demonstrations of one task, each a `Demonstration` of L1 and L2.

    With `task_space` None the space is selected by consistency (at least 2
    demonstrations); naming a space skips the selection (and the pool scores) and
    works from a single demonstration. With `include_angle` the most consistent angle
    space is selected and modelled too. K is chosen by BIC among 1..max_components.
    """
    if task_space is not None and include_angle:
        raise ValueError("include_angle selects an angle space by consistency; it needs task_space=None")
    rng = np.random.default_rng(seed)
    demonstrations = list(demonstrations)
    if task_space is None:
        selection = select_task_space(
            demonstrations, time_steps, include_angle, position_scale, angle_scale, window, camera_axis
        )
        duration, scores = selection.duration, selection.scores()
        if include_angle:
            angle = selection.angles[0].name
            position, angles = _jointly_aligned(demonstrations, selection.best, angle, time_steps, window, camera_axis)
            models = [_space_model(selection.best, position, duration, rng, max_components),
                      _space_model(angle, angles, duration, rng, max_components)]
        else:
            models = [_space_model(selection.best, selection.alignments[selection.best].trajectories, duration, rng,
                                   max_components)]
    else:
        demonstrations = _checked(demonstrations, 1, "learning a skill")
        space = TaskSpace.parse(task_space)
        if space.is_angle:
            raise ValueError(f"task_space must be a positional space, got {task_space!r}")
        alignment = _aligned_pool(demonstrations, [space], at_least("time_steps", time_steps, 2), window, camera_axis)
        duration, scores = float(np.mean([d.duration for d in demonstrations])), {}
        models = [_space_model(task_space, alignment[task_space].trajectories, duration, rng, max_components)]
    return LearnedSkill(
        name=name,
        position=models[0],
        time_steps=time_steps,
        duration=duration,
        demonstrations=tuple(d.label for d in demonstrations),
        pool_scores=scores,
        orientation=models[1] if len(models) > 1 else None,
    )


def warp_onto_skill(
    skill: LearnedSkill,
    demonstration: Demonstration,
    window: int | None = None,
    camera_axis: Sequence[float] = CAMERA_AXIS,
) -> list[np.ndarray]:
    """A demonstration in each of the skill's spaces on its time base: [(T, 3)], or [(T, 3), (T, 1)]
    with an angle model.

    Warped by DTW against the skill's own reproduction, the spaces together, as they
    were aligned for learning (`_jointly_aligned`).
    """
    models = [skill.position] + ([] if skill.orientation is None else [skill.orientation])
    scales = [1.0, ANGLE_IN_METRES][: len(models)]
    trajectory = np.concatenate([
        scale * resample(demonstration.times, project(demonstration, TaskSpace.parse(m.task_space), camera_axis),
                         skill.time_steps)
        for m, scale in zip(models, scales, strict=True)
    ], axis=1)
    reference = np.concatenate([scale * regress(m.gmm, skill.times()).means
                                for m, scale in zip(models, scales, strict=True)], axis=1)
    warped = warp_onto(trajectory, reference, window)
    return [part / scale for part, scale in zip(np.split(warped, [3], axis=1)[: len(models)], scales, strict=True)]


def _updated(model: SpaceModel, skill: LearnedSkill, warped: np.ndarray) -> SpaceModel:
    """`model` with one more demonstration (T, D) on the skill's time base merged in."""
    gmm, sums = direct_update(model.gmm, model.responsibility_sums, time_data(warped[None], skill.duration))
    return SpaceModel(model.task_space, gmm, sums)


def mean_imitation_metric(skill: LearnedSkill, demonstrations: Sequence[Demonstration]) -> float:
    """The metric of imitation per sample, L / T, averaged over `demonstrations`, each warped
    onto the skill's time base in its positional space (higher is better)."""
    times = skill.times()
    return float(np.mean([
        imitation_metric(skill.position.gmm, times, warp_onto_skill(skill, d)[0]) / times.size
        for d in _checked(demonstrations, 1, "the metric of imitation")
    ]))


def update_skill(
    skill: LearnedSkill,
    demonstration: Demonstration,
    window: int | None = None,
    camera_axis: Sequence[float] = CAMERA_AXIS,
) -> LearnedSkill:
    """Merge one more demonstration into `skill` without its old data (incremental learning).

    The task space, time base and pool scores stay those of the skill.
    """
    _checked([demonstration], 1, "updating a skill")
    warped = warp_onto_skill(skill, demonstration, window, camera_axis)
    orientation = None if skill.orientation is None else _updated(skill.orientation, skill, warped[1])
    return LearnedSkill(
        name=skill.name,
        position=_updated(skill.position, skill, warped[0]),
        time_steps=skill.time_steps,
        duration=skill.duration,
        demonstrations=(*skill.demonstrations, demonstration.label),
        pool_scores=skill.pool_scores,
        orientation=orientation,
    )
