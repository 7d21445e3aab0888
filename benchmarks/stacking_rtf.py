"""Real-time factor of the scripted bimanual stacking run (simulated seconds per wall second).

Runs the whole loop (physics at 500 Hz, sensing, sequencing and IK with collision
avoidance at 100 Hz) for a few seeds and prints the figures.
Run: python benchmarks/stacking_rtf.py [--seeds 0 1 2]
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

from tutelage.architecture.stacking_run import run_scripted_stacking  # noqa: E402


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
    print(f"real_time_factor: {sim / wall:.2f}")


if __name__ == "__main__":
    main()
