"""The scripted primitives of procedural memory's steps: reach, grasp, lift, release, place, return.

A step names roles (L1, L2) and hand sides; with the roles bound to objects this builds
the primitive that does it, with several hands side by side. The session runs them;
the planner (`tutelage.sequencing.movement_planning`) runs the steps before a skill on
a kinematic robot, to predict where the skill will start.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from tutelage.kinematics.tree import WORLD
from tutelage.memory.procedural import Step
from tutelage.sequencing.primitive import Parallel, Primitive
from tutelage.sequencing.scripted import Grasp, Lift, ReachPreGrasp, Release, ReturnToRest, place_on_table

SCRIPTED = ("reach", "grasp", "lift", "release", "place", "return")
"""The step kinds with a scripted primitive (the others: "skill", the slot)."""


def scripted_primitive(step: Step, roles: Mapping[str, str], homes: Mapping[str, np.ndarray],
                       table_height: float) -> Primitive:
    """The primitive of a scripted step.

    Args:
        step: the step (its kind one of `SCRIPTED`).
        roles: linked object -> the object bound to it.
        homes: object -> where it stood when the sequence began, world position (3,).
        table_height: [m] the table top, where "place" sets objects down.
    """
    if step.kind == "reach":
        return together(step.name, [ReachPreGrasp(side, roles[role]) for side, role in step.hands.items()])
    if step.kind == "grasp":
        return together(step.name, [Grasp(side, roles[role]) for side, role in step.hands.items()])
    if step.kind == "lift":
        return together(step.name, [Lift(roles[role], height) for role, height in step.heights.items()])
    if step.kind == "release":
        return together(step.name, [Release(side, onto=roles.get(what, WORLD) if what != "world" else WORLD)
                                    for side, what in step.hands.items()])
    if step.kind == "place":
        return together(step.name, [place_on_table(roles[role], tuple(homes[roles[role]][:2]), table_height)
                                    for role in step.objects])
    if step.kind == "return":
        return ReturnToRest(tuple(step.sides))
    raise ValueError(f"procedural memory step {step.name!r} has unknown kind {step.kind!r}")


def together(name: str, primitives: Sequence[Primitive]) -> Primitive:
    """One primitive, or several side by side."""
    return primitives[0] if len(primitives) == 1 else Parallel(name, list(primitives))
