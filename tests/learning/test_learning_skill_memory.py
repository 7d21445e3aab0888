"""The movement-primitive memory: round trip, atomic saves, clear errors on bad files."""

import json

import numpy as np
import pytest

from tutelage.learning.skill_learning import learn_skill
from tutelage.learning.synthetic import pouring_demonstrations
from tutelage.memory import skill_memory
from tutelage.memory.skill_memory import SkillFileError, SkillMemory, load_skill, save_skill


@pytest.fixture(scope="module")
def skill():
    return learn_skill(pouring_demonstrations(4, np.random.default_rng(0)), name="pouring", include_angle=True)


def _assert_same(a, b):
    assert (a.name, a.task_space, a.time_steps, a.duration, a.demonstrations) == (
        b.name,
        b.task_space,
        b.time_steps,
        b.duration,
        b.demonstrations,
    )
    assert a.pool_scores == b.pool_scores and list(a.pool_scores) == list(b.pool_scores)
    for x, y in ((a.position, b.position), (a.orientation, b.orientation)):
        assert x.task_space == y.task_space
        for field in ("weights", "means", "covariances"):
            assert np.array_equal(getattr(x.gmm, field), getattr(y.gmm, field))
        assert np.array_equal(x.responsibility_sums, y.responsibility_sums)


def test_a_saved_skill_loads_back_exactly(skill, tmp_path):
    path = save_skill(skill, tmp_path / "pouring.skill.json")
    _assert_same(load_skill(path), skill)


def test_the_file_is_readable_json_with_format_version_and_roles(skill, tmp_path):
    document = json.loads(save_skill(skill, tmp_path / "s.json").read_text())
    assert (document["format"], document["version"]) == ("tutelage.skill", 1)
    assert document["task_space"] == skill.task_space
    assert set(document["roles"]) == {"L1", "L2"} and set(document["roles"].values()) == {"point", "frame"}
    assert len(document["position"]["covariances"]) == skill.position.gmm.n_components
    assert document["orientation"]["task_space"] in ("L1.angle@L2", "L2.angle@L1")


def test_a_failed_save_leaves_the_existing_file_untouched(skill, tmp_path, monkeypatch):
    path = save_skill(skill, tmp_path / "pouring.skill.json")
    before = path.read_bytes()

    def crash(*args):
        raise OSError("disk full")

    monkeypatch.setattr(skill_memory.os, "fsync", crash)
    with pytest.raises(OSError, match="disk full"):
        save_skill(skill, path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pouring.skill.json"]  # no temporary left behind


def _write(tmp_path, text):
    path = tmp_path / "bad.skill.json"
    path.write_text(text)
    return path


def _document(skill, **changes):
    document = skill_memory.skill_document(skill)
    document.update(changes)
    return json.dumps(document)


@pytest.mark.parametrize(
    "make_text, message",
    [
        (lambda s: _document(s)[:-40], "is not valid UTF-8 JSON"),
        (
            lambda s: json.dumps({"type": "FeatureCollection"}),
            "not a tutelage skill: expected format 'tutelage.skill', found None",
        ),
        (lambda s: "[1, 2, 3]", "not a tutelage skill"),
        (lambda s: _document(s, version=2), "unsupported version 2; this reader knows version 1"),
        (
            lambda s: _document(s, task_space="L1.center@L2.center"),
            "task_space 'L1.center@L2.center' disagrees with the position model",
        ),
        (lambda s: _document(s, time_steps="100"), "skill.time_steps must be int, got str"),
        (lambda s: _document(s, duration_s=float("nan")), "duration must be a positive number"),
        (
            lambda s: _document(s, position={**skill_memory.skill_document(s)["position"], "covariances": [[[0.0]]]}),
            "covariances must have shape",
        ),
        (lambda s: _document(s, position={"task_space": s.task_space}), "position lacks the field 'weights'"),
    ],
)
def test_bad_files_raise_an_error_naming_the_file(skill, tmp_path, make_text, message):
    path = _write(tmp_path, make_text(skill))
    with pytest.raises(SkillFileError, match=message) as caught:
        load_skill(path)
    assert str(path) in str(caught.value)


def test_binary_garbage_and_missing_files_name_the_file(tmp_path):
    garbage = tmp_path / "garbage.skill.json"
    garbage.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))  # a foreign binary file
    with pytest.raises(SkillFileError, match=f"{garbage}.*not valid UTF-8 JSON"):
        load_skill(garbage)
    with pytest.raises(SkillFileError, match=f"cannot read skill file {tmp_path / 'missing.skill.json'}"):
        load_skill(tmp_path / "missing.skill.json")


def test_the_memory_stores_skills_by_name(skill, tmp_path):
    memory = SkillMemory(tmp_path / "skills")
    assert memory.names() == []
    memory.store(skill)
    assert memory.names() == ["pouring"]
    _assert_same(memory.recall("pouring"), skill)
    with pytest.raises(ValueError, match="skill name must match"):
        memory.path("../escape")
