"""The interactive session: the chart, the primitives and the learned skill in the simulator.

The instructed sessions (the teaching scene with only the instruction played) come from
the fixtures of `tests/conftest.py`; the one-handed reproduction is run once for the suite and shared with
the viewer's tests (what it did, and its run record).
"""

import numpy as np
import pytest

from tutelage.architecture.interactive import DemonstrationRecord
from tutelage.architecture.learned_stacking import run_learned_stacking
from tutelage.scenarios.success import check_stacking
from tutelage.sequencing.movement_planning import PREDICTION_TOLERANCE
from tutelage.viewer.recorder import RunRecorder

STACKING_PAIR = {"L1.bottom@L2.top", "L2.top@L1.bottom"}


def _assert_stacked_by_the_sequence(reproduced, hands: str, top: str, bottom: str) -> None:
    """The sequence ran reach first, the skill, return last, and the simulator sees `top` on `bottom`
    (`reproduced`: what the session did, a `Reproduced` of tests/conftest.py)."""
    sequence = "one_handed" if hands == "one" else "bimanual"
    assert reproduced.outcome == f"{sequence}_done"
    assert reproduced.roles == {"L1": top, "L2": bottom}
    assert (reproduced.top, reproduced.bottom) == (top, bottom) and reproduced.stacked
    active = [entry["active"] for entry in reproduced.chart]
    not_steps = {f"{sequence}_{part}" for part in ("steps", "done", "stopped")}
    steps = [state for a in active for state in a if state.startswith(f"{sequence}_") and state not in not_steps]
    assert steps[0] == f"{sequence}_reach" and f"{sequence}_skill" in steps and steps[-1] == f"{sequence}_return"


def test_asked_before_anything_was_learned_the_robot_says_so_and_keeps_observing(instructed):
    interactive = instructed("one")
    interactive.run(20.0)
    assert interactive.chart.outcome is None
    assert any("I have not learned anything yet" in line for line in interactive.ctx.log)
    assert interactive.summary()["configuration"][0] == "observing"
    assert not interactive.roles


def test_a_confirmed_segment_that_is_no_demonstration_at_learning_time_is_said_not_raised(instructed):
    """Learning re-reads the window on to where the object rests; what it finds there is a verdict, not a crash."""
    interactive = instructed("one")
    try:
        interactive.run(0.5)
        record = DemonstrationRecord(0.1, 0.4, "right_hand", "cyan", {})
        interactive._pending = (record, "demonstration 1")
        interactive.learn()
    finally:
        interactive.close()
    assert record.verdict.startswith("not a demonstration: demonstration 1: cyan was moved, but the linked objects are")
    assert any("I cannot learn from that after all" in line for line in interactive.ctx.log)
    assert interactive.learner.skill is None and interactive.reports == []


@pytest.mark.slow
def test_a_skill_in_the_mirror_space_stacks_new_objects_one_handed(reproduced_one_handed):
    reproduced, _ = reproduced_one_handed
    _assert_stacked_by_the_sequence(reproduced, "one", "cyan", "magenta")


@pytest.mark.slow
def test_a_skill_in_the_other_space_of_the_pair_puts_the_candle_in_its_holder_bimanually(instructed, reproduced,
                                                                                         reproduced_facts):
    interactive = reproduced(instructed("both", "candle"), "L1.bottom@L2.top")
    _assert_stacked_by_the_sequence(reproduced_facts(interactive, "candle", "holder"), "both", "candle", "holder")


@pytest.mark.slow
def test_a_skill_between_the_centres_misses_the_holders_cup_which_is_not_above_its_centre(instructed, reproduced):
    interactive = reproduced(instructed("one", "candle"), "L1.center@L2.center")
    measured = check_stacking(interactive.session.world, "candle", "holder")
    assert interactive.chart.outcome == "one_handed_done"
    assert not measured.success and measured.horizontal_error > 0.01


@pytest.mark.slow
def test_the_movement_optimised_while_the_robot_reaches_and_lifts_stacks_bimanually(instructed, reproduced,
                                                                                   reproduced_facts):
    """Planned ahead in the worker from the state predicted after the lift, then executed (or optimised again)."""
    interactive = instructed("both", optimise=True)
    recorder = RunRecorder("stacking", {"hands": "both", "movement": "optimised"})
    interactive.session.observers.append(recorder)
    reproduced(interactive, "L1.bottom@L2.top")
    _assert_stacked_by_the_sequence(reproduced_facts(interactive, "cyan", "magenta"), "both", "cyan", "magenta")
    (movement,) = recorder.record.header["movements"]
    optimised = interactive.movement.optimised
    np.testing.assert_allclose(movement["optimised"]["attractors"], optimised.attractors[:, :3], atol=1e-5)
    assert movement["optimised"]["knots"] == pytest.approx(optimised.knots, abs=1e-4), "the viewer's attractor sequence"
    summary = interactive.summary()
    planning = summary["planning"]
    assert summary["optimised"] and planning["plan_s"] > 0.0
    assert planning["reoptimised"] == (planning["predicted_start_off_m"] > PREDICTION_TOLERANCE)
    assert planning["paused_control_periods"] >= 0
    assert any("optimised 8 attractors" in line or "planned ahead" in line for line in interactive.ctx.log)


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
    assert result["roles"] == {"L1": "cyan", "L2": "magenta"}
