"""The motion tracker: noise, latency, dropouts and range, and the confidence of eq. (1)."""

import numpy as np
import pytest

from tutelage.architecture.session import table_element
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.memory.pom import PersistentObjectMemory, confidence
from tutelage.perception.motion_tracker import MotionTracker, TrackerSettings
from tutelage.scenarios.scene import stacking_scene
from tutelage.scenarios.world import World


def _setup(settings: TrackerSettings, tutor: bool = False):
    scene = stacking_scene(0)
    world = World(builtin_humanoid(), scene, tutor=builtin_tutor() if tutor else None)
    pom = PersistentObjectMemory(builtin_humanoid(), scene.objects, static=[table_element(scene.table)])
    return world, pom, MotionTracker(world, pom, settings, seed=1)


def _run(world: World, tracker: MotionTracker, seconds: float, each=None) -> None:
    end = world.time + seconds
    while world.time < end:
        world.step()
        tracker.sense()
        if each is not None:
            each()


def test_noise_has_the_set_spread():
    world, pom, tracker = _setup(TrackerSettings(position_noise=0.004, angle_noise=0.0, latency=0.0))
    readings = [tracker._read(world.time)[0]["red"][:3, 3] for _ in range(2000)]
    spread = np.std(np.array(readings), axis=0)
    np.testing.assert_allclose(spread, 0.004, rtol=0.1)


def test_latency_delays_what_reaches_the_memory():
    world, pom, tracker = _setup(TrackerSettings(latency=0.05, position_noise=0.0, angle_noise=0.0))
    world.step()
    tracker.sense()
    assert "red" not in pom.objects, "nothing arrives before the latency has passed"
    _run(world, tracker, 0.06)
    assert "red" in pom.objects
    assert world.time - pom.objects["red"].last_update == pytest.approx(0.05, abs=0.011)


def test_confidence_follows_equation_1_during_a_dropout():
    world, pom, tracker = _setup(TrackerSettings(latency=0.0))
    _run(world, tracker, 0.2)
    tracker._lost_until["red"] = world.time + 12.0  # the red marker is lost for 12 s
    start = world.time
    ages, values = [], []

    def watch():
        ages.append(world.time - start)
        values.append(pom.confidence("red"))

    _run(world, tracker, 11.0, watch)
    expected = [confidence(a) for a in ages]
    np.testing.assert_allclose(values, expected, atol=0.02)
    assert values[-1] < 0.05 and pom.confidence("green") > 0.99


def test_random_dropouts_lose_markers_for_their_duration():
    world, pom, tracker = _setup(TrackerSettings(latency=0.0, dropout_rate=0.5, dropout_duration=0.4))
    gaps = []
    last = {}

    def watch():
        for name, record in pom.objects.items():
            if name in last and record.last_update - last[name] > 0.05:
                gaps.append(record.last_update - last[name])
            last[name] = record.last_update

    _run(world, tracker, 20.0, watch)
    assert len(gaps) > 5 and np.median(gaps) == pytest.approx(0.4, abs=0.05)


def test_objects_outside_the_tracked_volume_are_missed():
    world, pom, tracker = _setup(TrackerSettings(latency=0.0))
    _run(world, tracker, 0.1)
    joint = world.model.joint("red:free")
    world.data.qpos[joint.qposadr[0] : joint.qposadr[0] + 3] = [0.9, 0.6, 0.3]  # under the table's far corner
    _run(world, tracker, 1.0)
    assert pom.unseen_for("red") == pytest.approx(1.0, abs=0.02)
    assert pom.unseen_for("green") == 0.0


def test_the_tutor_markers_reach_the_memory():
    world, pom, tracker = _setup(TrackerSettings(latency=0.0, position_noise=0.0), tutor=True)
    _run(world, tracker, 0.1)
    assert set(pom.tutor_percepts) == {"head", "left_hand", "right_hand"}
    np.testing.assert_allclose(pom.tutor_percepts["head"].position, world.tutor_site_pose("head_center").position)


def test_in_a_blackout_of_the_worlds_sensors_nothing_is_reported_until_it_ends():
    world, pom, tracker = _setup(TrackerSettings(latency=0.0), tutor=True)
    _run(world, tracker, 0.2)
    world.sensors_dark_until = world.time + 2.0
    seen = pom.objects["red"].last_update, pom.tutor_percepts["head"].time
    _run(world, tracker, 1.9)
    assert (pom.objects["red"].last_update, pom.tutor_percepts["head"].time) == seen
    _run(world, tracker, 0.2)
    assert world.time - pom.objects["red"].last_update < 0.02
