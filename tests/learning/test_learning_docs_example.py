"""The example of docs/learning-api.md runs and prints what the page says it prints."""

import contextlib
import io
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[2] / "docs" / "learning-api.md"


def test_the_documented_example_prints_the_documented_output(tmp_path, monkeypatch):
    code, output = re.findall(r"```(?:python)?\n(.*?)```", PAGE.read_text(), flags=re.S)[:2]
    monkeypatch.chdir(tmp_path)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, str(PAGE), "exec"), {})
    assert printed.getvalue() == output
    assert (tmp_path / "skills" / "stacking.skill.json").is_file()
