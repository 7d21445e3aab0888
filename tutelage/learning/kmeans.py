"""k-means with k-means++ seeding, the initialisation of EM (section 4.3)."""

from __future__ import annotations

import numpy as np


def _squared_distances(data: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(N, D) and (K, D) -> (N, K) squared Euclidean distances."""
    return np.maximum((data**2).sum(1)[:, None] - 2.0 * data @ centres.T + (centres**2).sum(1)[None], 0.0)


def _seed(data: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """k-means++: each new centre drawn with probability proportional to its squared distance."""
    centres = [data[rng.integers(data.shape[0])]]
    closest = _squared_distances(data, centres[0][None])[:, 0]
    for _ in range(1, count):
        total = closest.sum()
        index = rng.choice(data.shape[0], p=closest / total) if total > 0 else rng.integers(data.shape[0])
        centres.append(data[index])
        closest = np.minimum(closest, _squared_distances(data, data[index][None])[:, 0])
    return np.array(centres)


def kmeans(data: np.ndarray, count: int, rng: np.random.Generator, restarts: int = 3, max_iter: int = 50) -> np.ndarray:
    """Labels (N,) in 0..count-1 of the best of `restarts` Lloyd runs on data (N, D).

    "Best" is the smallest within-cluster sum of squares. A cluster that empties keeps
    its previous centre, so every label may not be used when `count` exceeds the number
    of distinct points.
    """
    best_labels, best_inertia = None, np.inf
    for _ in range(restarts):
        centres = _seed(data, count, rng)
        labels = np.full(data.shape[0], -1)
        for _ in range(max_iter):
            distances = _squared_distances(data, centres)
            new_labels = np.argmin(distances, axis=1)
            if np.array_equal(new_labels, labels):
                break
            labels = new_labels
            for k in range(count):
                members = labels == k
                if members.any():
                    centres[k] = data[members].mean(axis=0)
        inertia = distances[np.arange(data.shape[0]), labels].sum()
        if inertia < best_inertia:
            best_labels, best_inertia = labels, inertia
    return best_labels
