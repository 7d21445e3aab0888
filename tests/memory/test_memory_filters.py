"""The median-then-low-pass filter's median, against sorting."""

from collections import deque

import numpy as np

from tutelage.memory.filters import _median


def test_the_median_of_a_few_readings_is_the_sorted_middle():
    """One to five readings of three coordinates, with ties: the middle of the sorted readings (the mean of the
    middle two for an even count), value for value."""
    rng = np.random.default_rng(0)
    for count in range(1, 6):
        for _ in range(300):
            readings = rng.normal(size=(count, 3))
            if rng.random() < 0.3:
                readings = readings.round(1)  # ties
            ordered = np.sort(readings, axis=0)
            middle = count // 2
            expected = ordered[middle] if count % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])
            np.testing.assert_array_equal(_median(deque(readings)), expected)
