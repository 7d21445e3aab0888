"""Scripted sequences built from the scripted primitives: stacking one-handed or bimanually.

These are the pre-programmed movement chains of the paper's stacking experiment
(Sect. 6.1, Fig. 8a/8b). `top` is put on `bottom`: with one hand, the left hand carries
`top` while `bottom` stays on the table; with both hands, the left hand holds `top`
and the right hand holds `bottom` upright, the two arms move together, then both
objects are set down.
"""

from __future__ import annotations

import numpy as np

from tutelage.kinematics.tree import WORLD
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.sequencing.primitive import Parallel, Primitive, Sequence
from tutelage.sequencing.scripted import (
    CarryTo,
    Grasp,
    Lift,
    LookAt,
    MoveFeature,
    ReachPreGrasp,
    Release,
    ReturnToRest,
    place_on_table,
)

APPROACH = [np.array([0.0, 0.0, 0.05]), np.array([0.0, 0.0, 0.004])]


def stack_one_handed(top: str, bottom: str, side: str = "left") -> Sequence:
    """Put `top` on `bottom` with the hand on `side`; `bottom` stays on the table."""
    return Sequence(
        f"stack {top} on {bottom} one-handed",
        [
            LookAt(top),
            ReachPreGrasp(side, top),
            Grasp(side, top),
            Lift(top, 0.12),
            LookAt(bottom),
            MoveFeature(top, "bottom", bottom, "top", APPROACH),
            Release(side, onto=bottom),
            ReturnToRest((side,)),
        ],
    )


def stack_bimanual(pom: PersistentObjectMemory, top: str, bottom: str, table_height: float) -> Sequence:
    """Put `top` (left hand) on `bottom` (right hand, held upright), then set both down.

    `bottom` goes back to where it stood, carrying `top`, which the memory now keeps as
    a child of `bottom`.
    """
    home = pom.pose(bottom)[:3, 3]
    hold = np.array([0.42, -0.05, table_height + 0.10])
    steps: list[Primitive] = [
        LookAt(top),
        Parallel("reach both", [ReachPreGrasp("left", top), ReachPreGrasp("right", bottom)]),
        Parallel("grasp both", [Grasp("left", top), Grasp("right", bottom)]),
        Parallel("lift both", [Lift(top, 0.16), Lift(bottom, 0.06)]),
        CarryTo(bottom, [hold], name=f"hold {bottom} in front"),
        LookAt(bottom),
        MoveFeature(top, "bottom", bottom, "top", APPROACH),
        Release("left", onto=bottom),
        place_on_table(bottom, (float(home[0]), float(home[1])), table_height),
        Release("right", onto=WORLD),
        ReturnToRest(("left", "right")),
    ]
    return Sequence(f"stack {top} on {bottom} bimanually", steps)
