"""Saliency, linked objects, postures and the tutor model in sessions with the scripted tutor (tracker)."""

import numpy as np
import pytest

from tutelage.architecture.session import Session
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import attention_scene, stacking_scene


SENSORS = ["tracker", "camera"]


def _session(scene, steps, seed=0, sensor="tracker") -> Session:
    session = Session(builtin_humanoid(), scene, echo=None, tutor=builtin_tutor(), gestures=steps, seed=seed, sensor=sensor)
    session.follow_attention()
    return session


def _play(session: Session, each=None, greeting: float = 1.5) -> None:
    """Play the script; the robot first looks at the tutor for `greeting` seconds (and so finds the tutor)."""
    waiting = session.attention.waiting_for_tutor
    session.attention.waiting_for_tutor = True
    while not session.tutor.done:
        if session.world.time >= greeting and greeting >= 0:
            session.attention.waiting_for_tutor, greeting = waiting, -1.0
        session.tick()
        if each is not None:
            each(session)


def _end(session: Session, kind: str) -> float:
    return next(r.end for r in session.tutor.timeline if r.gesture["gesture"] == kind)


@pytest.mark.parametrize("sensor", SENSORS)
def test_a_tap_makes_red_L1_and_the_other_object_L2(sensor):
    session = _session(stacking_scene(1), [g.Wait(1.5), g.Tap("red"), g.Wait(1.0)], sensor=sensor)
    _play(session)
    assert session.pom.linked == {"L1": "red", "L2": "green"}
    assert session.perception.saliency.values["red"] > session.perception.saliency.values["green"] + 0.1
    cues = {cue for _, name, cue in session.perception.saliency.cues if name == "red"}
    assert cues & {"tapped", "moved by the tutor"}, "the tap is what made red salient"


@pytest.mark.parametrize("sensor", SENSORS)
def test_shaking_longer_takes_L1_and_hiding_and_showing_rebind(sensor):
    steps = [g.Wait(1.5), g.Tap("red"), g.Wait(1.0), g.Shake("blue", seconds=3.0), g.Wait(1.0),
             g.Hide("blue"), g.Wait(3.0), g.Show("blue", at=(0.48, 0.0)), g.Wait(2.0)]
    session = _session(attention_scene(2), steps, seed=2, sensor=sensor)
    linked = []
    _play(session, lambda s: linked.append((s.world.time, dict(s.pom.linked), s.pom.unseen_for("blue"))))

    def at(t):
        return min(linked, key=lambda e: abs(e[0] - t))[1]

    assert at(_end(session, "shake") + 0.5) == {"L1": "blue", "L2": "red"}
    hide_end = _end(session, "hide")
    rebound = next(t for t, bound, _ in linked if t > hide_end and bound["L1"] != "blue")
    assert rebound - hide_end < 3.0, "hiding L1 rebinds the linked objects within 3 s"
    show = next(r for r in session.tutor.timeline if r.gesture["gesture"] == "show")
    seen_again = next(t for t, _, unseen in linked if t > show.start and unseen == 0.0)
    assert at(seen_again)["L1"] != "blue", "seen again, it is not salient yet"
    assert at(show.end + 1.0)["L1"] == "blue", "moved by the tutor, it becomes salient again"


@pytest.mark.parametrize("sensor", SENSORS)
def test_postures_fire_once_per_raise_and_never_during_demonstrations(sensor):
    steps = [g.Wait(1.5)]
    for k in range(2):
        steps += [g.PickAndPlace("red", onto="green"), g.Wait(0.5), g.Move("red", to=(0.45, 0.2 - 0.04 * k))]
    steps += [g.RaiseHand("left"), g.Wait(1.0), g.LowerHands(), g.RaiseHand("right"), g.Wait(1.0), g.LowerHands(),
              g.RaiseHand("both"), g.Wait(1.0), g.LowerHands(), g.Wait(1.0)]
    session = _session(stacking_scene(3), steps, seed=3, sensor=sensor)
    demonstrations = steps.index(steps[-10])  # the raises start after the demonstrations

    def look(s):  # the robot waits for the tutor's answer once the demonstrations are over
        s.attention.waiting_for_tutor = s.tutor.current is not None and s.tutor.current.index >= demonstrations

    _play(session, look)
    events = session.postures
    assert [p for _, p in events] == ["left_hand_raised", "right_hand_raised", "both_hands_raised"]
    raises = [r for r in session.tutor.timeline if r.gesture["gesture"] in ("raise_hand", "wait")]
    for t, _ in events:
        assert any(r.start <= t <= r.end + 0.5 for r in raises), f"event at {t:.2f} s outside a raise"


def test_the_tutor_model_follows_the_tutor_and_filters_lost_hands():
    session = _session(attention_scene(0), [g.Wait(0.5), g.Point("green"), g.Tap("red")], seed=0)
    errors, speeds, previous = [], [], None

    def watch(s):
        nonlocal previous
        truth = s.world.tutor_site_pose("r_palm").position
        model = s.pom.tutor.parts["right_hand"]
        if 2.0 < s.world.time < 3.0:  # the right hand's marker is lost for a second
            s.pom.tutor_percepts.pop("right_hand", None)
            if previous is not None:
                speeds.append(np.linalg.norm(model - previous) / 0.01)
        else:
            errors.append(np.linalg.norm(model - truth))
        previous = model.copy()

    _play(session, watch)
    assert np.median(errors) < 0.02 and np.percentile(errors, 95) < 0.12
    assert max(speeds) < 2.0, "while lost, the model's hand moves no faster than a human arm"
    head = session.pom.pose("tutor.head")[:3, 3]
    np.testing.assert_allclose(head, session.world.tutor_site_pose("head_center").position, atol=0.05)


@pytest.mark.parametrize("waiting, target", [(False, "object"), (True, "tutor.head")])
def test_the_gaze_follows_saliency_or_the_tutor_when_waiting(waiting, target):
    session = _session(stacking_scene(0), [g.Wait(0.5), g.Tap("red"), g.Wait(1.0)])
    session.attention.waiting_for_tutor = waiting
    _play(session)
    expected = "red" if target == "object" else target
    assert session.attention.target == expected
    camera = session.pom.pose("head_camera_optical")
    point = session.attention.gaze_point - camera[:3, 3]
    angle = np.degrees(np.arccos(point @ camera[:3, 2] / np.linalg.norm(point)))
    assert angle < 5.0, "the head has turned the camera to the gaze point"


def _looking_away(session: Session, pan: float) -> None:
    """Start with the head turned `pan` rad to the side (the controller's command too)."""
    joint = session.pom.robot.joint_index("head_pan")
    world = session.world
    world.data.qpos[world.robot_servos.qpos[joint]] = pan
    world.data.ctrl[world.robot_servos.ctrl[joint]] = pan
    commanded = session.controller.q.copy()
    commanded[joint] = pan
    session.controller.q = commanded
    session.sense()


@pytest.mark.parametrize("attend", [True, False])
def test_the_head_camera_keeps_the_salient_objects_in_view(attend: bool):
    """With the camera as the sensor, the gaze of eq. (2) brings L1 and L2 into the image and keeps them there."""
    steps = [g.Wait(1.5), g.Tap("red"), g.Wait(1.0), g.Point("green", seconds=2.5), g.Wait(2.0)]
    session = Session(builtin_humanoid(), attention_scene(3), echo=None, tutor=builtin_tutor(), gestures=steps,
                      sensor="camera", seed=3)
    _looking_away(session, 1.3)
    if attend:
        session.follow_attention()
    camera = session.perception.objects
    in_view, frames = 0, 0
    while not session.tutor.done:
        session.attention.waiting_for_tutor = session.world.time < 1.5
        session.tick()
        frame = camera.last_frame
        if frame is None or frame.time != session.world.time or session.world.time < 3.0:
            continue
        frames += 1
        in_view += all(name in frame.objects() for name in ("red", "green"))
    assert frames > 30
    assert (in_view / frames > 0.9) == attend
