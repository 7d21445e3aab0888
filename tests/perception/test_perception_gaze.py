"""The gaze point of eq. (2): saliency- and border-weighted, confident objects only, the tutor when waiting."""

import numpy as np
import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.memory.pom import PersistentObjectMemory, TutorState
from tutelage.perception.attention import Attention, GazeSettings
from tutelage.perception.saliency import Saliency
from tutelage.scenarios.scene import attention_scene


def _attention(positions: dict[str, tuple[float, float]], saliency: dict[str, float], now: float = 1.0):
    scene = attention_scene(0)
    pom = PersistentObjectMemory(builtin_humanoid(), scene.objects)
    for name, (x, y) in positions.items():
        pose = np.eye(4)
        pose[:3, 3] = [x, y, 0.72]
        pom.observe(name, pose, now)
    pom.set_joint_positions(pom.tree.q, now)
    sal = Saliency(pom)
    sal.values = dict(saliency)
    head = builtin_humanoid().head
    return pom, Attention(pom, sal, head.optical_frame, head.fovy_deg)


def _centre(pom, name):
    return pom.pose(name)[:3, 3] + [0.0, 0.0, 0.5 * pom.description(name).height]


def test_equation_2_with_border_weights():
    pom, attention = _attention({"red": (0.45, 0.15), "green": (0.45, -0.15)}, {"red": 0.6, "green": 0.2})
    gaze = attention.update()
    w = {n: attention.border_weight(_centre(pom, n)) for n in ("red", "green")}
    s = {"red": 0.6, "green": 0.2}
    expected = sum(_centre(pom, n) * s[n] * w[n] for n in w) / sum(s[n] * w[n] for n in w)
    np.testing.assert_allclose(gaze, expected)
    assert attention.target == "red"


def test_objects_near_the_border_weigh_more():
    pom, attention = _attention({"red": (0.45, 0.0)}, {"red": 0.5})
    camera = pom.pose("head_camera_optical")
    ahead = camera[:3, 3] + camera[:3, 2]
    aside = ahead + camera[:3, 0] * 0.9  # about 42 degrees to the right: near the border
    assert attention.border_weight(ahead) == 1.0
    assert attention.border_weight(aside) > 2.0


def test_only_confident_objects_count_and_nothing_salient_means_default():
    pom, attention = _attention({"red": (0.45, 0.15)}, {"red": 0.6}, now=0.0)
    pom.set_joint_positions(pom.tree.q, 9.0)  # red unseen for 9 s: confidence about 0.05
    gaze = attention.update()
    np.testing.assert_allclose(gaze, GazeSettings().default)
    assert attention.target == "default"


def test_waiting_for_the_tutor_looks_at_the_head():
    pom, attention = _attention({"red": (0.45, 0.15)}, {"red": 0.9})
    head = np.array([1.0, 0.0, 1.6])
    parts = {"head": head, "left_hand": head, "right_hand": head, "left_shoulder": head, "right_shoulder": head}
    pom.tutor = TutorState(1.0, np.zeros(19), np.eye(4), parts, frozenset(parts))
    attention.update()
    assert attention.target == "red"
    attention.waiting_for_tutor = True
    gaze = attention.update()
    assert attention.target == "tutor.head" and np.linalg.norm(gaze - head) < 0.05


@pytest.mark.parametrize("unseen, drawn", [(0.5, False), (3.0, True)])
def test_a_hand_no_sensor_reports_draws_the_gaze_after_a_second(unseen, drawn):
    """A still hand the camera lost (it sits below the view) is looked for where the model holds it."""
    pom, attention = _attention({"red": (0.45, 0.15)}, {"red": 0.1})
    head = np.array([1.0, 0.0, 1.6])
    hand = np.array([0.7, -0.3, 0.8])
    parts = {"head": head, "left_hand": head, "right_hand": hand, "left_shoulder": head, "right_shoulder": head}
    pom.observe_tutor({"head": head, "left_hand": head, "right_hand": hand}, 1.0)
    pom.observe_tutor({"head": head, "left_hand": head}, 1.0 + unseen)
    pom.tutor = TutorState(1.0 + unseen, np.zeros(19), np.eye(4), parts, frozenset({"head", "left_hand"}))
    pom.observe("red", pom.pose("red"), 1.0 + unseen)
    attention.update()
    assert (attention.target == "tutor.right_hand") == drawn


def _pointing_tutor(pom: PersistentObjectMemory, hand: np.ndarray, time: float) -> None:
    """A tutor whose right arm is stretched from its shoulder to `hand` (3,), held still."""
    shoulder = np.array([0.95, -0.2, 1.35])
    parts = {"head": np.array([1.0, 0.0, 1.6]), "left_hand": np.array([0.95, 0.25, 0.9]), "right_hand": hand,
             "left_shoulder": np.array([0.95, 0.2, 1.35]), "right_shoulder": shoulder}
    pom.tutor = TutorState(time, np.zeros(19), np.eye(4), parts, frozenset(parts))


@pytest.mark.parametrize("holding", [False, True])
def test_a_still_stretched_arm_points_unless_its_hand_holds_something(holding):
    """A bottle held still over a glass while it pours is not a point at what lies beyond."""
    pom, attention = _attention({"red": (0.45, 0.18), "green": (0.45, -0.18)}, {})
    green = pom.pose("green")[:3, 3] + [0.0, 0.0, 0.05]
    shoulder = np.array([0.95, -0.2, 1.35])
    hand = shoulder + 0.55 * (green - shoulder) / np.linalg.norm(green - shoulder)
    held = np.eye(4)
    held[:3, 3] = hand + [0.0, 0.028 + 0.01, -0.04]  # red's side touches the palm
    saliency = attention.saliency
    for k in range(11):
        now = 1.0 + 0.1 * k
        pom.observe("green", pom.pose("green"), now)
        pom.observe("red", held if holding else pom.pose("red"), now)
        _pointing_tutor(pom, hand, now)
        saliency.update(now)
    pointed = {name for _, name, cue in saliency.cues if cue == "pointed at"}
    assert pointed == (set() if holding else {"green"})


@pytest.mark.parametrize(("saliency", "drawn"), [(0.6, True), (0.2, False)])
def test_a_salient_object_out_of_view_is_looked_back_for_though_unseen_for_long(saliency, drawn):
    """Looking up at the tutor for long, the robot stops seeing the objects on the table; a
    salient one is looked back for where the memory holds it (one unseen in view draws nothing:
    `test_only_confident_objects_count_and_nothing_salient_means_default`)."""
    pom, attention = _attention({"red": (0.45, 0.15)}, {"red": saliency}, now=0.0)
    q = pom.tree.q.copy()
    q[pom.robot.joint_names.index(builtin_humanoid().head.tilt_joint)] = -0.3  # looking up at a tutor's head
    pom.set_joint_positions(q, 9.0)  # red unseen for 9 s: confidence about 0.05
    assert attention.off_centre(_centre(pom, "red")[None])[0] > 1.0, "red is out of view"
    gaze = attention.update()
    assert (attention.target == "red") == drawn
    np.testing.assert_allclose(gaze, _centre(pom, "red") if drawn else GazeSettings().default)
