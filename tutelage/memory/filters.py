"""Filters that steady sensed positions: a median over the last few readings, then a low-pass.

The median removes single outliers (a mismatched detection, a tracker glitch); the
first-order low-pass smooths the remaining jitter. Both together delay the estimate by
roughly half the median window plus the low-pass time constant, so they are sized for
perception at 10-100 Hz, not for control.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class MedianLowPass:
    """Median of the last `window` readings, then an exponential low-pass with time constant `tau`.

    Args:
        window: number of readings in the median (1 disables it).
        tau: low-pass time constant [s] (0 disables it).
    """

    def __init__(self, window: int = 3, tau: float = 0.03) -> None:
        if window < 1 or tau < 0:
            raise ValueError(f"window must be >= 1 and tau >= 0, got {window} and {tau}")
        self.window = window
        self.tau = tau
        self._readings: deque[np.ndarray] = deque(maxlen=window)
        self._state: np.ndarray | None = None
        self._time: float | None = None

    def __call__(self, value: np.ndarray, time: float) -> np.ndarray:
        """Filter a new reading `value`, shape (d,), taken at `time` [s]; returns the estimate (d,)."""
        self._readings.append(np.asarray(value, dtype=float))
        median = _median(self._readings)
        if self._state is None or self.tau == 0.0:
            self._state = median
        else:
            alpha = 1.0 - np.exp(-max(time - self._time, 0.0) / self.tau)
            self._state = self._state + alpha * (median - self._state)
        self._time = time
        return self._state.copy()

    def reset(self) -> None:
        """Forget the history (e.g. after an object reappears somewhere else)."""
        self._readings.clear()
        self._state = None
        self._time = None


def _median(readings: deque[np.ndarray]) -> np.ndarray:
    """Element-wise median of a few readings, each shape (d,); `np.median` costs ten times more on such tiny arrays.

    Of one, two or three readings (the usual window) it is picked with minima and maxima,
    no sort: the same values as sorting, which only ever selects (and averages the middle
    two of an even count, as here).
    """
    count = len(readings)
    if count == 1:
        return readings[0].copy()
    if count == 2:
        return 0.5 * (readings[0] + readings[1])
    if count == 3:
        a, b, c = readings
        return np.maximum(np.minimum(a, b), np.minimum(np.maximum(a, b), c))
    ordered = np.sort(np.stack(readings), axis=0)
    middle = count // 2
    return ordered[middle] if count % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])
