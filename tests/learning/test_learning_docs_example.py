"""The learning example of the README runs, and what it prints has the documented form and properties.

The numbers themselves belong to one seed (and one machine's floating point): the test
checks what the README claims of them, for the printed output and for the documented
one alike. That the properties hold for other seeds is tested in
test_learning_skill_learning.py.
"""

import ast
import contextlib
import io
import re
from pathlib import Path

import numpy as np

from tutelage.learning.task_space_pool import TaskSpace

PAGE = Path(__file__).resolve().parents[2] / "README.md"
BOTTOM_ON_TOP = {"L1.bottom@L2.top", "L2.top@L1.bottom"}
NUMBER = r"-?\d+\.?\d*(?:e-?\d+)?"


def test_the_documented_example_prints_what_the_readme_says_of_it(tmp_path, monkeypatch):
    section = PAGE.read_text().split("## Learning from demonstrations", 1)[1]
    code, documented = re.findall(r"```(?:python)?\n(.*?)```", section, flags=re.S)[:2]
    monkeypatch.chdir(tmp_path)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, str(PAGE), "exec"), {})
    assert _form(printed.getvalue()) == _form(documented), (printed.getvalue(), documented)
    for text in (printed.getvalue(), documented):
        _check_properties(text)
    assert (tmp_path / "skills" / "stacking.skill.json").is_file()


def _form(text: str) -> str:
    """The text with its numbers, task spaces and roles masked: which of them comes out changes with the seed."""
    masked = re.sub(r"L\d\.\w+@L\d\.\w+", "SPACE", text)
    masked = re.sub(r"\{[^}]*\}", "{ROLES}", masked)
    return re.sub(NUMBER, "#", masked)


def _check_properties(text: str) -> None:
    """What the README says of its output: the mirror pair leads the pool, the centres far behind, the end on top."""
    learned, *pool, centres, reproduction = text.strip().splitlines()
    space, roles, components = re.fullmatch(r"(\S+) (\{.*\}) (\d+)", learned).groups()
    assert space in BOTTOM_ON_TOP, learned
    parsed = TaskSpace.parse(space)
    assert ast.literal_eval(roles) == {parsed.point_object: "point", parsed.frame_object: "frame"}, learned
    assert 1 <= int(components) <= 8, learned
    rows = [(name, float(score)) for name, score in (line.split() for line in pool)]
    assert len(rows) == 3 and rows[0][0] == space, pool
    assert {name for name, _ in rows[:2]} == BOTTOM_ON_TOP, "the best and its mirror lead (Fig. 11)"
    assert [score for _, score in rows] == sorted((score for _, score in rows), reverse=True), pool
    name, score = centres.split()
    assert name == "L1.center@L2.center" and float(score) < 0.5 * rows[0][1], "the centres far behind"
    shape, end = re.fullmatch(r"(\(.*\)) \[(.*)\]", reproduction).groups()
    assert ast.literal_eval(shape) == (100, 3), reproduction
    assert np.linalg.norm([float(c) for c in end.split()]) < 0.01, "the skill ends with L2's top on L1's bottom"
