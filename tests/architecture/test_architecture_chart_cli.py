"""`tutelage chart NAME` through the real command line: the session chart as indented text, or a one-line error."""

import subprocess
import sys

import pytest


def tutelage(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tutelage.cli", *args], capture_output=True, text=True, timeout=60.0)


@pytest.fixture(scope="module")
def stacking_chart() -> subprocess.CompletedProcess:
    return tutelage("chart", "stacking")


def test_the_stacking_chart_prints_and_exits_0(stacking_chart):
    assert stacking_chart.returncode == 0, stacking_chart.stderr
    assert stacking_chart.stderr == ""


@pytest.mark.parametrize(
    "state", ["observing", "confirm", "learn", "await_instruction", "reproduce", "one_handed", "bimanual", "gaze"]
)
def test_the_stacking_chart_names_every_state_of_the_session(stacking_chart, state):
    states = {line.split()[0] for line in stacking_chart.stdout.splitlines() if line.strip()}
    assert state in states, stacking_chart.stdout


def test_a_state_inside_another_is_indented_deeper(stacking_chart):
    """The text is the hierarchy: one_handed sits inside reproduce, which sits at the top level."""
    lines = stacking_chart.stdout.splitlines()
    depth = {line.split()[0]: len(line) - len(line.lstrip()) for line in lines if line.strip()}
    assert depth["reproduce"] < depth["one_handed"]
    assert depth["observing"] == depth["reproduce"]


def test_transitions_are_listed_with_their_events(stacking_chart):
    out = stacking_chart.stdout
    assert "left_hand_raised -> learn" in out, "confirming: the left hand means remember"
    assert "segment_started -> segmenting" in out


def test_an_unknown_task_is_one_line_naming_the_shipped_ones():
    done = tutelage("chart", "juggling")
    assert done.returncode == 2
    assert done.stdout == ""
    assert "Traceback" not in done.stderr, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("tutelage chart: error: ")
    assert "'juggling'" in lines[0] and "stacking" in lines[0]


def test_a_missing_name_is_a_usage_error():
    done = tutelage("chart")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "NAME" in done.stderr
