"""The tutor model: fitted to the sensed head and hands, holding an arm still while its hand is unseen."""

import numpy as np

from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.perception.tutor_model import TutorModel

DT = 0.01
HEAD = np.array([1.35, 0.0, 1.62])


def _fit(model: TutorModel, pom: PersistentObjectMemory, parts: dict, start: float, seconds: float) -> float:
    """Report `parts` (part -> world position (3,)) every control period for `seconds`; returns the time after."""
    t = start
    for _ in range(int(round(seconds / DT))):
        t += DT
        pom.observe_tutor(parts, t)
        model.update(t)
    return t


def test_the_model_follows_a_seen_hand_and_holds_an_unseen_one_where_it_was():
    pom = PersistentObjectMemory(builtin_humanoid(), known_objects={})
    model = TutorModel(pom, builtin_tutor(), DT)
    t = _fit(model, pom, {"head": HEAD}, 0.0, 0.1)
    right = pom.tutor.parts["right_hand"].copy()
    raised = HEAD + np.array([-0.15, -0.25, 0.15])
    t = _fit(model, pom, {"head": HEAD, "left_hand": raised, "right_hand": right}, t, 3.0)
    assert np.linalg.norm(pom.tutor.parts["left_hand"] - raised) < 0.03, "the model reaches the sensed hand"
    t = _fit(model, pom, {"head": HEAD, "right_hand": right}, t, 1.5)  # the left hand's marker is lost
    assert "left_hand" not in pom.tutor.seen
    assert np.linalg.norm(pom.tutor.parts["left_hand"] - raised) < 0.03, "an unseen arm holds its posture"
