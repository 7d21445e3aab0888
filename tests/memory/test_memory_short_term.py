"""The short-term memory keeps the POM's state over a horizon, queried by time window."""

import numpy as np
import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.memory.short_term import ShortTermMemory
from tutelage.scenarios.scene import stacking_scene


def test_window_returns_the_recorded_trajectory_and_forgets_beyond_the_horizon():
    pom = PersistentObjectMemory(builtin_humanoid(), stacking_scene(0).objects)
    memory = ShortTermMemory(horizon=2.0, rate=50.0)
    for k in range(400):  # 4 s at 100 Hz; red moves along x at 0.1 m/s
        t = 0.01 * k
        pose = np.eye(4)
        pose[:3, 3] = [0.4 + 0.1 * t, 0.2, 0.72]
        pom.set_joint_positions(pom.tree.q, t)
        pom.observe("red", pose, t)
        memory.record(pom)
    window = memory.window(3.0, 3.5)
    assert window.times[0] == pytest.approx(3.0) and len(window.times) == 26
    expected = 0.4 + 0.1 * window.times - 0.1 * 0.04  # the filters lag the truth by about 40 ms
    np.testing.assert_allclose(window.positions["red"][:, 0], expected, atol=2e-3)
    assert window.rotations["red"].shape == (26, 3, 3) and window.q.shape == (26, 16)
    with pytest.raises(ValueError, match="no snapshot between 0.50 s and 1.00 s"):
        memory.window(0.5, 1.0)


def test_a_lost_markers_gap_is_marked_unsensed_and_bridged_between_sightings():
    pom = PersistentObjectMemory(builtin_humanoid(), stacking_scene(0).objects)
    memory = ShortTermMemory(rate=50.0)
    for k in range(300):  # 3 s at 100 Hz; red moves along x at 0.1 m/s, its marker lost 1.0-1.8 s
        t = 0.01 * k
        pose = np.eye(4)
        pose[:3, 3] = [0.4 + 0.1 * t, 0.2, 0.72]
        pom.set_joint_positions(pom.tree.q, t)
        if not 1.0 <= t < 1.8:
            pom.observe("red", pose, t)
        else:
            pom.missed("red", t)
        memory.record(pom)
    window = memory.window(0.5, 2.5)
    unsensed = window.times[~window.sensed["red"]]
    assert unsensed.min() == pytest.approx(1.0 + 0.25, abs=0.03) and unsensed.max() < 1.8, \
        "a held pose counts as sensed for SENSED_WITHIN, then not until the marker is back"
    bridged, rotations = window.bridged("red")
    gap = ~window.sensed["red"]
    assert np.ptp(window.positions["red"][gap, 0]) == pytest.approx(0.0), "the POM holds the last pose meanwhile"
    held = window.times - window.updated["red"] > 1e-9  # the gap, and the held samples just before it
    np.testing.assert_allclose(bridged[held, 0], 0.4 + 0.1 * window.times[held] - 0.1 * 0.04, atol=0.005)
    np.testing.assert_allclose(bridged[~held], window.positions["red"][~held])
    np.testing.assert_allclose(rotations, np.broadcast_to(np.eye(3), rotations.shape), atol=1e-9)
    with pytest.raises(ValueError, match="green was never sensed"):
        window.bridged("green")
    inside = memory.window(1.4, 2.5)  # it begins in the gap: bridged from the sighting before it
    gap = ~inside.sensed["red"]
    assert gap[0]
    np.testing.assert_allclose(inside.bridged("red")[0][gap, 0], 0.4 + 0.1 * inside.times[gap] - 0.1 * 0.04, atol=0.005)


def test_a_snapshot_holds_read_only_rows_and_shares_what_did_not_change():
    pom = PersistentObjectMemory(builtin_humanoid(), stacking_scene(0).objects)
    memory = ShortTermMemory(rate=50.0)
    pose = np.eye(4)
    for k, x in enumerate([0.4, 0.5]):
        pose[:3, 3] = [x, 0.2, 0.72]
        pom.set_joint_positions(pom.tree.q, 0.02 * k)
        pom.observe("red", pose, 0.02 * k)
        memory.record(pom)
    first, second = memory.snapshots
    np.testing.assert_allclose(second.objects["red"], pom.pose("red"))
    assert first.objects["red"][0, 3] < second.objects["red"][0, 3], "each snapshot has its own poses"
    assert set(second.objects) == set(pom.objects) and second.updated["red"] == pytest.approx(0.02)
    assert second.linked is first.linked and second.sensed is first.sensed
    with pytest.raises(ValueError, match="read-only"):
        second.objects["red"][0, 3] = 0.0
