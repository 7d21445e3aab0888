"""Test-wide set-up: MuJoCo's headless back-end chosen before any test module imports MuJoCo.

Test modules that `import mujoco` directly would otherwise be the first to import it,
before `tutelage.rendering` could set `MUJOCO_GL`.
"""

import tutelage.rendering  # noqa: F401
