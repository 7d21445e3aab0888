"""The skill learner: one confirmed demonstration at a time, with its reasons to ask for more."""

import numpy as np
import pytest

from tutelage.learning import synthetic
from tutelage.sequencing.learner import SkillLearner, mirror_space

STACKING_PAIR = {"L1.bottom@L2.top", "L2.top@L1.bottom"}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stacking_demonstrations_one_by_one_select_the_stacking_pair(seed):
    learner = SkillLearner("stacking", seed=seed)
    reports = [learner.remember(d) for d in synthetic.stacking_demonstrations(5, np.random.default_rng(seed))]
    assert reports[0].skill is None and reports[0].ranking == {} and "only 1 demonstration" in reports[0].request
    assert all(r.skill is not None and np.isfinite(r.metric) for r in reports[1:])
    assert reports[-1].skill.task_space in STACKING_PAIR
    assert set(list(reports[-1].ranking)[:2]) == STACKING_PAIR
    assert len(reports[-1].skill.demonstrations) == 5
    assert reports[-1].request is None


def test_a_skill_kept_in_its_space_is_updated_not_relearned():
    learner = SkillLearner("stacking")
    reports = [learner.remember(d) for d in synthetic.stacking_demonstrations(4, np.random.default_rng(3))]
    spaces = [r.skill.task_space for r in reports[1:]]
    for previous, report, space in zip(spaces, reports[2:], spaces[1:]):
        assert report.relearned == (space != previous)


def test_a_forced_space_learns_from_the_first_demonstration():
    learner = SkillLearner("stacking", task_space="L1.center@L2.center")
    report = learner.remember(synthetic.stacking_demonstrations(1, np.random.default_rng(0))[0])
    assert report.skill.task_space == "L1.center@L2.center" and report.ranking == {}


def test_mirror_of_a_space():
    assert mirror_space("L1.bottom@L2.top") == "L2.top@L1.bottom"
    with pytest.raises(ValueError):
        SkillLearner("x", task_space="L1.side@L2.top")
