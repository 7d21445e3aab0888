"""MUJOCO_GL is chosen where MuJoCo is imported for rendering, not on importing tutelage."""

import os
import platform
import subprocess
import sys

import pytest


def _run(code: str) -> str:
    """Run `code` in a fresh interpreter whose environment has no MUJOCO_GL; its stdout."""
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_importing_the_learning_room_leaves_mujoco_gl_unset():
    out = _run("import os, sys, tutelage.learning; print(os.environ.get('MUJOCO_GL'), 'mujoco' in sys.modules)")
    assert out == "None False"


@pytest.mark.skipif(platform.system() != "Linux", reason="EGL is the headless default on Linux only")
def test_importing_mujoco_through_tutelage_picks_egl_before_mujoco_loads():
    out = _run("import os; from tutelage.rendering import mujoco; print(os.environ['MUJOCO_GL'], mujoco.GLContext.__module__)")
    assert out == "egl mujoco.egl"


def test_a_back_end_the_user_chose_is_kept():
    out = _run("import os; os.environ['MUJOCO_GL'] = 'osmesa'; import tutelage.rendering; print(os.environ['MUJOCO_GL'])")
    assert out == "osmesa"
