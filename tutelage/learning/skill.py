"""A learned movement primitive, expressed on linked objects, never on object identities."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from tutelage.learning.gmm import GaussianMixture
from tutelage.learning.gmr import GaussianSeries, regress, transform_gaussians
from tutelage.learning.task_space_pool import TaskSpace
from tutelage.learning.validation import at_least, finite_array, positive


@dataclass(frozen=True, eq=False)
class SpaceModel:
    """A mixture over (t, x) in one task space, with its incremental-learning state.

    gmm: over D = 1 + task-space dimension axes, axis 0 the time in seconds.
    responsibility_sums: (K,) summed responsibilities of all data seen (E0 of the
    direct update), so new demonstrations can be merged without the old ones.
    """

    task_space: str
    gmm: GaussianMixture
    responsibility_sums: np.ndarray

    def __post_init__(self) -> None:
        space = TaskSpace.parse(self.task_space)
        if self.gmm.n_features != 1 + space.dimension:
            raise ValueError(
                f"the mixture of {self.task_space} must have {1 + space.dimension} axes (time + space), "
                f"got {self.gmm.n_features}"
            )
        sums = finite_array("responsibility_sums", self.responsibility_sums, (self.gmm.n_components,))
        if (sums < 0).any():
            raise ValueError("responsibility_sums must be >= 0")
        object.__setattr__(self, "responsibility_sums", sums)


@dataclass(frozen=True, eq=False)
class LearnedSkill:
    """A movement primitive: where, in which relation of L1 and L2, and how it moves.

    position: the model in the selected positional task space (e.g. "L1.bottom@L2.top").
    orientation: optionally the model of the selected angle space ("L1.angle@L2").
    time_steps: T of the common time base; duration: its length in seconds (mean of
    the demonstrations it was learned from).
    demonstrations: labels of the demonstrations it has learned from, in order.
    pool_scores: consistency score of every task space of the pool, best first.
    """

    name: str
    position: SpaceModel
    time_steps: int
    duration: float
    demonstrations: tuple[str, ...]
    pool_scores: Mapping[str, float]
    orientation: SpaceModel | None = field(default=None)

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("a skill needs a non-empty name")
        if TaskSpace.parse(self.position.task_space).is_angle:
            raise ValueError(f"position must be a positional task space, got {self.position.task_space}")
        if self.orientation is not None and not TaskSpace.parse(self.orientation.task_space).is_angle:
            raise ValueError(f"orientation must be an angle task space, got {self.orientation.task_space}")
        object.__setattr__(self, "time_steps", at_least("time_steps", self.time_steps, 2))
        object.__setattr__(self, "duration", positive("duration", self.duration))
        if not all(isinstance(label, str) for label in self.demonstrations):
            raise ValueError("demonstrations must be a sequence of labels (str)")
        object.__setattr__(self, "demonstrations", tuple(self.demonstrations))
        scores = {TaskSpace.parse(name).name: float(score) for name, score in dict(self.pool_scores).items()}
        if not all(np.isfinite(score) for score in scores.values()):
            raise ValueError("pool_scores must be finite numbers")
        object.__setattr__(self, "pool_scores", scores)

    @property
    def task_space(self) -> str:
        """Name of the positional task space, e.g. "L1.bottom@L2.top"."""
        return self.position.task_space

    @property
    def roles(self) -> dict[str, str]:
        """Linked object -> role: "point" (its feature point is what the model describes) or "frame"."""
        space = TaskSpace.parse(self.task_space)
        return {space.point_object: "point", space.frame_object: "frame"}

    def times(self) -> np.ndarray:
        """(T,) the common time base in seconds, from 0 to `duration`."""
        return np.linspace(0.0, self.duration, self.time_steps)

    def reproduce(self, times: np.ndarray | None = None) -> GaussianSeries:
        """GMR of the positional model: means (Q, 3) in the task frame, metres, covariances (Q, 3, 3)."""
        return regress(self.position.gmm, self.times() if times is None else times)

    def reproduce_angle(self, times: np.ndarray | None = None) -> GaussianSeries:
        """GMR of the angle model: means (Q, 1) [rad], covariances (Q, 1, 1).

        Raises:
            ValueError: if the skill has no angle model.
        """
        if self.orientation is None:
            raise ValueError(f"skill {self.name!r} has no angle model (it was learned without include_angle)")
        return regress(self.orientation.gmm, self.times() if times is None else times)

    def reproduce_in_world(
        self, frame_position: np.ndarray, frame_rotation: np.ndarray, frame_feature_point: np.ndarray
    ) -> GaussianSeries:
        """GMR in the world for a pose of the frame object (the one with role "frame").

        frame_position (3,) and frame_rotation (3, 3) are the frame object's pose in the
        world, frame_feature_point (3,) its feature point of the task space in its own
        frame (e.g. the top of whatever object is linked now). The means (T, 3) are then
        world positions of the point object's feature point.
        """
        position = finite_array("frame_position", frame_position, (3,))
        rotation = finite_array("frame_rotation", frame_rotation, (3, 3))
        origin = position + rotation @ finite_array("frame_feature_point", frame_feature_point, (3,))
        return transform_gaussians(self.reproduce(), rotation, origin)
