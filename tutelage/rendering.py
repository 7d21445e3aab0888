"""MuJoCo, imported with a headless OpenGL back-end by default: `from tutelage.rendering import mujoco`.

MuJoCo picks its OpenGL back-end from the environment variable `MUJOCO_GL` once, when
`mujoco` is first imported (mujoco 4.1: `mujoco/rendering/classic/gl_context.py`).
Setting it later, just before a `mujoco.Renderer` is made, has no effect: without a
display the renderer then fails with "an OpenGL platform library has not been loaded".
So every tutelage module that imports MuJoCo imports it from here, and the default is
set here, before that first import, and nowhere else: `import tutelage` and the rooms
without MuJoCo (`learning`, `memory`, `kinematics`, ...) leave the environment alone.

On Linux the default is EGL (rendering without a display); elsewhere MuJoCo's own
default is kept (macOS has no EGL, and MuJoCo refuses `MUJOCO_GL=egl` there). A value
the user set is always kept.
"""

from __future__ import annotations

import os
import platform

HEADLESS_DEFAULT = {"Linux": "egl"}

if platform.system() in HEADLESS_DEFAULT:
    os.environ.setdefault("MUJOCO_GL", HEADLESS_DEFAULT[platform.system()])

import mujoco  # noqa: E402  (after the back-end is chosen)

__all__ = ["mujoco"]
