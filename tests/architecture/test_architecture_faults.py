"""Faults survived: the world injects them, the robot meets them through its senses and the chart.

The host's side alone (touch against the body schema, the confidence of eq. 1 and the
tutor's hands against the linked objects) in a session that has only just started; then
one reproduction per fault, end to end, from the instructed session of `tests/conftest.py`
with a skill learned from synthetic stackings (not the whole lesson).
"""

import pytest

from tutelage.architecture.learned_stacking import fault_record
from tutelage.scenarios.success import check_stacking
from tutelage.sequencing.events import ObjectDropped, ObjectLost, ObjectSure, ObjectUnsure

ROLES = {"L1": "cyan", "L2": "magenta"}


def _bound(instructed):
    """An instructed session run 0.3 s (every object seen), its roles bound as a sequence binds them."""
    interactive = instructed("one")
    interactive.run(0.3)
    interactive.roles = dict(ROLES)
    interactive._perceived()
    return interactive


def test_an_object_the_body_schema_holds_that_touch_does_not_feel_has_dropped(instructed):
    interactive = _bound(instructed)
    try:
        interactive.session.pom.attach("cyan", to="left")  # the world's hand holds nothing
        events = interactive._perceived()
    finally:
        interactive.close()
    assert [e for e in events if isinstance(e, ObjectDropped)] == [ObjectDropped(events[0].time, "cyan", "left", "L1")]
    assert interactive.session.pom.holder("cyan") is None
    assert interactive.incidents[-1]["event"] == "dropped"


def test_in_a_blackout_the_linked_objects_turn_unsure_and_sure_again_when_seen(instructed):
    interactive = _bound(instructed)
    try:
        world = interactive.session.world
        world.sensors_dark_until = world.time + 1.0
        seen = []
        while world.time < world.sensors_dark_until + 0.1:
            interactive.session.tick()
            seen += [e for e in interactive._perceived() if isinstance(e, (ObjectUnsure, ObjectSure))]
    finally:
        interactive.close()
    kinds = [(type(e).__name__, e.role) for e in seen]
    assert kinds == [("ObjectUnsure", "L1"), ("ObjectUnsure", "L2"), ("ObjectSure", "L1"), ("ObjectSure", "L2")]
    assert "no sensor has reported it for 0.2" in seen[0].why
    assert seen[0].time - (world.sensors_dark_until - 1.0) == pytest.approx(0.25, abs=0.03)


def test_a_linked_object_a_sensor_sees_covered_stays_sure(instructed):
    """Reaching over L2, the robot's arm or what it carries hides it from the camera: no cause to hold."""
    interactive = _bound(instructed)
    try:
        world, pom = interactive.session.world, interactive.session.pom
        world.sensors_dark_until = world.time + 1.0
        seen = []
        while world.time < world.sensors_dark_until:
            interactive.session.tick()
            pom.covered("magenta", world.time)  # as the head camera reports it, seeing something in front
            seen += [e for e in interactive._perceived() if isinstance(e, (ObjectUnsure, ObjectSure))]
    finally:
        interactive.close()
    assert [(type(e).__name__, e.role) for e in seen] == [("ObjectUnsure", "L1")]


def test_reproducing_only_the_sequences_roles_can_be_lost(instructed):
    """The attention may bind L2 to an object the robot has not looked at for long: not the one it stacks on."""
    interactive = _bound(instructed)
    try:
        pom = interactive.session.pom
        other = next(name for name in pom.objects if name not in ROLES.values())
        pom.objects[other].last_update = pom.time - 60.0  # confidence near 0
        pom.linked["L2"] = other
        quiet = interactive._perceived()
        pom.objects["magenta"].last_update = pom.time - 60.0
        lost = interactive._perceived()
    finally:
        interactive.close()
    assert not [e for e in quiet if isinstance(e, ObjectLost)]
    assert [(e.name, e.role) for e in lost if isinstance(e, ObjectLost)] == [("magenta", "L2")]


def test_a_tutors_hand_at_a_linked_object_makes_it_unsure(instructed):
    interactive = _bound(instructed)
    try:
        pom = interactive.session.pom
        pom.tutor.parts["left_hand"] = pom.pose("magenta.top")[:3, 3] + [0.0, 0.0, 0.03]
        events = interactive._perceived()
    finally:
        interactive.close()
    unsure = [e for e in events if isinstance(e, ObjectUnsure)]
    assert [(e.role, e.why) for e in unsure] == [("L2", "the tutor's left hand is at it")]


def _survived(instructed, reproduced, fault: str, seed: int, noticed: str) -> dict:
    interactive = reproduced(instructed("one", seed=seed, fault=fault), "L1.bottom@L2.top")
    record = fault_record(interactive.session.fault, interactive.incidents, True)
    assert interactive.chart.outcome == "one_handed_done"
    assert check_stacking(interactive.session.world, "cyan", "magenta").success
    assert record["injected_at"] is not None and record["noticed_at"] >= record["injected_at"]
    assert record["noticed"][0].startswith(noticed)
    return {"record": record, "states": {s for e in interactive.recorder.entries for s in e["active"]},
            "log": interactive.ctx.log}


@pytest.mark.slow
def test_the_robot_takes_a_slipped_object_again_where_it_lies_and_stacks_it(instructed, reproduced):
    run = _survived(instructed, reproduced, "slip", 4, "dropped cyan (L1)")
    assert {f"one_handed_regrasp_L1_{step}" for step in ("settle", "reach", "grasp", "lift")} <= run["states"]
    assert run["record"]["lies_at"][2] < 0.73, "it fell to the table"


@pytest.mark.slow
def test_the_robot_holds_while_the_tutor_moves_L2_then_stacks_on_it_where_it_now_stands(instructed, reproduced):
    run = _survived(instructed, reproduced, "move", 0, "unsure magenta (L2): the tutor's left hand is at it")
    assert "one_handed_unsure" in run["states"]
    assert run["record"]["moved_m"] > 0.04


@pytest.mark.slow
def test_in_a_blackout_the_robot_holds_still_until_it_sees_again(instructed, reproduced):
    run = _survived(instructed, reproduced, "blackout", 0, "unsure magenta (L2): no sensor has reported it")
    assert "one_handed_unsure" in run["states"]
    sure = next(i for i, line in enumerate(run["log"]) if "I am sure of magenta (L2) again" in line)
    assert float(run["log"][sure][1:7]) >= run["record"]["until"]
