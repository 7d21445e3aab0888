"""Input checks shared by the learning modules, with errors that name the field.

Every public entry point of `tutelage.learning` funnels its arrays through these
helpers, so a wrong shape, a NaN or a non-increasing clock is reported as a
`ValueError` naming the offending field and what was expected, never silently
propagated into a NaN model.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _shape_text(shape: Sequence[int | None]) -> str:
    names = iter("NMKL")
    axes = [next(names) if s is None else str(s) for s in shape]
    return "(" + ", ".join(axes) + ("," if len(axes) == 1 else "") + ")"


def finite_array(name: str, value: object, shape: Sequence[int | None]) -> np.ndarray:
    """Return `value` as a float64 array of the given shape with only finite entries.

    `shape` lists the expected size of each axis; `None` accepts any size >= 1.
    Raises ValueError naming `name` on a wrong number of axes, a wrong size, an
    empty axis, or a NaN/inf entry (the first bad index is reported).
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a numeric array of shape {_shape_text(shape)}: {error}") from None
    expected = _shape_text(shape)
    if array.ndim != len(shape) or any(
        (want is not None and got != want) or got == 0 for got, want in zip(array.shape, shape, strict=True)
    ):
        raise ValueError(f"{name} must have shape {expected}, got {array.shape}")
    bad = ~np.isfinite(array)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        kind = "NaN" if np.isnan(array[index]) else "inf"
        raise ValueError(f"{name} contains {kind} at index {index if len(index) > 1 else index[0]}")
    return array


def increasing_times(name: str, value: object) -> np.ndarray:
    """Return `value` as a finite (N,) array of strictly increasing times in seconds, N >= 2."""
    times = finite_array(name, value, (None,))
    if times.size < 2:
        raise ValueError(f"{name} must hold at least 2 samples, got {times.size}")
    steps = np.diff(times)
    if (steps <= 0).any():
        index = int(np.argmax(steps <= 0)) + 1
        raise ValueError(
            f"{name} must be strictly increasing; sample {index} ({times[index]}) follows {times[index - 1]}"
        )
    return times


def positive(name: str, value: float) -> float:
    """Return `value` as a float, raising ValueError unless it is finite and > 0."""
    number = float(value)
    if not np.isfinite(number) or number <= 0:
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return number


def at_least(name: str, value: int, minimum: int) -> int:
    """Return `value` as an int, raising ValueError if it is below `minimum`."""
    number = int(value)
    if number != value or number < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return number


def rotation_array(name: str, value: object, count: int) -> np.ndarray:
    """Return `value` as a (count, 3, 3) array of rotation matrices (orthonormal, det +1, to 1e-3)."""
    rotations = finite_array(name, value, (count, 3, 3))
    error = np.abs(np.einsum("nji,njk->nik", rotations, rotations) - np.eye(3)).max(axis=(1, 2))
    bad = (error > 1e-3) | (np.linalg.det(rotations) <= 0)
    if bad.any():
        index = int(np.argmax(bad))
        raise ValueError(f"{name}[{index}] is not a rotation matrix (orthonormal with determinant +1)")
    return rotations


def moving(name: str, trajectory: np.ndarray, tolerance: float) -> np.ndarray:
    """Return `trajectory` (N, D), raising ValueError if it never leaves its first sample by `tolerance`."""
    span = float(np.abs(trajectory - trajectory[0]).max())
    if span <= tolerance:
        raise ValueError(f"{name} is degenerate: it is constant (spans {span:.3g} <= {tolerance:g})")
    return trajectory
