"""The paper's figures drawn from a learned session's result: the pool, the demonstrations, the optimisation."""

import json

import numpy as np
import pytest

from tutelage.architecture.interactive import CENTRES, learning_record
from tutelage.architecture.learning_figures import write_figures
from tutelage.cli import main
from tutelage.control.movement_optimisation import VIOLATIONS, OptimisedMovement
from tutelage.learning import synthetic
from tutelage.sequencing.learner import SkillLearner


def _result(optimised: bool) -> dict:
    """A result as a learned pouring session writes it, from five synthetic pours (through JSON)."""
    learner = SkillLearner("pouring", include_angle=True)
    reports = [learner.remember(d) for d in synthetic.pouring_demonstrations(5, np.random.default_rng(0))]
    optimisation = None
    if optimised:
        iterations = tuple({"total": 10.0 / (k + 1), "imitation": 5.0 / (k + 1), "joint_limits": 0.0, "collision": 0.01,
                            "smoothness": 0.2, "joint_speeds": 0.0, VIOLATIONS: float(max(0, 40 - 10 * k))}
                           for k in range(6))
        optimisation = OptimisedMovement(np.zeros(2), np.zeros((2, 4)), iterations[0], iterations[-1],
                                         (), 0.5, iterations, 0.04).as_dict()
    result = {"scenario": "pouring", "selected_space": learner.skill.task_space,
              "pool_scores": reports[-1].ranking, "metric_after_each": [r.metric for r in reports],
              "learning": learning_record(learner), "optimisation": optimisation}
    return json.loads(json.dumps(result))


@pytest.mark.parametrize("optimised", [False, True])
def test_the_figures_are_drawn_from_the_result(tmp_path, optimised):
    result = _result(optimised)
    assert set(result["learning"]["spaces"]) == {result["selected_space"], CENTRES}
    assert np.array(result["learning"]["spaces"][CENTRES]["aligned"]).shape == (5, 100, 3)
    paths = write_figures(result, tmp_path / "figures")
    names = ["pool_scores.png", "demonstrations.png"] + (["optimisation.png"] if optimised else [])
    assert [p.name for p in paths] == names
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_a_result_that_learned_nothing_has_no_figures(tmp_path):
    with pytest.raises(ValueError, match="learned no skill"):
        write_figures({"pool_scores": {}, "learning": None}, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_tutelage_figures_draws_them_from_a_saved_result_and_names_a_bad_file(tmp_path, capsys):
    saved = tmp_path / "result.json"
    saved.write_text(json.dumps({"seed": 0, "result": _result(True)}))  # as a sweep's runs.jsonl line holds it
    assert main(["figures", str(saved), str(tmp_path / "figures")]) == 0
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == [
        "demonstrations.png", "optimisation.png", "pool_scores.png"]
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    assert main(["figures", str(broken), str(tmp_path / "other")]) == 2
    assert f"{broken}: cannot read a result from it" in capsys.readouterr().err
    assert not (tmp_path / "other").exists()
