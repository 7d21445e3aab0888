"""Time the learning pipeline against the same steps done with peer libraries.

Workload: 5 synthesised stacking demonstrations resampled to 100 steps, projected into
the 18 positional task spaces; DTW onto each space's medoid, consistency scores, the
best space's GMM with K chosen by BIC among 1..8, and GMR at all 100 steps.

- learn_skill_s: `tutelage.learning.learn_skill` plus GMR of the result.
- peer_learn_skill_s: the same steps with dtaidistance (DTW distances and paths, C
  library), scikit-learn's GaussianMixture fitted for every K (BIC picks one), and the
  gmr package for regression (means and covariances). Projection, resampling,
  warping and scores are the shared numpy code.

Each figure is the median wall time of 5 runs after a warm-up. Prints, asserts nothing.
Run: python benchmarks/learn_skill.py
"""

from __future__ import annotations

import statistics
import time

import gmr
import numpy as np
from dtaidistance import dtw as peer_dtw
from dtaidistance import dtw_ndim
from sklearn.mixture import GaussianMixture

from tutelage.learning.consistency import rank, score_space
from tutelage.learning.dtw import resample, warp
from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import stacking_demonstrations
from tutelage.learning.task_space_pool import project, task_space_pool
from tutelage.learning.trajectory_learning import time_data

STEPS = 100
REPEATS = 5


def ours(demonstrations):
    skill = learn_skill(demonstrations, time_steps=STEPS, seed=0)
    return skill.task_space, skill.reproduce()


def _peer_align(trajectories):
    """Warp (n, T, D) onto the medoid with dtaidistance's DTW."""
    count = len(trajectories)
    distances = np.zeros((count, count))
    for a in range(count):
        for b in range(a + 1, count):
            distances[a, b] = distances[b, a] = dtw_ndim.distance(trajectories[a], trajectories[b], use_c=True)
    reference = int(np.argmin(distances.sum(axis=1)))
    aligned = np.empty_like(trajectories)
    for k in range(count):
        if k == reference:
            aligned[k] = trajectories[k]
            continue
        _, matrix = dtw_ndim.warping_paths(trajectories[k], trajectories[reference], use_c=True)
        aligned[k] = warp(trajectories[k], np.array(peer_dtw.best_path(matrix)), STEPS)
    return aligned


def peer(demonstrations):
    duration = float(np.mean([d.duration for d in demonstrations]))
    aligned = {}
    for space in task_space_pool():
        trajectories = np.stack([resample(d.times, project(d, space), STEPS) for d in demonstrations])
        aligned[space.name] = _peer_align(trajectories)
    best = rank(score_space(name, a) for name, a in aligned.items())[0].name
    data = time_data(aligned[best], duration)
    fits = [GaussianMixture(k, covariance_type="full", reg_covar=1e-6, random_state=0).fit(data) for k in range(1, 9)]
    chosen = min(fits, key=lambda m: m.bic(data))
    model = gmr.GMM(chosen.n_components, priors=chosen.weights_, means=chosen.means_, covariances=chosen.covariances_)
    query = np.linspace(0.0, duration, STEPS)
    means = model.predict([0], query[:, None])
    covariances = np.array([model.condition([0], [t]).to_mvn().covariance for t in query])
    return best, (means, covariances)


def median_seconds(function, demonstrations):
    function(demonstrations)
    samples = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        function(demonstrations)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    demonstrations = stacking_demonstrations(5, np.random.default_rng(0))
    ours_space, peer_space = ours(demonstrations)[0], peer(demonstrations)[0]
    ours_s = median_seconds(ours, demonstrations)
    peer_s = median_seconds(peer, demonstrations)
    print(f"selected_space: {ours_space} (peer: {peer_space})")
    print(f"learn_skill_s: {ours_s:.4f}")
    print(f"peer_learn_skill_s: {peer_s:.4f}")
    print(f"ratio: {ours_s / peer_s:.3f}")


if __name__ == "__main__":
    main()
