"""The learning example of the README runs and prints what the README says it prints."""

import contextlib
import io
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[2] / "README.md"


def test_the_documented_example_prints_the_documented_output(tmp_path, monkeypatch):
    section = PAGE.read_text().split("## Learning from demonstrations", 1)[1]
    code, output = re.findall(r"```(?:python)?\n(.*?)```", section, flags=re.S)[:2]
    monkeypatch.chdir(tmp_path)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, str(PAGE), "exec"), {})
    assert _numbers_apart(printed.getvalue(), output) < 0.01, (printed.getvalue(), output)
    assert (tmp_path / "skills" / "stacking.skill.json").is_file()


def _numbers_apart(printed: str, documented: str) -> float:
    """Largest relative difference of the numbers in two texts that are otherwise the same."""
    number = r"-?\d+\.?\d*(?:e-?\d+)?"
    assert re.sub(number, "#", printed) == re.sub(number, "#", documented)
    pairs = zip(map(float, re.findall(number, printed)), map(float, re.findall(number, documented)), strict=True)
    return max((abs(a - b) / max(abs(b), 1e-3) for a, b in pairs), default=0.0)
