"""The consistency score of eq. (8)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage.learning.consistency import (
    POSITION_SCALE,
    SpaceScore,
    consistency_terms,
    inter_trial_variance,
    rank,
    score_space,
)


def test_the_variance_is_the_trace_of_the_sample_covariance_at_each_step():
    aligned = np.random.default_rng(0).normal(size=(5, 20, 3))
    expected = [np.trace(np.cov(aligned[:, t].T)) for t in range(20)]
    assert inter_trial_variance(aligned) == pytest.approx(expected)


def test_the_variance_does_not_depend_on_the_orientation_of_the_frame():
    rng = np.random.default_rng(1)
    aligned = rng.normal(size=(4, 10, 3))
    turned = aligned @ Rotation.random(rng=rng).as_matrix().T + [1.0, 2.0, 3.0]
    assert inter_trial_variance(turned) == pytest.approx(inter_trial_variance(aligned))


def test_terms_follow_the_reciprocal_of_eq_8():
    # Two demonstrations 2 cm apart along x at every step: sigma_t = (0.02)^2 / 2 m^2.
    aligned = np.zeros((2, 7, 3))
    aligned[1, :, 0] = 0.02
    terms = consistency_terms(aligned)
    assert terms == pytest.approx(np.full(7, 1.0 / (1.0 + POSITION_SCALE * 0.02**2 / 2)))
    assert score_space("L1.bottom@L2.top", aligned).score == pytest.approx(terms.sum())


def test_identical_demonstrations_score_the_number_of_steps():
    aligned = np.tile(np.random.default_rng(2).normal(size=(1, 30, 3)), (3, 1, 1))
    assert score_space("x", aligned).score == pytest.approx(30.0)


def test_ranking_is_best_first_and_stable_on_ties():
    scores = [SpaceScore("a", 1.0, np.ones(1)), SpaceScore("b", 3.0, np.ones(1)), SpaceScore("c", 1.0, np.ones(1))]
    assert [s.name for s in rank(scores)] == ["b", "a", "c"]


def test_ties_are_ordered_by_the_tie_break():
    scores = [SpaceScore(n, v, np.ones(1)) for n, v in (("a", 1.0), ("b", 3.0), ("c", 1.0 + 1e-12), ("d", 0.5))]
    second = {"a": 0.1, "b": 0.0, "c": 0.9, "d": 1.0}
    assert [s.name for s in rank(scores, tie_break=lambda s: second[s.name])] == ["b", "c", "a", "d"]


def test_one_demonstration_has_no_inter_trial_variance():
    with pytest.raises(ValueError, match="at least 2 demonstrations, got 1"):
        inter_trial_variance(np.zeros((1, 10, 3)))
    with pytest.raises(ValueError, match="scale must be a positive number"):
        consistency_terms(np.zeros((2, 10, 3)), scale=0.0)
