"""Recorded runs shared by the viewer tests, and a stand-in for the parts of the mind still to come.

The attention run gives real saliency, linked objects, gaze point, postures and the
tutor in the POM. `stand_in_mind` plays what no session has yet: the head camera's
last processed frame (`perception.objects.last_frame`) and the state chart's active
states (`session.active_states`), the interfaces the recorder reads when present.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from tutelage.architecture.attention_run import attention_script, run_attention
from tutelage.architecture.stacking_run import run_scripted_stacking
from tutelage.viewer.recorder import RunRecorder
from tutelage.viewer.scenarios import StopRun

CAMERA_SHAPE = (240, 320, 3)
ATTENTION_UNTIL = 9.0
"""Simulated seconds of the attention run recorded for the tests (the tap on red is over by then)."""


def stand_in_mind(session) -> None:
    """Session observer: a camera frame with one detection, and the state chart's active states.

    The frame has the fields of `tutelage.perception.head_camera.CameraFrame` the recorder reads.
    """
    t = session.ctx.time
    session.active_states = ["interaction", "attend"] if t >= 0.5 else ["interaction"]
    image = np.full(CAMERA_SHAPE, 40, dtype=np.uint8)
    image[100:160, 140:180] = (220, 30, 30)
    detection = SimpleNamespace(label="red", bbox=(140, 100, 40, 60), centroid=(159.5, 129.5))
    session.perception.objects.last_frame = SimpleNamespace(time=t, rgb=image, detections=[detection])


@pytest.fixture(scope="session")
def mind_stand_in():
    """The observer `stand_in_mind`, for tests that run their own session."""
    return stand_in_mind


@pytest.fixture(scope="session")
def stacking_record():
    """The bimanual scripted stacking (seed 3) recorded at 20 Hz, with its result."""
    recorder = RunRecorder("stacking", {"hands": "both", "seed": 3})
    recorder.finish(run_scripted_stacking("both", 3, echo=None, observers=[recorder]))
    return recorder.record


@pytest.fixture(scope="session")
def mind_record():
    """The first seconds of the attention run (tracker, seed 0) with the stand-in camera and states."""
    recorder = RunRecorder("attention", {"sensor": "tracker", "seed": 0})

    def stop(session) -> None:
        if session.ctx.time >= ATTENTION_UNTIL:
            raise StopRun

    with pytest.raises(StopRun):
        run_attention(attention_script(0), "tracker", 0, echo=None, observers=[stand_in_mind, recorder, stop])
    recorder.finish(None)
    return recorder.record
