"""Real-time factor of the scripted bimanual stacking run (simulated seconds per wall second).

Runs the whole loop (physics at 500 Hz, sensing, sequencing and IK with collision
avoidance at 100 Hz) for a few seeds and prints the figures:

- real_time_factor: simulated seconds per wall second of the loop, over all seeds.
- physics_only_real_time_factor: the same scene (robot and objects of the first seed's
  stacking scene, no tutor) stepped by MuJoCo alone, the same substeps per control
  period, no mind: the limit; ratio_to_physics is real_time_factor over it.

Goal (issue 12): real_time_factor >= 40. Prints, asserts nothing.
Run: python benchmarks/stacking_rtf.py [--seeds 0 1 2] [--hands one|both]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from tutelage.architecture.stacking_run import run_scripted_stacking  # noqa: E402
from tutelage.description.robot import builtin_humanoid  # noqa: E402
from tutelage.scenarios.scene import stacking_scene  # noqa: E402
from tutelage.scenarios.world import World  # noqa: E402


def physics_only_rtf(seed: int, periods: int = 2000) -> float:
    """Simulated seconds per wall second of the stacking scene stepped by MuJoCo alone (servos holding still)."""
    world = World(builtin_humanoid(), stacking_scene(seed))
    began = time.perf_counter()
    for _ in range(periods):
        world.step()
    return world.time / (time.perf_counter() - began)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--hands", choices=["one", "both"], default="both")
    args = parser.parse_args()
    sim = wall = 0.0
    for seed in args.seeds:
        result = run_scripted_stacking(args.hands, seed, echo=None)
        sim += result["sim_time_s"]
        wall += result["wall_time_s"]
        print(
            f"seed {seed}: success={result['success']} sim {result['sim_time_s']:.2f} s "
            f"wall {result['wall_time_s']:.2f} s  rtf {result['real_time_factor']:.1f}"
        )
    physics = physics_only_rtf(args.seeds[0])
    print(f"real_time_factor: {sim / wall:.2f}")
    print(f"physics_only_real_time_factor: {physics:.2f}")
    print(f"ratio_to_physics: {sim / wall / physics:.3f}")


if __name__ == "__main__":
    main()
