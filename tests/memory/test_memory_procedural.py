"""Procedural memory: the shipped stacking sequences, clear errors on bad files, slotting a skill."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from tutelage.learning.gmm import GaussianMixture
from tutelage.learning.skill import LearnedSkill, SpaceModel
from tutelage.memory.procedural import (
    ProceduralMemory,
    SequenceFileError,
    SkillDoesNotFit,
    SkillSlot,
    load_sequences,
    shipped_sequence_file,
)

SHIPPED = shipped_sequence_file("stacking")


def _model(space: str, dimension: int) -> SpaceModel:
    gmm = GaussianMixture(np.ones(1), np.zeros((1, 1 + dimension)), np.eye(1 + dimension)[None])
    return SpaceModel(space, gmm, np.ones(1))


def _skill(space: str = "L1.bottom@L2.top", angle: str | None = None) -> LearnedSkill:
    orientation = _model(angle, 1) if angle else None
    return LearnedSkill("stacking", _model(space, 3), 10, 2.0, ("d1",), {space: 1.0}, orientation)


@pytest.fixture(scope="module")
def memory() -> ProceduralMemory:
    return ProceduralMemory.shipped("stacking")


def _write(tmp_path: Path, replace_from: str, replace_to: str) -> Path:
    """The shipped file with the first `replace_from` after its header comment replaced."""
    text = SHIPPED.read_text()
    body = text.index("format = ")
    assert replace_from in text[body:]
    path = tmp_path / "stacking.toml"
    path.write_text(text[:body] + text[body:].replace(replace_from, replace_to, 1))
    return path


def test_the_shipped_file_holds_one_handed_and_bimanual(memory):
    assert list(memory.sequences) == ["one_handed", "bimanual"]


def test_the_one_handed_steps_are_reach_grasp_lift_skill_release_return(memory):
    kinds = [step.kind for step in memory["one_handed"].steps]
    assert kinds == ["reach", "grasp", "lift", "skill", "release", "return"]


def test_the_bimanual_sequence_holds_L2_in_the_right_hand_upright(memory):
    slot = memory["bimanual"].slot
    assert slot.attached == {"L1": "left", "L2": "right"} and slot.constraints == ("L2_upright",)


def test_the_one_handed_slot_leaves_L2_fixed_to_the_world(memory):
    assert memory["one_handed"].slot.attached == {"L1": "left"}


def test_a_step_needs_sensed_only_the_objects_no_hand_holds_while_it_acts(memory):
    """A reach or grasp needs its object; the skill the related object no hand holds; lift, release, return none."""
    one, both = memory.sequences["one_handed"], memory.sequences["bimanual"]
    assert [step.sensed for step in one.steps] == [("L1",), ("L1",), (), ("L2",), (), ()]
    assert both.steps[0].sensed == ("L1", "L2") and both.steps[3].sensed == ()


def test_a_dropped_object_is_taken_again_by_its_own_hand_and_lifted_as_before(memory):
    regrasp = memory.sequences["bimanual"].regrasp("L2")
    assert [(step.name, step.kind, dict(step.hands), dict(step.heights), step.gaze) for step in regrasp] == [
        ("regrasp_L2_reach", "reach", {"right": "L2"}, {}, "L2"),
        ("regrasp_L2_grasp", "grasp", {"right": "L2"}, {}, "L2"),
        ("regrasp_L2_lift", "lift", {}, {"L2": 0.06}, "L2"),
    ]
    assert [step.name for step in memory.sequences["one_handed"].regrasp("L1")] == [
        "regrasp_L1_reach", "regrasp_L1_grasp", "regrasp_L1_lift"]


def test_the_instructions_are_the_left_hand_and_both_hands(memory):
    assert {s.name: s.instruction for s in memory.sequences.values()} == {
        "one_handed": "left_hand_raised",
        "bimanual": "both_hands_raised",
    }


def test_a_skill_and_its_mirror_space_both_fit_both_sequences(memory):
    for space in ("L1.bottom@L2.top", "L2.top@L1.bottom"):
        for name in ("one_handed", "bimanual"):
            assert memory.fill(name, _skill(space)).sequence.name == name


def test_a_skill_without_orientation_does_not_fit_a_slot_that_needs_one(memory):
    sequence = memory["one_handed"]
    steps = tuple(replace(s, slot=replace(s.slot, needs_orientation=True)) if s.slot else s for s in sequence.steps)
    with pytest.raises(SkillDoesNotFit, match="'stacking'.*one_handed.*orientation"):
        replace(sequence, steps=steps).check_fits(_skill())


def test_a_skill_with_orientation_fits_a_slot_that_needs_one(memory):
    sequence = memory["one_handed"]
    steps = tuple(replace(s, slot=replace(s.slot, needs_orientation=True)) if s.slot else s for s in sequence.steps)
    replace(sequence, steps=steps).check_fits(_skill(angle="L1.angle@L2"))


def test_a_slot_relating_other_linked_objects_names_the_skill_and_sequence(memory):
    sequence = memory["one_handed"]
    other = SkillSlot(("L1", "L3"), {"L1": "left"}, (), False, True)
    steps = tuple(replace(s, slot=other) if s.slot else s for s in sequence.steps)
    with pytest.raises(SkillDoesNotFit, match=r"skill 'stacking' \(task space L1.bottom@L2.top\).*one_handed.*L1 and L3"):
        replace(sequence, steps=steps).check_fits(_skill())


def test_an_unknown_sequence_lists_the_known_ones(memory):
    with pytest.raises(KeyError, match="pouring.*one_handed, bimanual"):
        memory["pouring"]


def test_an_unknown_shipped_task_names_the_file(memory):
    with pytest.raises(SequenceFileError, match="juggling.toml.*shipped: pouring, stacking"):
        shipped_sequence_file("juggling")


def test_the_shipped_pouring_needs_a_skill_with_an_angle_model():
    """Pouring (Sect. 6.2): the bottle L1 in the left hand, its skill slot asks for the angle space too."""
    pouring = ProceduralMemory.shipped("pouring")
    assert list(pouring.sequences) == ["pouring"]
    assert pouring.fill("pouring", _skill("L1.top@L2.top", angle="L1.angle@L2")).skill.orientation is not None
    with pytest.raises(SkillDoesNotFit, match="'stacking'.*pouring.*orientation"):
        pouring.fill("pouring", _skill("L1.top@L2.top"))


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('heights = { L1 = 0.12 }', 'heights = { L1 = -0.1 }', r"one_handed.steps\[2\].heights.L1: .*between 0 and 1 m"),
        ('hands = { left = "L1" }', 'hands = { lefty = "L1" }', r"one_handed.steps\[0\].hands.lefty: expected a key"),
        ('hands = { left = "L1" }', 'hands = { left = "red" }', r"one_handed.steps\[0\].hands.left: expected one of L1, L2"),
        ('kind = "lift"', 'kind = "jump"', r"one_handed.steps\[2\].kind: expected one of reach"),
        ('kind = "lift"', 'kind = "lift"\nsides = ["left"]', r"one_handed.steps\[2\].sides: unknown field"),
        ('name = "grasp"', 'name = "reach"', r"one_handed.steps\[1\].name: 'reach' is used by an earlier step"),
        ('kind = "skill"', 'kind = "reach"', r"one_handed.steps\[3\]"),
        ('gaze = "L1"', 'gaze = "ceiling"', r"one_handed.steps\[0\].gaze: expected one of L1, L2, tutor"),
        ('constraints = ["L2_upright"]', 'constraints = ["L3_upright"]', r"bimanual.steps\[3\].constraints\[0\]"),
        ('attached = { L1 = "left", L2 = "right" }', 'attached = { L1 = "left", L2 = "left" }',
         r"bimanual.steps\[3\].attached: one hand cannot hold two objects"),
        ('instruction = "both_hands_raised"', 'instruction = "left_hand_raised"',
         r"sequences.bimanual.instruction: 'left_hand_raised' asks for sequence 'one_handed' already"),
        ('version = 1', 'version = 2', r": version: expected 1, got 2"),
        ('needs_orientation = false', 'needs_orientation = 0', r"needs_orientation: expected true or false"),
        ('touch = true', 'touch = "yes"', r"one_handed.steps\[3\].touch: expected true or false"),
        ('touch = true\n', '', r"one_handed.steps\[3\].touch: missing; expected true or false"),
    ],
)
def test_a_bad_field_is_named_with_the_file(tmp_path, old, new, message):
    path = _write(tmp_path, old, new)
    with pytest.raises(SequenceFileError, match=message) as error:
        load_sequences(path)
    assert str(error.value).startswith(str(path))


def test_a_sequence_without_a_skill_slot_is_refused(tmp_path):
    text = SHIPPED.read_text()
    start = text.index('[[sequences.one_handed.steps]]\nname = "skill"')
    end = text.index("[[sequences.one_handed.steps]]", start + 1)
    path = tmp_path / "noslot.toml"
    path.write_text(text[:start] + text[end:])
    with pytest.raises(SequenceFileError, match="sequences.one_handed.steps: expected exactly one step of kind 'skill'"):
        load_sequences(path)


def test_a_file_that_is_not_toml_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[sequences\n")
    with pytest.raises(SequenceFileError, match=r"broken.toml: not valid TOML"):
        load_sequences(path)
