"""The arrows of the architecture point one way, and the mind never imports the simulator."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "tutelage"

# room -> rooms (and third-party modules) it must not import
FORBIDDEN = {
    "description": {"tutelage.architecture", "tutelage.perception", "tutelage.memory", "tutelage.learning",
                    "tutelage.sequencing", "tutelage.control", "tutelage.scenarios", "mujoco"},
    "learning": {"tutelage.architecture", "tutelage.perception", "tutelage.sequencing", "tutelage.control",
                 "tutelage.scenarios", "mujoco"},
    "memory": {"tutelage.architecture", "tutelage.perception", "tutelage.sequencing", "tutelage.control",
               "tutelage.scenarios", "mujoco"},
    "control": {"tutelage.architecture", "tutelage.perception", "tutelage.sequencing", "tutelage.scenarios",
                "mujoco"},
    "sequencing": {"tutelage.architecture", "tutelage.perception", "tutelage.scenarios", "mujoco"},
    "scenarios": {"tutelage.architecture", "tutelage.perception", "tutelage.memory", "tutelage.learning",
                  "tutelage.sequencing", "tutelage.control"},
    "perception": {"tutelage.architecture", "tutelage.sequencing", "tutelage.control", "tutelage.learning"},
}


# The tutor's body in the world, and the robot's model of the tutor in perception, are
# fitted with the same kinematics library as the robot's controller (tree, task
# descriptors, null-space IK); that shares code, not the robot's mind.
KINEMATICS_LIBRARY = {"tutelage.memory.kinematic_tree", "tutelage.control.tasks", "tutelage.control.ik"}
ALLOWED = {"scenarios": KINEMATICS_LIBRARY, "perception": KINEMATICS_LIBRARY}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


@pytest.mark.parametrize("room", sorted(FORBIDDEN))
def test_room_imports_only_downstream(room: str):
    for path in sorted((PACKAGE / room).rglob("*.py")):
        for name in _imports(path) - ALLOWED.get(room, set()):
            for forbidden in FORBIDDEN[room]:
                assert not (name == forbidden or name.startswith(forbidden + ".")), (
                    f"{path.relative_to(PACKAGE.parent)} imports {name}"
                )
