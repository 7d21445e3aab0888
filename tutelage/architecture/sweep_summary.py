"""What a sweep's runs say, per condition: success rate with its 95 % interval, errors, failure reasons.

`summarise` turns the records of `runs.jsonl` (see `tutelage.architecture.sweep`) into
the document written as `summary.json`; `plot_summary` draws it as `summary.png`
(success rate per condition with the interval as error bars, and a histogram of the
horizontal errors per condition). Arrays and statistics only: no simulator here.
"""

from __future__ import annotations

import io
import json
import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tutelage.files import write_atomic

Z_95 = 1.959963984540054
"""The standard normal quantile of 0.975: a two-sided 95 % interval."""

SUMMARY_FORMAT = "tutelage.sweep-summary"
SUMMARY_VERSION = 1


def wilson_interval(successes: int, runs: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval (lower, upper) of a success rate `successes / runs`.

    It stays inside [0, 1] and is sensible at 0 or `runs` successes (unlike the normal
    approximation); for no runs at all it is (0, 1): nothing is known.

    Raises:
        ValueError: for runs < 0 or successes outside 0..runs.
    """
    if runs < 0 or not 0 <= successes <= runs:
        raise ValueError(f"need 0 <= successes <= runs, got {successes} of {runs}")
    if runs == 0:
        return 0.0, 1.0
    p = successes / runs
    z2 = z * z
    centre = (p + z2 / (2 * runs)) / (1 + z2 / runs)
    half = z / (1 + z2 / runs) * math.sqrt(p * (1 - p) / runs + z2 / (4 * runs * runs))
    return max(0.0, centre - half), min(1.0, centre + half)


def horizontal_error(result: dict[str, Any]) -> float | None:
    """`measured.horizontal_error` [m] of a run's result, or None where the run measured none."""
    measured = result.get("measured")
    value = measured.get("horizontal_error") if isinstance(measured, dict) else None
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def real_time_factor(result: dict[str, Any]) -> float | None:
    """Simulated over wall-clock time of a run: its `real_time_factor`, else sim_time_s / wall_time_s, else None."""
    if isinstance(result.get("real_time_factor"), (int, float)):
        return float(result["real_time_factor"])
    sim, wall = result.get("sim_time_s"), result.get("wall_time_s")
    if isinstance(sim, (int, float)) and isinstance(wall, (int, float)) and wall > 0:
        return float(sim) / float(wall)
    return None


def failure_reason(result: dict[str, Any]) -> str:
    """Why a failed run failed: its "failure" text, or that it gave no reason."""
    reason = result.get("failure")
    return str(reason) if reason else "failed without a reason"


def summarise_condition(label: str, condition: dict[str, Any], records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The figures of one condition's runs (`records`: runs.jsonl records with "seed" and "result").

    Returns runs, successes, success_rate (None without runs), success_interval_95
    (Wilson), horizontal_error_m (runs measured, p50, p90, max and every value [m];
    None where no run measured one), failure_reasons (reason -> count), failed_seeds and
    real_time_factor_mean (None where no run has one).
    """
    results = [r["result"] for r in records]
    successes = sum(bool(r.get("success")) for r in results)
    errors = np.array([e for e in map(horizontal_error, results) if e is not None])
    factors = [f for f in map(real_time_factor, results) if f is not None]
    lower, upper = wilson_interval(successes, len(results))
    failed = [r for r in records if not r["result"].get("success")]
    return {
        "label": label,
        "condition": condition,
        "runs": len(results),
        "successes": successes,
        "success_rate": successes / len(results) if results else None,
        "success_interval_95": [round(lower, 4), round(upper, 4)],
        "horizontal_error_m": None if errors.size == 0 else {
            "runs": int(errors.size),
            "p50": round(float(np.percentile(errors, 50)), 6),
            "p90": round(float(np.percentile(errors, 90)), 6),
            "max": round(float(errors.max()), 6),
            "values": [round(float(e), 6) for e in errors],
        },
        "failure_reasons": dict(Counter(failure_reason(r["result"]) for r in failed).most_common()),
        "failed_seeds": sorted(r["seed"] for r in failed),
        "real_time_factor_mean": round(float(np.mean(factors)), 3) if factors else None,
    }


def summarise(
    scenario: str, seeds: Sequence[int], conditions: Sequence[tuple[str, dict[str, Any]]], records: Sequence[dict[str, Any]]
) -> dict[str, Any]:
    """The sweep's summary: for each (label, condition) the figures of its runs among `records`
    whose seed is one of `seeds` (see `summarise_condition`), and the totals.

    `records` are runs.jsonl records ({"condition", "seed", "result"}); records of
    other conditions or seeds are left out, and of two records of one run the last counts.
    """
    wanted = set(seeds)
    latest: dict[tuple[str, int], dict[str, Any]] = {}
    for record in records:
        if record["seed"] in wanted:
            latest[(condition_key(record["condition"]), record["seed"])] = record
    figures = []
    for label, condition in conditions:
        key = condition_key(condition)
        figures.append(summarise_condition(label, condition, [r for (k, _), r in sorted(latest.items()) if k == key]))
    runs = sum(c["runs"] for c in figures)
    return {
        "format": SUMMARY_FORMAT,
        "version": SUMMARY_VERSION,
        "scenario": scenario,
        "seeds": list(seeds),
        "planned_runs": len(seeds) * len(conditions),
        "runs": runs,
        "successes": sum(c["successes"] for c in figures),
        "conditions": figures,
    }


def condition_key(condition: dict[str, Any]) -> str:
    """A condition's identity: its options as sorted JSON."""
    return json.dumps(condition, sort_keys=True)


def plot_summary(summary: dict[str, Any], path: str | Path) -> Path:
    """Draw `summary` to the PNG file `path` (atomically): success rate per condition with its
    95 % interval as error bars (left), and the horizontal errors [cm] per condition (right)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    conditions = summary["conditions"]
    rows = len(conditions)
    figure = Figure(figsize=(12, 1.6 + 0.45 * rows), layout="constrained")
    rates, histograms = figure.subplots(1, 2, width_ratios=(1, 1))
    positions = np.arange(rows)
    rate = np.array([c["success_rate"] if c["success_rate"] is not None else np.nan for c in conditions])
    lower = np.array([c["success_interval_95"][0] for c in conditions])
    upper = np.array([c["success_interval_95"][1] for c in conditions])
    shown = np.nan_to_num(rate)
    rates.barh(positions, shown, color="tab:blue", alpha=0.7)
    rates.errorbar(shown, positions, xerr=[shown - lower, upper - shown], fmt="none", ecolor="black", capsize=3)
    for y, c in zip(positions, conditions):
        rates.text(1.02, y, f"{c['successes']}/{c['runs']}", va="center", fontsize=8)
    rates.set_yticks(positions, [c["label"] for c in conditions], fontsize=8)
    rates.invert_yaxis()
    rates.set_xlim(0, 1.12)
    rates.set_xlabel("success rate (bars: 95 % Wilson interval)")
    rates.set_title(f"{Path(summary['scenario']).name}: {summary['successes']}/{summary['runs']} runs succeeded")
    measured = [(c["label"], np.array(c["horizontal_error_m"]["values"]) * 100) for c in conditions if c["horizontal_error_m"]]
    if measured:
        everything = np.concatenate([values for _, values in measured])
        bins = np.histogram_bin_edges(everything, bins=min(30, max(5, everything.size)))
        for label, values in measured:
            histograms.hist(values, bins=bins, histtype="step", linewidth=1.5, label=label)
        histograms.set_xlabel("horizontal error [cm]")
        histograms.set_ylabel("runs")
        histograms.legend(fontsize=7)
    else:
        histograms.text(0.5, 0.5, "no run measured a horizontal error", ha="center", va="center")
        histograms.set_axis_off()
    histograms.set_title("horizontal error per condition")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    return write_atomic(path, lambda stream: stream.write(buffer.getvalue()))
