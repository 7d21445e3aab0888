"""tutelage: interactive imitation learning of object movement skills.

A simulated humanoid learns object movement skills from a scripted human tutor and
reproduces them on new objects, one-handed or bimanually (after Muehlig, Gienger &
Steil 2012, "Interactive imitation learning of object movement skills").
"""

import os

# Headless rendering: MuJoCo picks its OpenGL back-end when it is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
