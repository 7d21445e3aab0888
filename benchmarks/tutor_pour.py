"""Grains the scripted tutor's pour puts into the glass, per seed (pouring scene: a bottle of 10 grains, an empty glass).

For every seed the tutor plays one `pour` of the bottle into the glass; the world then
runs 1 s more so that the grains settle. Prints, per seed, the grains in the glass and
in the bottle and whether the glass still stands (tilt under 20 degrees), then the
minimum and mean over the seeds. `--friction` scales the grains' sliding friction and
`--trickle` the pour's slow tilting speed (`Pour.TRICKLE_DEG_S`), to check the margins.
Run: python benchmarks/tutor_pour.py [--seeds 0 1 2 ...] [--friction 1.2] [--trickle 0.75]   (default: seeds 0-19)
"""

from __future__ import annotations

import argparse

import numpy as np

from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import pouring_scene
from tutelage.scenarios.tutor import ScriptedTutor
from tutelage.scenarios.world import World, grain_name


def pour(seed: int, friction: float = 1.0, trickle: float = 1.0, settle_s: float = 1.0, time_limit_s: float = 40.0) -> tuple[int, int, bool]:
    """One pour for `seed`: grains in the glass, grains left in the bottle, whether the glass stands.

    `friction` scales the grains' sliding friction, `trickle` the slow tilting speed.
    """
    scene = pouring_scene(seed)
    world = World(builtin_humanoid(), scene, tutor=builtin_tutor())
    for i in range(scene.contents["bottle"]):
        geoms = world.model.body(grain_name("bottle", i)).geomadr[0]
        world.model.geom_friction[geoms, 0] *= friction
    gesture = g.Pour("bottle", into="glass")
    gesture.TRICKLE_DEG_S = g.Pour.TRICKLE_DEG_S * trickle
    tutor = ScriptedTutor(world, [gesture], seed)
    while not tutor.done and world.time < time_limit_s:
        tutor.step(world.time)
        world.step()
    end = world.time + settle_s
    while world.time < end:
        world.step()
    upright = bool(world.object_pose("glass").rotation[2, 2] > np.cos(np.radians(20.0)))
    return world.grains_in("glass"), world.grains_in("bottle"), upright


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(20)))
    parser.add_argument("--friction", type=float, default=1.0, help="factor on the grains' sliding friction")
    parser.add_argument("--trickle", type=float, default=1.0, help="factor on the pour's slow tilting speed")
    args = parser.parse_args()
    landed = []
    for seed in args.seeds:
        in_glass, in_bottle, upright = pour(seed, args.friction, args.trickle)
        landed.append(in_glass)
        print(f"seed {seed}: {in_glass} grains in the glass, {in_bottle} in the bottle, glass {'upright' if upright else 'TIPPED'}", flush=True)
    print(f"grains in the glass: {landed}; min {min(landed)}, mean {np.mean(landed):.1f}")


if __name__ == "__main__":
    main()
