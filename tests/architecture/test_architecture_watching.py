"""Watching for an instruction: the tutor kept in view, and looked at when a hand goes up away from the objects."""

import numpy as np
import pytest

from tutelage.architecture.interactive import WatchingTheTutor
from tutelage.architecture.session import table_element
from tutelage.description.robot import builtin_humanoid
from tutelage.memory.pom import PersistentObjectMemory, TutorState
from tutelage.perception.attention import Attention
from tutelage.perception.saliency import Saliency
from tutelage.scenarios.scene import stacking_scene
from tutelage.sequencing.primitive import RobotContext, Status

SHOULDER_Z = 1.35


def _memory(left_hand, red_z: float, left_seen: bool = True) -> PersistentObjectMemory:
    scene = stacking_scene(0)
    pom = PersistentObjectMemory(builtin_humanoid(), known_objects=scene.objects, static=[table_element(scene.table)])
    pom.set_joint_positions(pom.tree.q, 0.0)
    red = np.eye(4)
    red[:3, 3] = [0.6, 0.1, red_z]
    pom.observe("red", red, 0.0)
    parts = {"head": np.array([0.95, 0.0, 1.55]), "right_hand": np.array([0.95, -0.25, 0.68]),
             "left_shoulder": np.array([0.95, 0.2, SHOULDER_Z]), "right_shoulder": np.array([0.95, -0.2, SHOULDER_Z]),
             "left_hand": np.asarray(left_hand, float)}
    seen = frozenset(parts) if left_seen else frozenset(parts) - {"left_hand"}
    pom.tutor = TutorState(0.0, np.zeros(0), np.eye(4), parts, seen)
    return pom


@pytest.mark.parametrize(("left_hand", "red_z", "expecting", "left_seen", "looks"), [
    ((0.95, 0.25, 1.10), 0.72, True, True, True),    # going up beside the tutor: a posture is coming
    ((0.95, 0.25, 0.68), 0.72, True, True, False),   # at rest
    ((0.60, 0.10, 1.00), 0.90, True, True, False),   # up, but at red: lifting it
    ((0.95, 0.25, 1.10), 0.72, False, True, False),  # nothing learned: no instruction to expect
    ((0.95, 0.25, 1.10), 0.72, True, False, False),  # lost: only the tutor model holds it up there
])
def test_the_robot_looks_at_the_tutor_when_a_hand_goes_up_away_from_the_objects(
        left_hand, red_z, expecting, left_seen, looks):
    pom = _memory(left_hand, red_z, left_seen)
    attention = Attention(pom, Saliency(pom), builtin_humanoid().head.optical_frame, 80.0)
    looked = []
    watching = WatchingTheTutor(attention, looked.append, lambda: expecting)
    ctx = RobotContext(pom, None, None, None)
    watching.start(ctx)
    assert watching.tick(ctx) is Status.RUNNING
    assert looked == ["attention"]
    assert (attention.expecting_tutor, attention.waiting_for_tutor) == (expecting, looks)
    watching.stop(ctx)
    assert not attention.expecting_tutor and not attention.waiting_for_tutor
