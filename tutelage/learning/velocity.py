"""Smoothed linear and angular velocities of a rigid body from sampled poses.

Differentiating tracker poses sample by sample amplifies their noise (3 mm of noise at
100 Hz is 0.4 m/s of velocity noise), so every velocity here is the slope of a local
least-squares line fitted over a window of `window` seconds centred on each sample, a
first-order Savitzky-Golay derivative written for possibly irregular sample times. At
100 Hz a 0.2 s window reduces 3 mm of position noise to about 0.01 m/s per axis.

Orientation is fitted the same way in the tangent space at each sample: the rotations
of the window are expressed as world-frame rotation vectors log(R_j R_t^T) relative to
the centre sample t, whose fitted slope is the angular velocity in the world frame.
At the ends of the stream the window is clamped (the edge sample is repeated), which
biases the estimate there towards zero.
"""

from __future__ import annotations

import numpy as np

from tutelage.learning.validation import finite_array, increasing_times, positive, rotation_array


def _window_indices(times: np.ndarray, window: float) -> np.ndarray:
    """(N, W) indices of the samples in the window centred on each sample, clamped at the ends."""
    half = max(1, round(0.5 * window / float(np.median(np.diff(times)))))
    offsets = np.arange(-half, half + 1)
    return np.clip(np.arange(times.size)[:, None] + offsets, 0, times.size - 1)


def _slopes(window_times: np.ndarray, window_values: np.ndarray) -> np.ndarray:
    """Least-squares slopes of (N, W, D) values against (N, W) times -> (N, D)."""
    centred = window_times - window_times.mean(axis=1, keepdims=True)
    return np.einsum("nw,nwd->nd", centred, window_values) / np.sum(centred**2, axis=1)[:, None]


def log_rotations(rotations: np.ndarray) -> np.ndarray:
    """The rotation vectors (..., 3) of rotation matrices (..., 3, 3): the log map of SO(3).

    Exact up to angles near pi, which a window of a few tenths of a second never sees.
    """
    cos = np.clip((np.einsum("...ii->...", rotations) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    vee = 0.5 * np.stack([rotations[..., 2, 1] - rotations[..., 1, 2], rotations[..., 0, 2] - rotations[..., 2, 0],
                          rotations[..., 1, 0] - rotations[..., 0, 1]], axis=-1)
    sin = np.sin(angle)
    scale = np.where(sin > 1e-9, angle / np.where(sin > 1e-9, sin, 1.0), 1.0)
    return scale[..., None] * vee


def body_velocities(
    times: np.ndarray, positions: np.ndarray, rotations: np.ndarray, window: float = 0.2
) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed velocities of a body from its poses.

    Args:
        times: (N,) strictly increasing sample times in seconds.
        positions: (N, 3) body-frame origin in the world frame, metres.
        rotations: (N, 3, 3) world-from-body rotation matrices.
        window: width in seconds of the local fit (at least 3 samples are used).

    Returns:
        (linear, angular): (N, 3) velocity of the body origin in m/s and (N, 3)
        angular velocity in rad/s, both in the world frame.
    """
    times = increasing_times("times", times)
    count = times.size
    positions = finite_array("positions", positions, (count, 3))
    rotations = rotation_array("rotations", rotations, count)
    indices = _window_indices(times, positive("window", window))
    window_times = times[indices]
    linear = _slopes(window_times, positions[indices])
    width = indices.shape[1]
    relative = np.einsum("nwij,nkj->nwik", rotations[indices], rotations)  # R_j R_t^T, (N, W, 3, 3)
    angular = _slopes(window_times, log_rotations(relative))
    return linear, angular
