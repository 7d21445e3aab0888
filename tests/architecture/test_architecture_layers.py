"""The arrows of the architecture point one way, and the mind never imports the simulator.

Bottom up: `kinematics` and `description` (everyone may use them); the mind's rooms
`memory`, `learning`, `control`, `perception`, `sequencing`; the world (`scenarios`);
the loop that wires them (`architecture`); the `viewer` on top; `tutelage.cli` joins
the last two into one command line.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "tutelage"

ROOMS = ("kinematics", "description", "memory", "learning", "control", "perception", "sequencing", "scenarios",
         "architecture", "viewer")


def _rooms(*names: str) -> set[str]:
    return {f"tutelage.{name}" for name in names}


# room -> rooms (and third-party modules) it must not import
FORBIDDEN = {
    "kinematics": _rooms(*(r for r in ROOMS if r not in ("kinematics", "description"))) | {"mujoco"},
    "description": _rooms(*(r for r in ROOMS if r != "description")) | {"mujoco"},
    "learning": _rooms("architecture", "viewer", "perception", "sequencing", "control", "scenarios") | {"mujoco"},
    "memory": _rooms("architecture", "viewer", "perception", "sequencing", "control", "scenarios") | {"mujoco"},
    "control": _rooms("architecture", "viewer", "perception", "sequencing", "scenarios") | {"mujoco"},
    "sequencing": _rooms("architecture", "viewer", "perception", "scenarios") | {"mujoco"},
    "scenarios": _rooms("architecture", "viewer", "perception", "memory", "learning", "sequencing", "control"),
    "perception": _rooms("architecture", "viewer", "sequencing", "control", "learning"),
    "architecture": _rooms("viewer", "cli"),
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_every_room_is_known():
    found = {path.name for path in PACKAGE.iterdir() if path.is_dir() and (path / "__init__.py").exists()}
    assert found == set(ROOMS)


@pytest.mark.parametrize("room", sorted(FORBIDDEN))
def test_room_imports_only_downstream(room: str):
    paths = sorted((PACKAGE / room).rglob("*.py"))
    assert paths
    for path in paths:
        for name in _imports(path):
            for forbidden in FORBIDDEN[room]:
                assert not (name == forbidden or name.startswith(forbidden + ".")), (
                    f"{path.relative_to(PACKAGE.parent)} imports {name}"
                )


def test_the_rule_catches_an_upward_import(tmp_path: Path):
    module = tmp_path / "upward.py"
    module.write_text("from tutelage.viewer.app import Viewer\n")
    assert "tutelage.viewer.app" in _imports(module)
