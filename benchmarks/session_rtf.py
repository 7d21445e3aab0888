"""Real-time factor of the interactive stacking session, and the time it spends learning.

Runs `tutelage run stacking --hands one` (the learned session: the shipped tutor script
teaches the stacking, the robot reproduces it one-handed; tracker sensor) for each
seed and prints, per seed and over all:

- real_time_factor: simulated seconds per wall second of the whole session (physics at
  500 Hz, sensing, the state chart, primitives and IK at 100 Hz, segmentation, learning).
- learn_s: wall seconds spent in online segmentation of the stream
  (`OnlineSegmenter.push`, every control period) and in learning
  (`SkillLearner.remember`, after each remembered demonstration), also shown apart.

- physics_only_real_time_factor: the same scene (robot, tutor, objects) stepped by
  MuJoCo alone, the same substeps per control period, nothing else: the limit;
  ratio_to_physics is real_time_factor over it.

The two methods are timed by wrapping them on their classes here, for this process
only; the product code carries no hook. Goals (issue 9): real_time_factor >= 10,
learn_s < 0.5. Prints, asserts nothing; the session need not succeed to be timed.
Run: python benchmarks/session_rtf.py [--seeds 0 1 2] [--hands one|both]
"""

from __future__ import annotations

import argparse
import functools
import os
import time
from collections.abc import Callable
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

from tutelage.architecture.learned_stacking import STACKING_SCRIPT, run_learned_stacking  # noqa: E402
from tutelage.description.robot import builtin_humanoid  # noqa: E402
from tutelage.description.tutor import builtin_tutor  # noqa: E402
from tutelage.learning.online_segmentation import OnlineSegmenter  # noqa: E402
from tutelage.scenarios.tutor_script import load_script  # noqa: E402
from tutelage.scenarios.world import World  # noqa: E402
from tutelage.sequencing.learner import SkillLearner  # noqa: E402


class Timer:
    """Accumulated wall time [s] and calls of one method, wrapped on its class while the timer is installed."""

    def __init__(self, owner: type, name: str) -> None:
        self.owner, self.name = owner, name
        self.original: Callable[..., Any] = getattr(owner, name)
        self.seconds, self.calls = 0.0, 0

    def install(self) -> None:
        original = self.original

        @functools.wraps(original)
        def timed(*args: Any, **kwargs: Any) -> Any:
            began = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - began
                self.calls += 1

        setattr(self.owner, self.name, timed)

    def uninstall(self) -> None:
        setattr(self.owner, self.name, self.original)

    def reset(self) -> None:
        self.seconds, self.calls = 0.0, 0


def physics_only_rtf(seed: int, periods: int = 2000) -> float:
    """Simulated seconds per wall second of the lesson's scene stepped by MuJoCo alone (servos holding still)."""
    world = World(builtin_humanoid(), load_script(STACKING_SCRIPT, seed).scene, tutor=builtin_tutor())
    began = time.perf_counter()
    for _ in range(periods):
        world.step()
    return world.time / (time.perf_counter() - began)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--hands", choices=["one", "both"], default="one")
    args = parser.parse_args()
    segmentation, learning = Timer(OnlineSegmenter, "push"), Timer(SkillLearner, "remember")
    timers = (segmentation, learning)
    sim = wall = learn = 0.0
    for timer in timers:
        timer.install()
    try:
        for seed in args.seeds:
            for timer in timers:
                timer.reset()
            result = run_learned_stacking(args.hands, seed, echo=None)
            learn_s = segmentation.seconds + learning.seconds
            sim, wall, learn = sim + result["sim_time_s"], wall + result["wall_time_s"], learn + learn_s
            print(
                f"seed {seed}: success={result['success']} ({result['failure'] or 'stacked'}) "
                f"sim {result['sim_time_s']:.2f} s wall {result['wall_time_s']:.2f} s "
                f"rtf {result['real_time_factor']:.2f}  learn_s {learn_s:.3f} "
                f"(segmentation {segmentation.seconds:.3f} s in {segmentation.calls} pushes, "
                f"learning {learning.seconds:.3f} s in {learning.calls} demonstrations)"
            )
    finally:
        for timer in timers:
            timer.uninstall()
    physics = physics_only_rtf(args.seeds[0])
    print(f"real_time_factor: {sim / wall:.2f}")
    print(f"physics_only_real_time_factor: {physics:.2f}")
    print(f"ratio_to_physics: {sim / wall / physics:.3f}")
    print(f"learn_s: {learn / len(args.seeds):.3f}  (mean per session)")


if __name__ == "__main__":
    main()
