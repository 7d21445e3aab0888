"""Every bad command-line value, through the real command line: one line on stderr, a non-zero exit, no traceback.

Each case runs `python -m tutelage.cli ...` in a subprocess and expects an error that
names the option (or file) and comes within seconds, before anything runs.
"""

import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

BAD_SCRIPT = """\
[scene]
builtin = "attention"

[[steps]]
do = "tap"
object = "blu"
"""


def tutelage(*args: str, timeout: float = 30.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tutelage.cli", *args], capture_output=True, text=True, timeout=timeout)


def assert_one_line_error(done: subprocess.CompletedProcess, *expected: str) -> str:
    """The run failed with one line on stderr holding every `expected` text, and no traceback."""
    assert done.returncode != 0, done.stdout
    assert "Traceback" not in done.stderr, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    for text in expected:
        assert text in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def a_file(tmp_path: Path) -> Path:
    path = tmp_path / "plain.txt"
    path.write_text("a file, not a folder\n")
    return path


@pytest.fixture
def unwritable_folder(tmp_path: Path) -> Path:
    """A folder no new file can be made in (for root, whom permissions do not stop: /proc)."""
    if os.geteuid() == 0:
        yield Path("/proc")
        return
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o555)
    yield folder
    folder.chmod(0o755)


@pytest.mark.parametrize(
    "args, expected",
    [
        (["run", "stacking", "--seed", "-1"], ["--seed", ">= 0", "-1"]),
        (["run", "stacking", "--seed", "three"], ["--seed", "'three'"]),
        (["run", "stacking", "--hands", "three"], ["--hands", "invalid choice"]),
        (["run", "nosuch"], ["unknown scenario 'nosuch'", "FILE.toml"]),
        (["run", "stacking", "--sensor", "both"], ["--sensor both: stacking takes tracker or camera"]),
        (["run", "stacking", "--tutor", "posture"], ["--tutor applies to the scripted stacking (--scripted) only"]),
        (["run", "stacking", "--scripted", "--objects", "candle"], ["--objects candle applies to the learned stacking only"]),
        (["run", "attention", "--scripted"], ["--scripted applies to stacking only, not to attention"]),
        (["run", "attention", "--hands", "both"], ["--hands applies to stacking only, not to attention"]),
        (["run", "attention", "--tutor", "posture"], ["--tutor applies to stacking only, not to attention"]),
        (["run", "pour_demo.toml", "--hands", "one"], ["--hands applies to stacking only, not to FILE.toml"]),
        (["run", "pour_demo.toml", "--sensor", "both"], ["--sensor both: FILE.toml takes tracker or camera"]),
        (["run", "attention", "--no-optimise"], ["--no-optimise applies to stacking and pouring only, not to attention"]),
        (["run", "pouring", "--no-optimise", "--movement", "optimised"], ["--no-optimise and --movement optimised"]),
        (["run", "pouring", "--obstacle"], ["--obstacle applies to the learned stacking only, not to pouring"]),
        (["run", "stacking", "--fault", "move", "--hands", "both"], ["--fault move needs --hands one"]),
        (["run", "stacking", "--scripted", "--fault", "slip"], ["--fault slip applies to the learned stacking only"]),
        (["run", "pouring", "--fault", "blackout"], ["--fault applies to stacking only, not to pouring"]),
        (["run", "attention", "--figures", "figs"], ["--figures applies to the learned stacking and pouring only"]),
        (["run", "stacking", "--scripted", "--figures", "figs"], ["--figures applies to the learned stacking",
                                                                  "--scripted"]),
        (["view", "stacking", "--seed", "-3"], ["--seed", ">= 0"]),
        (["view", "stacking", "--port", "-1"], ["--port", "1-65535"]),
        (["view", "stacking", "--speed", "0"], ["--speed", "> 0"]),
        (["view", "stacking", "--speed", "-2"], ["--speed", "> 0"]),
        (["view", "stacking", "--speed", "nan"], ["--speed", "> 0"]),
        (["view", "attention", "--sensor", "both"], ["--sensor", "invalid choice: 'both'"]),
        (["view", "stacking", "--tutor", "posture"], ["--tutor applies to the scripted stacking (--scripted) only"]),
        (["view", "attention", "--hands", "both"], ["--hands applies to stacking only"]),
        (["view", "--skill", "synthetic:stacking", "--speed", "2"], ["--speed applies to a live SCENARIO only"]),
        (["view", "--skill", "skills/x.skill.json", "--seed", "2"], ["--seed applies to a live SCENARIO or a synthetic"]),
        (["view", "--replay", "x.run.npz", "--hands", "both"], ["--hands applies to a live SCENARIO only"]),
    ],
    ids=lambda value: " ".join(value) if isinstance(value, list) and value and value[0] in ("run", "view") else "",
)
def test_a_bad_value_is_a_one_line_error(args, expected):
    assert_one_line_error(tutelage(*args, timeout=20.0), *expected)


def test_view_refuses_a_port_out_of_range_within_seconds():
    """It used to print a thread traceback and hang."""
    assert_one_line_error(tutelage("view", "stacking", "--port", "70000", timeout=10.0), "--port", "1-65535", "70000")


def test_view_with_no_free_port_up_to_65535_is_an_error_not_a_hang():
    with socket.socket() as taken:
        try:
            taken.bind(("127.0.0.1", 65535))
        except OSError:
            pytest.skip("port 65535 is in use here")
        taken.listen()
        done = tutelage("view", "stacking", "--port", "65535", timeout=20.0)
    assert_one_line_error(done, "--port 65535: no free port from 65535 to 65535")


@pytest.mark.parametrize("command, option", [("run", "--result"), ("run", "--record"), ("view", "--record")])
def test_an_unwritable_output_path_is_refused_before_the_run(command, option, tmp_path, a_file, unwritable_folder):
    cases = {
        a_file / "out.json": "is a file, not a folder",
        tmp_path / "missing" / "out.json": "does not exist",
        unwritable_folder / "out.json": "cannot write in the folder",
        tmp_path: "is a folder",
    }
    for path, reason in cases.items():
        done = tutelage(command, "stacking", option, str(path), timeout=20.0)
        assert_one_line_error(done, option, str(path), reason)
        assert "SUCCESS" not in done.stdout and "FAILURE" not in done.stdout, "refused before the run"
    assert not (tmp_path / "missing").exists()
    assert [p.name for p in tmp_path.rglob("*") if p.is_file()] == [a_file.name], "nothing half-written is left behind"


def test_a_bad_script_names_the_file_step_and_field(tmp_path):
    script = tmp_path / "teach.toml"
    script.write_text(BAD_SCRIPT)
    result = tmp_path / "result.json"
    line = assert_one_line_error(tutelage("run", str(script), "--result", str(result)),
                                 f"{script}: step 1 (tap): field 'object': unknown object 'blu'")
    assert line.startswith("tutelage run: error: ")
    assert not result.exists()


@pytest.mark.parametrize(
    "content, expected",
    [
        ("[scene\n", "not valid TOML"),
        ('[scene]\nbuiltin = "pouring"\n[scene.contents]\nglass = -2\n', "[scene.contents]: 'glass' must hold a whole number of grains >= 0"),
        ('[scene]\nbuiltin = "pouring"\n', "expected at least one [[steps]] entry"),
        (b"\xff\xfe\x00", "not a text file"),
        ('[scene.table]\nheight = "high"\n[[scene.objects]]\nkind = "glass"\nname = "g"\nat = [0.4, 0.1]\n'
         '[[steps]]\ndo = "wait"\nseconds = 1\n', "[scene.table]: field 'height' must be a length > 0"),
        ('[scene]\nbuiltin = "pouring"\n[[steps]]\ndo = "pour"\nobject = "bottle"\ninto = "bottle"\n',
         "step 1 (pour): field 'into': a container cannot pour into itself"),
    ],
    ids=["syntax", "negative grains", "no steps", "binary", "table height", "pour into itself"],
)
def test_a_bad_script_file_is_a_one_line_error(tmp_path, content, expected):
    script = tmp_path / "teach.toml"
    if isinstance(content, bytes):
        script.write_bytes(content)
    else:
        script.write_text(content)
    assert_one_line_error(tutelage("run", str(script)), str(script), expected)


def test_a_missing_script_or_a_folder_is_a_one_line_error(tmp_path):
    assert_one_line_error(tutelage("run", str(tmp_path / "nowhere.toml")), "nowhere.toml: no such script file")
    folder = tmp_path / "scripts.toml"
    folder.mkdir()
    assert_one_line_error(tutelage("run", str(folder)), "scripts.toml: is a folder, not a script file")


def test_the_help_offers_only_what_is_accepted():
    view = tutelage("view", "--help").stdout
    sensor_help = view.split("--sensor {tracker,camera}")[-1].split("\n  --")[0]  # that option's help alone
    assert "tracker = the motion tracker" in sensor_help and "both" not in sensor_help and "each in turn" not in view
    assert "--port PORT" in view and "1-65535" in view
    run = " ".join(tutelage("run", "--help").stdout.split())  # argparse wraps the help lines
    assert "stacking: tracker|camera" in run and "attention: both|tracker|camera" in run
    assert "FILE.toml: tracker|camera" in run
