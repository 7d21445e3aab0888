"""The interactive session: the chart, the primitives and the learned skill in the simulator."""

import numpy as np
import pytest

from tutelage.architecture.interactive import InteractiveSession
from tutelage.architecture.learned_stacking import STACKING_SCRIPT, instruction, run_learned_stacking, with_candle
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.learning import learn_skill, synthetic
from tutelage.memory.procedural import ProceduralMemory
from tutelage.scenarios.success import check_stacking
from tutelage.scenarios.tutor_script import load_script

STACKING_PAIR = {"L1.bottom@L2.top", "L2.top@L1.bottom"}


OBJECTS = {"blocks": ("cyan", "white"), "candle": ("candle", "holder")}


def _instructed_session(hands: str, objects: str = "blocks", seed: int = 0) -> InteractiveSession:
    """The teaching scene with only the final instruction played: cyan onto white, or the candle into its holder."""
    taught = load_script(STACKING_SCRIPT, seed)
    scene = with_candle(taught.scene, seed) if objects == "candle" else taught.scene
    return InteractiveSession(builtin_humanoid(), scene, builtin_tutor(), instruction(*OBJECTS[objects], hands),
                              ProceduralMemory.shipped("stacking"), "stacking", seed=seed, echo=None)


def _reproduce(hands: str, objects: str, space: str) -> InteractiveSession:
    """The instructed session with a skill learned from synthetic stackings in `space`, run to its outcome."""
    interactive = _instructed_session(hands, objects)
    demonstrations = synthetic.stacking_demonstrations(5, np.random.default_rng(0))
    interactive.learner.skill = learn_skill(demonstrations, "stacking", task_space=space)
    interactive.run(60.0)
    interactive.session.settle(1.0)
    return interactive


def test_asked_before_anything_was_learned_the_robot_says_so_and_keeps_observing():
    interactive = _instructed_session("one")
    interactive.run(20.0)
    assert interactive.chart.outcome is None
    assert any("I have not learned anything yet" in line for line in interactive.ctx.log)
    assert interactive.summary()["configuration"][0] == "observing"
    assert not interactive.roles


@pytest.mark.slow
@pytest.mark.parametrize(("hands", "objects", "space"),
                         [("one", "blocks", "L2.top@L1.bottom"), ("both", "candle", "L1.bottom@L2.top")])
def test_a_learned_skill_in_either_space_of_the_mirror_pair_stacks_new_objects(hands, objects, space):
    interactive = _reproduce(hands, objects, space)
    top, bottom = OBJECTS[objects]
    assert interactive.chart.outcome == ("one_handed_done" if hands == "one" else "bimanual_done")
    assert interactive.roles == {"L1": top, "L2": bottom}
    assert check_stacking(interactive.session.world, top, bottom).success
    active = [entry["active"] for entry in interactive.recorder.entries]
    sequence = "one_handed" if hands == "one" else "bimanual"
    not_steps = {f"{sequence}_{part}" for part in ("steps", "done", "stopped")}
    steps = [state for a in active for state in a if state.startswith(f"{sequence}_") and state not in not_steps]
    assert steps[0] == f"{sequence}_reach" and f"{sequence}_skill" in steps and steps[-1] == f"{sequence}_return"


@pytest.mark.slow
def test_a_skill_between_the_centres_misses_the_holders_cup_which_is_not_above_its_centre():
    interactive = _reproduce("one", "candle", "L1.center@L2.center")
    measured = check_stacking(interactive.session.world, "candle", "holder")
    assert interactive.chart.outcome == "one_handed_done"
    assert not measured.success and measured.horizontal_error > 0.01


@pytest.mark.slow
def test_the_tutor_teaches_the_stacking_and_the_robot_stacks_objects_it_never_saw_in_a_demonstration():
    result = run_learned_stacking("one", 0, echo=None)
    verdicts = [d["verdict"] for d in result["demonstrations"]]
    assert result["success"], result["failure"]
    assert result["selected_space"] in STACKING_PAIR
    scores = result["pool_scores"]
    assert len(scores) == 18 and scores["L1.center@L2.center"] < scores[result["selected_space"]]
    assert verdicts.count("remembered") == 5
    assert any(d["moved"] == "orange" and d["verdict"] == "ignored" for d in result["demonstrations"]), "the bad one"
    assert len(result["metric_after_each"]) == 5
    assert result["requests"] and "only 1 demonstration" in result["requests"][0]["reason"]
    assert result["chart"][0]["active"][:2] == ["observing", "watching"]
    assert result["roles"] == {"L1": "cyan", "L2": "white"}
