"""The soak benchmark runs a short session and prints its figures (the full soak is 30 simulated minutes)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SOAK = Path(__file__).resolve().parents[2] / "benchmarks" / "soak.py"
FIGURES = ("rss_start_mb", "rss_end_mb", "rss_growth_mb", "rss_full_mb", "rss_growth_since_full_mb",
           "short_term_snapshots", "rtf_first", "rtf_last", "rtf_ratio", "cpu_rtf_first", "cpu_rtf_last",
           "cpu_rtf_ratio", "cycles", "reproductions", "successes")


@pytest.mark.slow
def test_a_half_minute_soak_prints_its_progress_and_its_figures():
    root = str(SOAK.parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))}
    done = subprocess.run([sys.executable, str(SOAK), "--minutes", "0.5", "--window", "0.5"], cwd=root, env=env,
                          capture_output=True, text=True, timeout=300, check=True)
    lines = done.stdout.splitlines()
    figures = dict(line.split(": ", 1) for line in lines if line.split(":")[0] in FIGURES)
    assert list(figures) == list(FIGURES)
    assert any(line.startswith("sim ") and "rss" in line and "short-term" in line for line in lines)
    assert float(figures["rss_start_mb"]) > 0 and float(figures["rtf_first"]) > 0
    assert float(figures["rtf_ratio"]) == pytest.approx(1.0)  # one window: the first is the last
    snapshots, maxlen = map(int, figures["short_term_snapshots"].split(" / "))
    assert 0 < snapshots <= maxlen
    assert int(figures["cycles"]) == int(figures["reproductions"]) == int(figures["successes"]) == 0  # not yet asked
