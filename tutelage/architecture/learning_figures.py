"""Figures like the paper's from a learned session's result (`tutelage run ... --figures DIR`).

Each figure is drawn from the result JSON alone, so that it can be drawn again from a
saved result:

- `pool_scores.png` (Fig. 11 / 14): the consistency score of every space of the pool,
  the selected one marked;
- `demonstrations.png` (Fig. 12 / 13): the remembered demonstrations on their common
  time base, in the centre-to-centre space beside the selected one, each axis against
  time, with eq. (8)'s per-step terms below;
- `optimisation.png` (Fig. 15): the cost terms and the joint-limit violations of the
  learned movement against R-Prop's iterations (only when the movement was optimised).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

AXES = ("x", "y", "z")


def write_figures(result: dict[str, Any], folder: str | Path) -> list[Path]:
    """Draw the figures the result has data for into `folder` (created if missing); returns their paths.

    Raises:
        ValueError: if the result holds no learned skill (nothing was learned in the run).
    """
    import matplotlib

    matplotlib.use("Agg")
    if not result.get("pool_scores") or result.get("learning") is None:
        raise ValueError("the run learned no skill from two or more demonstrations: there is nothing to draw")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = [_pool_scores(result, folder / "pool_scores.png"), _demonstrations(result, folder / "demonstrations.png")]
    if result.get("optimisation") is not None:
        paths.append(_optimisation(result["optimisation"], folder / "optimisation.png"))
    return paths


def _saved(figure, path: Path) -> Path:
    import matplotlib.pyplot as plt

    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _pool_scores(result: dict[str, Any], path: Path) -> Path:
    import matplotlib.pyplot as plt

    scores, selected = result["pool_scores"], result["selected_space"]
    names = sorted(scores, key=scores.get)  # best at the top (a result file may hold them in any order)
    figure, axis = plt.subplots(figsize=(7.0, 0.28 * len(names) + 1.2))
    colours = ["tab:orange" if name == selected else "tab:blue" for name in names]
    axis.barh(names, [scores[name] for name in names], color=colours)
    axis.set_xlabel("consistency score C, eq. (8)")
    axis.set_title(f"{result['scenario']}: the task-space pool after {len(result['metric_after_each'])} "
                   f"remembered demonstrations\n(selected: {selected})", fontsize=9)
    axis.tick_params(axis="y", labelsize=8)
    return _saved(figure, path)


def _demonstrations(result: dict[str, Any], path: Path) -> Path:
    import matplotlib.pyplot as plt

    learning = result["learning"]
    times = np.array(learning["time_s"])
    spaces = list(learning["spaces"])
    figure, axes = plt.subplots(4, len(spaces), figsize=(4.2 * len(spaces), 8.0), sharex=True, squeeze=False)
    for column, name in enumerate(spaces):
        aligned = np.array(learning["spaces"][name]["aligned"]) * 100.0  # (n, T, 3) in cm
        terms = np.array(learning["spaces"][name]["terms"])
        for row, axis_name in enumerate(AXES):
            axis = axes[row, column]
            for k, demonstration in enumerate(aligned):
                axis.plot(times, demonstration[:, row], lw=1.0, label=f"{k + 1}")
            axis.set_ylabel(f"{axis_name} [cm]")
        axes[0, column].set_title(f"{name}{' (selected)' if name == result['selected_space'] else ''}: "
                                  f"C = {terms.sum():.1f}", fontsize=9)
        axes[3, column].fill_between(times, terms, color="tab:green", alpha=0.5)
        axes[3, column].set_ylim(0.0, 1.05)
        axes[3, column].set_ylabel("1 / (1 + s sigma_t)")
        axes[3, column].set_xlabel("time on the common base [s]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    axes[3, 0].legend(handles, labels, title="demonstration", fontsize=7, title_fontsize=7, ncol=5, loc="upper left")
    return _saved(figure, path)


def _optimisation(record: dict[str, Any], path: Path) -> Path:
    import matplotlib.pyplot as plt

    iterations = record["per_iteration"]
    steps = np.arange(len(iterations))
    figure, cost_axis = plt.subplots(figsize=(7.0, 4.0))
    for term in ("total", "imitation", "joint_limits", "collision", "smoothness", "joint_speeds"):
        values = np.array([it[term] for it in iterations])
        if np.any(values > 0.0):  # a term at 0 leaves a gap on the log scale
            cost_axis.semilogy(steps, np.where(values > 0.0, values, np.nan), label=term, lw=2.0 if term == "total" else 1.0)
    cost_axis.set_xlabel("R-Prop iteration")
    cost_axis.set_ylabel("cost term (unweighted; total weighted)")
    violations_axis = cost_axis.twinx()
    violations = [it["joint_limit_violations"] for it in iterations]
    violations_axis.step(steps, violations, where="post", color="black", ls="--", label="joint-limit violations")
    violations_axis.set_ylim(0.0, max(1.0, 1.1 * max(violations)))
    violations_axis.set_ylabel(f"joint-limit violations (rollout steps of {record['rollout_dt_s'] * 1000:.0f} ms x joints)")
    cost_axis.legend(loc="upper right", fontsize=7)
    violations_axis.legend(loc="center right", fontsize=7)
    cost_axis.set_title(f"the learned movement's optimisation: {record['joint_limit_violations_before']} violations "
                        f"before, {record['joint_limit_violations_after']} after {record['iterations']} iterations",
                        fontsize=9)
    return _saved(figure, path)
