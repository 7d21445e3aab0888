"""Learning from demonstrations on plain arrays: segmentation, task-space pool, DTW, GMM/GMR.

Section 4 of Mühlig, Gienger & Steil 2012 with Calinon & Billard's incremental
learning, product of Gaussians and metric of imitation. No simulator is imported:
everything works on arrays of poses (metres, radians, seconds; world z up).

Modules, in the order data flows through them:

- `segmentation` (with `velocity`; shapes from `tutelage.description.shapes`): hand-object
  correlation, eqs. (3)-(7), cutting a tutor stream into demonstrations.
- `demonstration`: the poses of linked objects L1, L2 over one demonstration.
- `task_space_pool`: the 18 feature-point relations (and the tilt angle) and projection.
- `dtw`: multi-dimensional DTW and normalisation onto a common time base.
- `consistency`: eq. (8) and the ranking of the pool.
- `gmm`, `kmeans`, `model_selection`: EM with k-means initialisation, BIC heuristic.
- `gmr`: regression, frame transforms and the product of Gaussians.
- `incremental`: the direct update; `imitation_metric`: log-likelihood of a trajectory.
- `trajectory_learning`: one movement from arrays; `skill_learning`: the whole
  pipeline to a `skill.LearnedSkill`; `synthetic`: seeded stacking/pouring demos.

Saving and loading skills lives in `tutelage.memory.skill_memory`.
"""

from tutelage.learning.demonstration import Demonstration, ObjectTrack
from tutelage.learning.segmentation import BodyTrack, Segment, SegmentationParams, segment
from tutelage.learning.skill import LearnedSkill, SpaceModel
from tutelage.learning.skill_learning import PoolSelection, learn_skill, select_task_space, update_skill
from tutelage.learning.trajectory_learning import TrajectoryModel, learn_trajectories, reproduction_error

__all__ = [
    "BodyTrack",
    "Demonstration",
    "LearnedSkill",
    "ObjectTrack",
    "PoolSelection",
    "Segment",
    "SegmentationParams",
    "SpaceModel",
    "TrajectoryModel",
    "learn_skill",
    "learn_trajectories",
    "reproduction_error",
    "segment",
    "select_task_space",
    "update_skill",
]
