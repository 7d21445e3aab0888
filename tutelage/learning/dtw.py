"""Multi-dimensional Dynamic Time Warping and temporal normalisation of demonstrations.

The local cost of matching sample i of `a` (N, D) with sample j of `b` (M, D) is the
squared Euclidean distance |a_i - b_j|^2; the DTW distance is the square root of the
smallest summed cost along a monotonic warping path from (0, 0) to (N-1, M-1) with
steps (1, 0), (0, 1), (1, 1). This is the convention of dtaidistance's `dtw_ndim`.
An optional Sakoe-Chiba band restricts the path to |i - j| <= window.

The accumulated-cost recursion is computed along anti-diagonals, vectorised over the
cells of a diagonal and over a batch of pairs at once, so the 18 task spaces x all
pairs of demonstrations cost one pass of N + M numpy steps.

Normalisation onto a common time base (`normalize_time`): every demonstration is
first resampled linearly to T samples evenly spaced in its own time, then warped onto
a reference by DTW. The reference is the medoid, the demonstration with the smallest
summed DTW distance to all others, so no single outlying demonstration dictates the
timing. A demonstration's value at reference step j is the mean of its samples that
the warping path matches with j.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.learning.validation import at_least, finite_array, increasing_times, moving


@dataclass(frozen=True, eq=False)
class DtwResult:
    """DTW distance of two sequences and the warping path as (L, 2) index pairs (i, j)."""

    distance: float
    path: np.ndarray


@dataclass(frozen=True, eq=False)
class TimeAlignment:
    """Demonstrations on a common time base.

    trajectories: (n, T, D), demonstration k warped onto the reference's T steps.
    reference: index of the reference (medoid) demonstration.
    distances: (n, n) symmetric DTW distances between the resampled demonstrations.
    """

    trajectories: np.ndarray
    reference: int
    distances: np.ndarray


def _squared_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(B, N, D) and (B, M, D) -> (B, N, M) squared Euclidean distances, summed per axis for exactness."""
    cost = np.zeros((a.shape[0], a.shape[1], b.shape[1]))
    for axis in range(a.shape[2]):
        cost += (a[:, :, None, axis] - b[:, None, :, axis]) ** 2
    return cost


def _accumulate(cost: np.ndarray, window: int | None) -> np.ndarray:
    """Accumulated cost of (B, N, M) costs in skewed layout S[k, i, b] = D_b[i, k - i].

    D is 1-based with an infinite border and D[0, 0] = 0, so S has shape
    (N + M + 1, N + 1, B) and the distance of pair b is sqrt(S[N + M, N, b]).
    """
    batch, n, m = cost.shape
    i, j = np.meshgrid(np.arange(1, n + 1), np.arange(1, m + 1), indexing="ij")
    skewed_cost = np.full((n + m + 1, n + 1, batch), np.inf)
    allowed = np.ones_like(i, dtype=bool) if window is None else np.abs(i - j) <= window
    skewed_cost[(i + j)[allowed], i[allowed]] = cost[:, i[allowed] - 1, j[allowed] - 1].T
    accumulated = np.full((n + m + 1, n + 1, batch), np.inf)
    accumulated[0, 0] = 0.0
    for k in range(2, n + m + 1):
        lo, hi = max(1, k - m), min(n, k - 1) + 1
        best = np.minimum(accumulated[k - 1, lo - 1 : hi - 1], accumulated[k - 1, lo:hi])
        np.minimum(best, accumulated[k - 2, lo - 1 : hi - 1], out=best)
        accumulated[k, lo:hi] = skewed_cost[k, lo:hi] + best
    return accumulated


def _backtrack(accumulated: np.ndarray, columns: np.ndarray) -> list[np.ndarray]:
    """Optimal warping paths (0-based (L, 2) arrays) of the batch `columns`, ties preferring the diagonal."""
    n = accumulated.shape[1] - 1
    m = accumulated.shape[0] - 1 - n
    i = np.full(columns.size, n)
    j = np.full(columns.size, m)
    steps = [np.stack([i, j], axis=1)]
    moves = np.array([[1, 1], [1, 0], [0, 1]])
    while ((i > 1) | (j > 1)).any():
        k = i + j
        candidates = np.stack(
            [accumulated[k - 2, i - 1, columns], accumulated[k - 1, i - 1, columns], accumulated[k - 1, i, columns]]
        )
        move = moves[np.argmin(candidates, axis=0)]
        done = (i == 1) & (j == 1)
        i = np.where(done, i, i - move[:, 0])
        j = np.where(done, j, j - move[:, 1])
        steps.append(np.stack([i, j], axis=1))
    stacked = np.stack(steps, axis=1) - 1
    paths = []
    for walk in stacked:
        length = int(np.argmax((walk == 0).all(axis=1))) + 1
        paths.append(walk[:length][::-1])
    return paths


def _checked_window(window: int | None, n: int, m: int) -> int | None:
    if window is None:
        return None
    window = at_least("window", window, 1)
    if window < abs(n - m):
        raise ValueError(f"window must be >= the length difference {abs(n - m)} so a path exists, got {window}")
    return window


def dtw_batch(
    first: np.ndarray, second: np.ndarray, window: int | None = None, paths: bool = True
) -> tuple[np.ndarray, list[np.ndarray]]:
    """DTW of B pairs at once: (B, N, D) against (B, M, D).

    Returns (distances (B,), warping paths: B arrays (L_b, 2) of (i, j), or [] if not
    `paths`).
    """
    first = finite_array("first", first, (None, None, None))
    second = finite_array("second", second, (first.shape[0], None, first.shape[2]))
    accumulated = _accumulate(
        _squared_distances(first, second), _checked_window(window, first.shape[1], second.shape[1])
    )
    distances = np.sqrt(accumulated[-1, -1])
    return distances, _backtrack(accumulated, np.arange(first.shape[0])) if paths else []


def dtw(a: np.ndarray, b: np.ndarray, window: int | None = None) -> DtwResult:
    """DTW distance and warping path of a (N, D) against b (M, D) (1-D input is one axis)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a = a[:, None] if a.ndim == 1 else a
    b = b[:, None] if b.ndim == 1 else b
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise ValueError(f"a and b must be (N, D) and (M, D) with the same D, got {a.shape} and {b.shape}")
    distances, paths = dtw_batch(a[None], b[None], window)
    return DtwResult(float(distances[0]), paths[0])


def resample(times: np.ndarray, values: np.ndarray, count: int) -> np.ndarray:
    """Linear resampling of values (N, D) at times (N,) onto `count` evenly spaced times -> (count, D)."""
    times = increasing_times("times", times)
    values = finite_array("values", values, (times.size, None))
    grid = np.linspace(times[0], times[-1], at_least("count", count, 2))
    return np.stack([np.interp(grid, times, column) for column in values.T], axis=1)


def warp(trajectory: np.ndarray, path: np.ndarray, count: int) -> np.ndarray:
    """Mean of the samples of trajectory (T, D) matched by `path` (L, 2) with each of `count` reference steps."""
    sums = np.zeros((count, trajectory.shape[1]))
    np.add.at(sums, path[:, 1], trajectory[path[:, 0]])
    return sums / np.bincount(path[:, 1], minlength=count)[:, None]


def align_sets(sets: Sequence[np.ndarray], window: int | None = None) -> list[TimeAlignment]:
    """Warp each set of n resampled demonstrations (n, T, D_s) onto its medoid, in one batch.

    All sets share n and T (D may differ, e.g. positions and angles). n >= 1.
    """
    count, steps = sets[0].shape[:2]
    if count == 1:
        return [TimeAlignment(s.copy(), 0, np.zeros((1, 1))) for s in sets]
    pairs = [(a, b) for a in range(count) for b in range(a + 1, count)]
    firsts, seconds = [a for a, _ in pairs], [b for _, b in pairs]
    cost = np.concatenate([_squared_distances(s[firsts], s[seconds]) for s in sets])
    accumulated = _accumulate(cost, _checked_window(window, steps, steps))
    pair_distances = np.sqrt(accumulated[-1, -1]).reshape(len(sets), len(pairs))
    distances = np.zeros((len(sets), count, count))
    for p, (a, b) in enumerate(pairs):
        distances[:, a, b] = distances[:, b, a] = pair_distances[:, p]
    references = np.argmin(distances.sum(axis=2), axis=1)
    pair_index = {pair: p for p, pair in enumerate(pairs)}
    columns = [
        s * len(pairs) + pair_index[min(other, reference), max(other, reference)]
        for s, reference in enumerate(references)
        for other in range(count)
        if other != reference
    ]
    paths = iter(_backtrack(accumulated, np.array(columns)))  # in the order the loop below consumes them
    alignments = []
    for s, reference in enumerate(references):
        warped = np.empty_like(sets[s])
        for other in range(count):
            if other == reference:
                warped[other] = sets[s][other]
                continue
            path = next(paths)
            warped[other] = warp(sets[s][other], path[:, ::-1] if other > reference else path, steps)
        alignments.append(TimeAlignment(warped, int(reference), distances[s]))
    return alignments


def warp_onto(trajectory: np.ndarray, reference: np.ndarray, window: int | None = None) -> np.ndarray:
    """Trajectory (N, D) DTW-warped onto the time base of reference (T, D) -> (T, D)."""
    return warp(trajectory, dtw(trajectory, reference, window).path, reference.shape[0])


def normalize_time(
    times: Sequence[np.ndarray],
    trajectories: Sequence[np.ndarray],
    time_steps: int = 100,
    window: int | None = None,
) -> TimeAlignment:
    """Resample each demonstration (N_k, D) at times (N_k,) to `time_steps` and DTW-align them.

    Raises ValueError for no demonstrations, mismatched lengths or dimensions, NaNs,
    non-increasing times or a constant (degenerate) trajectory, naming the demonstration.
    """
    if len(trajectories) == 0 or len(times) != len(trajectories):
        raise ValueError(
            f"need one times array per trajectory and at least one, got {len(times)} and {len(trajectories)}"
        )
    first = np.asarray(trajectories[0])
    dimension = first.shape[1] if first.ndim == 2 else None
    resampled = []
    for k, (t, x) in enumerate(zip(times, trajectories, strict=True)):
        t = increasing_times(f"times[{k}]", t)
        x = finite_array(f"trajectory {k}", x, (t.size, None))
        if x.shape[1] != dimension:
            raise ValueError(f"trajectory {k} has {x.shape[1]} dimensions, trajectory 0 has {dimension}")
        resampled.append(resample(t, moving(f"trajectory {k}", x, 1e-12), time_steps))
    return align_sets([np.stack(resampled)], window)[0]
