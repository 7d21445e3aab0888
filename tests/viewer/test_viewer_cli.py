"""The command line: `run --record`, `view --replay` serving until Ctrl-C, a live view waiting for the first
browser, clear errors for bad input."""

import contextlib
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request

import msgspec
import pytest
import viser
from viser._messages import ViewerCameraMessage
from websockets.sync.client import connect

from tutelage.cli import main
from tutelage.viewer.run_record import load_run


def test_run_records_a_run_file(tmp_path, capsys):
    path = tmp_path / "one.run.npz"
    code = main(["run", "stacking", "--scripted", "--hands", "one", "--seed", "2", "--quiet", "--record", str(path)])
    assert code == 0
    assert f"run recorded to {path}" in capsys.readouterr().out
    record = load_run(path)
    assert record.header["scenario"] == "stacking" and record.header["options"]["hands"] == "one"
    assert record.header["options"]["scripted"] is True and record.header["options"]["seed"] == 2
    assert record.header["result"]["success"] is True and record.header["result"]["seed"] == 2
    assert 15 <= len(record) / record.duration <= 21, "about 20 samples per simulated second"
    assert not list(tmp_path.glob(".*.tmp"))


def test_view_refuses_bad_input_by_name(tmp_path, capsys):
    bad = tmp_path / "bad.run.npz"
    bad.write_text("not a run")
    assert main(["view", "--replay", str(bad)]) == 2
    assert f"error: {bad}: not a run file" in capsys.readouterr().err
    assert main(["view"]) == 2
    assert "give a SCENARIO" in capsys.readouterr().err
    assert main(["view", "stacking", "--replay", str(bad)]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["view", "--replay", str(bad), "--no-wait"]) == 2
    assert "--no-wait applies to a live SCENARIO only" in capsys.readouterr().err


def ignoring_sigint() -> None:
    """Run in the child before it starts: SIGINT ignored, as a launcher may leave it (the child inherits it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.mark.parametrize("inherited", ["default", "ignored"])
def test_view_replay_serves_on_the_next_port_and_stops_on_ctrl_c(tmp_path, stacking_record, inherited):
    """Ctrl-C stops it, also when the process that started it ignores SIGINT (once the suite's workers did)."""
    path = stacking_record.save(tmp_path / "both.run.npz")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        process = subprocess.Popen(
            [sys.executable, "-m", "tutelage.cli", "view", "--replay", str(path), "--port", str(port)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            preexec_fn=ignoring_sigint if inherited == "ignored" else None)
        try:
            first = process.stdout.readline()
            moved = process.stdout.readline()
            assert first.startswith("viewer: http://127.0.0.1:"), (first, process.stderr.read() if process.poll() else "")
            served = int(first.split("http://127.0.0.1:")[1].split()[0])
            assert served != port and f"port {port} is taken: viser serves on port {served} instead" in moved
            page = urllib.request.urlopen(f"http://127.0.0.1:{served}/", timeout=10).read().decode()
            assert "<html" in page.lower()
            time.sleep(0.5)
            process.send_signal(signal.SIGINT)
            try:
                assert process.wait(timeout=60) == 0  # a bound for a loaded machine, not a timing test
            except subprocess.TimeoutExpired:
                process.send_signal(signal.SIGUSR1)  # where it hangs: every thread's stack, on stderr
                time.sleep(2.0)
                process.kill()
                pytest.fail(f"the viewer did not stop within 60 s of Ctrl-C; its threads:\n{process.communicate()[1]}")
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()


def test_view_live_records_what_ran_when_killed(tmp_path):
    path = tmp_path / "live.run.npz"
    process = subprocess.Popen(
        [sys.executable, "-m", "tutelage.cli", "view", "stacking", "--speed", "4", "--port", "0", "--no-wait",
         "--record", str(path)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().startswith("viewer: http://127.0.0.1:")
        assert process.stdout.readline().startswith("["), "live, the interactive session reports its progress"
        time.sleep(1.0)
        process.send_signal(signal.SIGTERM)
        out, err = process.communicate(timeout=20)
        assert process.returncode == 0, err
        assert f"run (unfinished) recorded to {path}" in out
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    record = load_run(path)
    options = record.header["options"]
    assert record.header["result"] is None and (options["seed"], options["hands"], options["objects"]) == (0, "one", "blocks")
    assert 1.0 < record.duration < 15.0 and len(record) > 20


def _lines(stream) -> queue.Queue:
    """The lines of `stream` as they come, read in a thread (a queue ends with None at the end of the stream)."""
    lines: queue.Queue = queue.Queue()

    def read() -> None:
        for line in stream:
            lines.put(line)
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    return lines


@contextlib.contextmanager
def _view_waiting(path):
    """`tutelage view stacking --record path` started (without --no-wait): its process, output's lines and port.

    The process is killed on leaving, if it is still running.
    """
    process = subprocess.Popen(
        [sys.executable, "-m", "tutelage.cli", "view", "stacking", "--speed", "4", "--port", "0",
         "--record", str(path)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines = _lines(process.stdout)
        first = lines.get(timeout=60)
        assert first and first.startswith("viewer: http://127.0.0.1:"), (first, process.stderr.read())
        url = first.split()[1]
        assert lines.get(timeout=10).startswith(f"waiting for a browser to open {url} before the run starts")
        yield process, lines, int(url.rsplit(":", 1)[1])
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


def _stopped(process, lines: queue.Queue) -> str:
    """Its output, from `lines` on, after SIGTERM, once it has exited with status 0."""
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=30) == 0, process.stderr.read()
    return "".join(iter(lambda: lines.get(timeout=10), None))


def _browser(port: int):
    """A websocket client that viser takes for a browser tab: its version's subprotocol, then a camera message.

    viser counts a client as connected (and calls `on_client_connect`) when its first
    camera message comes, as a browser's does when the page has loaded. The client
    reads nothing, so closing it does not wait long for the scene sent to it.
    """
    client = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], open_timeout=10,
                     close_timeout=1.0)
    camera = ViewerCameraMessage(wxyz=(1.0, 0.0, 0.0, 0.0), position=(0.6, -1.8, 2.2), fov=0.73, near=0.01,
                                 far=100.0, image_height=860, image_width=1280, look_at=(0.75, 0.0, 0.9),
                                 up_direction=(0.0, 0.0, 1.0))
    client.send(msgspec.msgpack.encode(camera.as_serializable_dict()))
    return client


def test_view_live_starts_when_the_first_browser_connects(tmp_path):
    path = tmp_path / "live.run.npz"
    with _view_waiting(path) as (process, lines, port):
        with pytest.raises(queue.Empty):
            lines.get(timeout=3.0)  # the run would report its progress at once
        with _browser(port):
            connected = time.monotonic()
            assert lines.get(timeout=60).startswith("["), "the interactive session reports its progress"
        time.sleep(1.0)  # the run goes on without a browser
        stopped = time.monotonic()
        out = _stopped(process, lines)
    assert f"run (unfinished) recorded to {path}" in out
    record = load_run(path)
    assert record.header["result"] is None and len(record) > 0
    assert record.duration <= 4 * (stopped - connected) + 0.5, "the run started when the browser connected, at --speed"


def test_view_stopped_before_a_browser_connects_records_nothing(tmp_path):
    path = tmp_path / "live.run.npz"
    with _view_waiting(path) as (process, lines, _):
        out = _stopped(process, lines)
    assert f"run not started: no browser connected; nothing recorded to {path}" in out
    assert not path.exists() and not list(tmp_path.glob(".*.tmp"))
