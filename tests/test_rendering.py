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


def test_one_rgbd_render_gives_the_colour_and_depth_of_mujocos_two_renders():
    """`RgbdRenderer` reads both buffers of one render; `mujoco.Renderer` renders once per buffer."""
    import numpy as np

    from tutelage.description.robot import builtin_humanoid
    from tutelage.rendering import RgbdRenderer, mujoco
    from tutelage.scenarios.scene import stacking_scene
    from tutelage.scenarios.world import World

    world = World(builtin_humanoid(), stacking_scene(0))
    for _ in range(10):
        world.step()
    camera = builtin_humanoid().head.camera
    rgb, depth = RgbdRenderer(world.model, 320, 240).render(world.data, camera)
    reference = mujoco.Renderer(world.model, 240, 320)
    reference.update_scene(world.data, camera=camera)
    for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
        reference.scene.flags[flag] = 0
    np.testing.assert_array_equal(rgb, reference.render())
    reference.enable_depth_rendering()
    reference.update_scene(world.data, camera=camera)
    np.testing.assert_array_equal(depth, reference.render())
    assert rgb.shape == (240, 320, 3) and rgb.dtype == np.uint8 and depth.dtype == np.float32
    assert 0.3 < float(np.median(depth)) < 3.0, "metres along the camera axis"


def test_a_renderer_freed_while_another_renders_leaves_the_other_intact():
    """Each renderer has its own GL context; freeing one must not free the other's buffers."""
    import gc

    import numpy as np

    from tutelage.description.robot import builtin_humanoid
    from tutelage.rendering import RgbdRenderer
    from tutelage.scenarios.scene import stacking_scene
    from tutelage.scenarios.world import World

    world = World(builtin_humanoid(), stacking_scene(0))
    camera = builtin_humanoid().head.camera
    passing = RgbdRenderer(world.model, 320, 240)
    kept = RgbdRenderer(world.model, 320, 240)
    passing.render(world.data, camera)
    before = kept.render(world.data, camera)  # its context is current as the other goes
    del passing
    gc.collect()
    after = kept.render(world.data, camera)
    np.testing.assert_array_equal(before[0], after[0])
    np.testing.assert_array_equal(before[1], after[1])
    assert before[0].any(), "an image, not a blank buffer"
