"""Recorded runs shared by the viewer tests.

The attention run with the head camera gives real saliency, linked objects, gaze
point, the tutor in the POM and the camera's processed frames
(`session.perception.objects.last_frame`, a `HeadCamera`'s `CameraFrame`), which the
recorder samples. Neither run is driven by a state chart; the chart's panel is tested
on the recorded interactive session of `tests/conftest.py`.
"""

from dataclasses import dataclass

import pytest

from tutelage.architecture.attention_run import attention_script, run_attention
from tutelage.architecture.stacking_run import run_scripted_stacking
from tutelage.perception.head_camera import CameraFrame
from tutelage.viewer.app import Viewer
from tutelage.viewer.recorder import RunRecorder
from tutelage.viewer.run_record import RunRecord
from tutelage.viewer.scenarios import StopRun

ATTENTION_UNTIL = 9.0
"""Simulated seconds of the attention run recorded for the tests (the tap on red is over by then)."""


@dataclass(frozen=True)
class MindRun:
    """A recorded attention run and the head camera's frames the recorder took, by time [s]."""

    record: RunRecord
    frames: dict[float, CameraFrame]


class CameraFrames:
    """Session observer: keeps every frame the session's head camera processed, by its time."""

    def __init__(self) -> None:
        self.frames: dict[float, CameraFrame] = {}

    def __call__(self, session) -> None:
        frame = session.perception.objects.last_frame
        if frame is not None:
            self.frames[frame.time] = frame


@pytest.fixture(scope="session")
def stacking_record():
    """The bimanual scripted stacking (seed 3) recorded at 20 Hz, with its result."""
    recorder = RunRecorder("stacking", {"hands": "both", "seed": 3})
    recorder.finish(run_scripted_stacking("both", 3, echo=None, observers=[recorder]))
    return recorder.record


@pytest.fixture(scope="session")
def mind_run() -> MindRun:
    """The first seconds of the attention run (head camera, seed 0), recorded, with the frames recorded."""
    recorder = RunRecorder("attention", {"sensor": "camera", "seed": 0})
    camera = CameraFrames()

    def stop(session) -> None:
        if session.ctx.time >= ATTENTION_UNTIL:
            raise StopRun

    with pytest.raises(StopRun):
        run_attention(attention_script(0), "camera", 0, echo=None, observers=[camera, recorder, stop])
    recorder.finish(None)
    record = recorder.record
    return MindRun(record, {frame.time: camera.frames[frame.time] for frame in record.camera})


@pytest.fixture(scope="session")
def mind_record(mind_run) -> RunRecord:
    """The recorded attention run of `mind_run`."""
    return mind_run.record


@pytest.fixture
def viewer_of():
    """`make(record, **options)`: a `Viewer` of the record on a free port that draws only when told
    (`render`, `show`); every one made is stopped after the test."""
    viewers = []

    def make(record, **kwargs):
        viewers.append(Viewer(record, port=0, redraw=False, **kwargs))
        return viewers[-1]

    yield make
    for viewer in viewers:
        viewer.stop()
