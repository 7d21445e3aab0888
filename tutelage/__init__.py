"""tutelage: interactive imitation learning of object movement skills.

A simulated humanoid learns object movement skills from a scripted human tutor and
reproduces them on new objects, one-handed or bimanually (after Muehlig, Gienger &
Steil 2012, "Interactive imitation learning of object movement skills").

Importing the package changes nothing in the environment: MuJoCo's OpenGL back-end
is chosen in `tutelage.rendering`, the one place tutelage imports MuJoCo from.
"""

__version__ = "0.1.0"
