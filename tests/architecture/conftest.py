"""Fixtures shared by the architecture tests."""

from pathlib import Path

import pytest

TINY_SCRIPT = """\
[scene]
builtin = "attention"

[[steps]]
do = "wait"
seconds = 0.3
"""


@pytest.fixture
def tiny_script(tmp_path: Path) -> Path:
    """A tutor script of 0.3 s: the attention scene, the tutor waiting (a run of a few seconds)."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_SCRIPT)
    return path
