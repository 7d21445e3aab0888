"""The gaze point of eq. (2): saliency- and border-weighted, confident objects only, the tutor when waiting."""

import numpy as np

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
