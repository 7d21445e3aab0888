"""Multi-dimensional DTW against dtaidistance, and temporal normalisation."""

import numpy as np
import pytest
from dtaidistance import dtw as peer_dtw
from dtaidistance import dtw_ndim as peer_dtw_ndim

from tutelage.learning.dtw import align_sets, dtw, dtw_batch, normalize_time, warp_onto


@pytest.mark.parametrize("lengths, dimension", [((60, 45), 3), ((30, 30), 2), ((17, 40), 1)])
def test_distance_and_path_equal_dtaidistance(lengths, dimension):
    rng = np.random.default_rng(sum(lengths) + dimension)
    a, b = rng.normal(size=(lengths[0], dimension)), rng.normal(size=(lengths[1], dimension))
    ours = dtw(a, b)
    if dimension == 1:
        assert ours.distance == pytest.approx(peer_dtw.distance(a[:, 0], b[:, 0]), rel=1e-12)
        _, matrix = peer_dtw.warping_paths(a[:, 0], b[:, 0])
    else:
        assert ours.distance == pytest.approx(peer_dtw_ndim.distance(a, b), rel=1e-12)
        _, matrix = peer_dtw_ndim.warping_paths(a, b)
    assert np.array_equal(ours.path, np.array(peer_dtw.best_path(matrix)))


def test_band_matches_dtaidistance_whose_window_counts_one_more():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=80), rng.normal(size=80)
    for band in (1, 4, 10):
        # dtaidistance's window w allows |i - j| < w; ours allows |i - j| <= band.
        assert dtw(a, b, window=band).distance == pytest.approx(peer_dtw.distance(a, b, window=band + 1), rel=1e-12)
        assert np.abs(np.diff(dtw(a, b, window=band).path, axis=1)).max() <= band


def test_the_path_is_monotonic_and_its_cost_is_the_distance():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(70, 3))
    result = dtw(a, b)
    path = result.path
    assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (49, 69)
    assert {tuple(step) for step in np.diff(path, axis=0)} <= {(1, 0), (0, 1), (1, 1)}
    assert np.sqrt(((a[path[:, 0]] - b[path[:, 1]]) ** 2).sum()) == pytest.approx(result.distance, rel=1e-12)


def test_a_batch_equals_its_pairs_one_by_one():
    rng = np.random.default_rng(3)
    first, second = rng.normal(size=(6, 40, 2)), rng.normal(size=(6, 35, 2))
    distances, paths = dtw_batch(first, second)
    for k in range(6):
        single = dtw(first[k], second[k])
        assert distances[k] == pytest.approx(single.distance, rel=1e-12)
        assert np.array_equal(paths[k], single.path)


def _warped_copies(rng, count, steps=200):
    """A 2-D curve shown `count` times at different speeds, with a little noise."""
    demonstrations, times = [], []
    for _ in range(count):
        t = np.linspace(0.0, rng.uniform(1.5, 3.0), steps)
        u = (t / t[-1]) ** rng.uniform(0.6, 1.6)
        curve = np.column_stack([np.sin(2 * np.pi * u), np.cos(3 * np.pi * u)])
        demonstrations.append(curve + rng.normal(0.0, 0.01, curve.shape))
        times.append(t)
    return times, demonstrations


def test_normalisation_removes_the_timing_differences():
    times, demonstrations = _warped_copies(np.random.default_rng(4), 5)
    alignment = normalize_time(times, demonstrations, time_steps=100)
    assert alignment.trajectories.shape == (5, 100, 2)
    reference = alignment.trajectories[alignment.reference]
    before = [np.interp(np.linspace(0, 1, 100), np.linspace(0, 1, 200), d[:, 0]) for d in demonstrations]
    spread_before = np.mean([np.abs(b - reference[:, 0]).max() for b in before])
    spread_after = np.abs(alignment.trajectories - reference).max(axis=(1, 2)).mean()
    assert spread_after < 0.25 * spread_before
    assert np.allclose(alignment.distances, alignment.distances.T) and np.all(np.diag(alignment.distances) == 0)


def test_the_reference_is_the_medoid():
    t = np.linspace(0.0, 1.0, 50)
    base = np.column_stack([t, np.sin(4 * t)])
    offsets = [0.0, 0.3, -0.25, 0.6, -0.5]
    alignment = normalize_time([t] * 5, [base + o for o in offsets], time_steps=50)
    assert alignment.reference == 0
    assert np.argmin(alignment.distances.sum(axis=1)) == alignment.reference


def test_sets_of_different_dimension_align_in_one_batch_like_alone():
    rng = np.random.default_rng(6)
    positions, angles = rng.normal(size=(4, 30, 3)).cumsum(axis=1), rng.normal(size=(4, 30, 1)).cumsum(axis=1)
    together = align_sets([positions, angles])
    alone = [align_sets([positions])[0], align_sets([angles])[0]]
    for a, b in zip(together, alone, strict=True):
        assert a.reference == b.reference and np.allclose(a.trajectories, b.trajectories)


def test_warp_onto_keeps_the_reference_length():
    t = np.linspace(0, 1, 80)
    reference = np.column_stack([np.sin(3 * t), t])
    slower = np.column_stack([np.sin(3 * t**1.5), t**1.5])
    warped = warp_onto(slower, reference)
    assert warped.shape == reference.shape
    assert np.abs(warped - reference).max() < np.abs(slower - reference).max()


def test_bad_demonstrations_are_named():
    t = np.linspace(0.0, 1.0, 20)
    good = np.column_stack([t, t**2])
    with pytest.raises(ValueError, match="trajectory 1 has 3 dimensions, trajectory 0 has 2"):
        normalize_time([t, t], [good, np.column_stack([t, t, t])])
    with pytest.raises(ValueError, match=r"trajectory 1 contains NaN at index \(4, 1\)"):
        normalize_time([t, t], [good, np.where(np.arange(20)[:, None] == 4, [0.0, np.nan], good)])
    with pytest.raises(ValueError, match="trajectory 1 is degenerate: it is constant"):
        normalize_time([t, t], [good, np.ones((20, 2))])
    with pytest.raises(ValueError, match=r"times\[0\] must be strictly increasing"):
        normalize_time([t[::-1], t], [good, good])
    with pytest.raises(ValueError, match="at least one"):
        normalize_time([], [])
    with pytest.raises(ValueError, match="window must be >= the length difference 10"):
        dtw(np.zeros(20), np.zeros(30), window=5)
