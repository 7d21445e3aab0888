"""Grains the scripted tutor's pour puts into the glass, per seed (pouring scene: a bottle of 10 grains, an empty glass).

For every seed the tutor plays one `pour` of the bottle into the glass; the world then
runs 1 s more so that the grains settle. Prints, per seed, the grains in the glass and
in the bottle and whether the glass still stands (tilt under 20 degrees), then the
minimum and mean over the seeds.
Run: python benchmarks/tutor_pour.py [--seeds 0 1 2 ...]   (default: seeds 0-19)
"""

from __future__ import annotations

import argparse

import numpy as np

from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import pouring_scene
from tutelage.scenarios.tutor import ScriptedTutor
from tutelage.scenarios.world import World


def pour(seed: int, settle_s: float = 1.0, time_limit_s: float = 40.0) -> tuple[int, int, bool]:
    """One pour for `seed`: grains in the glass, grains left in the bottle, whether the glass stands."""
    world = World(builtin_humanoid(), pouring_scene(seed), tutor=builtin_tutor())
    tutor = ScriptedTutor(world, [g.Pour("bottle", into="glass")], seed)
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
    args = parser.parse_args()
    landed = []
    for seed in args.seeds:
        in_glass, in_bottle, upright = pour(seed)
        landed.append(in_glass)
        print(f"seed {seed}: {in_glass} grains in the glass, {in_bottle} in the bottle, glass {'upright' if upright else 'TIPPED'}", flush=True)
    print(f"grains in the glass: {landed}; min {min(landed)}, mean {np.mean(landed):.1f}")


if __name__ == "__main__":
    main()
