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

`RgbdRenderer` renders a camera's colour and depth images together, for the head camera.
"""

from __future__ import annotations

import os
import platform

HEADLESS_DEFAULT = {"Linux": "egl"}

if platform.system() in HEADLESS_DEFAULT:
    os.environ.setdefault("MUJOCO_GL", HEADLESS_DEFAULT[platform.system()])

import mujoco  # noqa: E402  (after the back-end is chosen)
import numpy as np  # noqa: E402

__all__ = ["RgbdRenderer", "mujoco"]


class RgbdRenderer:
    """Colour and metric depth of a model's camera from one render (`mujoco.Renderer` renders twice).

    MuJoCo's public rendering calls: an offscreen OpenGL context of its own, the scene of
    `mjv_updateScene`, one `mjr_render`, and one `mjr_readPixels` that reads both buffers.
    Shadows and reflections are off (they cost most of the software renderer's time and
    do not help perception). Depth is read as mujoco.Renderer reads it (reversed Z,
    `mjDEPTH_ZEROFAR`) and mapped to the distance along the camera axis the same way.

    Args:
        model: the model whose cameras it renders.
        width, height: the image size [pixels], at most the model's offscreen buffer.
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(f"a {width}x{height} image exceeds the model's offscreen buffer "
                             f"({model.vis.global_.offwidth}x{model.vis.global_.offheight}: <visual><global offwidth/offheight>)")
        self.model, self.width, self.height = model, width, height
        self._context: mujoco.MjrContext | None = None
        self._gl = mujoco.GLContext(width, height)
        self._gl.make_current()
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=10000)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._rect = mujoco.MjrRect(0, 0, width, height)
        far, near = (np.float32(model.vis.map.zfar * model.stat.extent), np.float32(model.vis.map.znear * model.stat.extent))
        # The perspective projection in reversed Z, undone: depth = d / (z + c).
        self._c = np.float32(-0.5) * (-(far + near) / (far - near)) - np.float32(0.5)
        self._d = np.float32(-0.5) * (-(np.float32(2) * far * near) / (far - near))

    def close(self) -> None:
        """Free the GPU resources, the context's own first, with that context current: freed while
        another renderer's context is current, they would take that renderer's buffers with them."""
        if self._context is not None:
            with self._gl.as_current():
                self._context.free()
            self._context = None
            self._gl.free()

    def __del__(self) -> None:
        self.close()

    def render(self, data: mujoco.MjData, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """Colour (height, width, 3) uint8 and depth (height, width) float32 [m] of `camera` at `data`."""
        self._camera.fixedcamid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if self._camera.fixedcamid < 0:
            raise KeyError(f"no camera {camera!r} in the model")
        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, data, self._option, None, self._camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._context)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        depth = np.empty((self.height, self.width), dtype=np.float32)
        mujoco.mjr_readPixels(rgb, depth, self._rect, self._context)
        metric = (self._d / (depth.astype(np.float64) + self._c)).astype(np.float32)
        return np.flipud(rgb).copy(), np.flipud(metric).copy()
