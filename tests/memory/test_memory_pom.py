"""The Persistent Object Memory: objects enter through sensors, the body schema re-parents them."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage.kinematics.tasks import Position
from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.tree import WORLD
from tutelage.architecture.session import table_element
from tutelage.memory.pom import PersistentObjectMemory, TutorState, confidence, without_spin
from tutelage.scenarios.scene import attention_scene, stacking_scene


def _pose(x, y, z):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


@pytest.fixture()
def pom() -> PersistentObjectMemory:
    memory = PersistentObjectMemory(builtin_humanoid(), known_objects=stacking_scene(0).objects)
    q = memory.tree.q.copy()
    memory.set_joint_positions(q, 0.0)
    memory.observe("red", _pose(0.45, 0.2, 0.72), 0.0)
    memory.observe("green", _pose(0.45, -0.1, 0.72), 0.0)
    return memory


def test_objects_enter_only_when_sensed(pom: PersistentObjectMemory):
    fresh = PersistentObjectMemory(builtin_humanoid(), known_objects=stacking_scene(0).objects)
    assert fresh.objects == {}
    with pytest.raises(KeyError, match="no frame 'red' in the kinematic tree"):
        fresh.pose("red")
    with pytest.raises(KeyError, match="not among the known objects"):
        fresh.observe("teapot", np.eye(4), 0.0)
    np.testing.assert_allclose(pom.pose("red.top")[:3, 3], [0.45, 0.2, 0.72 + 0.08])


def test_attach_keeps_the_world_pose_and_moves_with_the_hand(pom: PersistentObjectMemory):
    before = pom.pose("red").copy()
    pom.attach("red", to="left")
    assert pom.tree.parent("red") == "l_grasp" and pom.holder("red") == "left"
    np.testing.assert_allclose(pom.pose("red"), before, atol=1e-12)
    q = pom.tree.q.copy()
    q[pom.robot.joint_index("l_elbow")] -= 0.3
    pom.set_joint_positions(q, 0.1)
    grasp = pom.pose("l_grasp")
    relative = np.linalg.inv(grasp) @ pom.pose("red")
    pom.set_joint_positions(pom.tree.q * 0.9, 0.2)
    np.testing.assert_allclose(np.linalg.inv(pom.pose("l_grasp")) @ pom.pose("red"), relative, atol=1e-12)


def test_release_onto_another_object_makes_it_a_child(pom: PersistentObjectMemory):
    pom.attach("red", to="left")
    pom.release("red", onto="green")
    assert pom.tree.parent("red") == "green" and pom.holder("red") is None
    green = pom.pose("green").copy()
    red = pom.pose("red").copy()
    for k in range(30):  # the tracker sees green moved; the filters settle on it
        pom.observe("green", green @ _pose(0.05, 0.0, 0.0), 1.0 + 0.01 * k)
    np.testing.assert_allclose(pom.pose("red")[:3, 3], red[:3, 3] + [0.05, 0, 0], atol=1e-5)


def test_what_rests_on_an_object_and_the_highest_point_of_all(pom: PersistentObjectMemory):
    red_height, green_height = (pom.description(n).proxy.corners()[:, 2].max() for n in ("red", "green"))
    assert pom.resting_on("green") == []
    assert pom.highest_point() == pytest.approx(0.72 + max(red_height, green_height))
    pom.attach("red", to="left")
    pom.release("red", onto="green")
    assert pom.resting_on("green") == ["red"] and pom.resting_on("red") == []
    for k in range(30):  # the tracker sees red put on top of green; the filters settle on it
        pom.observe("red", _pose(0.45, -0.1, 0.72 + green_height), 1.0 + 0.01 * k)
    assert pom.highest_point() == pytest.approx(0.72 + green_height + red_height, abs=1e-3)


def test_positions_are_filtered_median_then_low_pass(pom: PersistentObjectMemory):
    base = pom.pose("green")[:3, 3].copy()
    rng = np.random.default_rng(0)
    estimates = []
    for k in range(200):
        noisy = pom.pose("green").copy()
        noisy[:3, 3] = base + rng.normal(0.0, 0.003, 3)
        if k == 100:
            noisy[:3, 3] += [0.5, 0.0, 0.0]  # a single wild reading
        pom.observe("green", noisy, 1.0 + 0.01 * k)
        estimates.append(pom.pose("green")[:3, 3].copy())
    estimates = np.array(estimates)
    assert np.abs(estimates[100:103, 0] - base[0]).max() < 0.01, "the median rejects the outlier"
    assert np.std(estimates[20:100, 1]) < 0.5 * 0.003, "the low-pass halves the jitter"


def test_a_held_object_moves_with_the_body_schema_not_the_sensor(pom: PersistentObjectMemory):
    pom.attach("red", to="left")
    before = pom.pose("red").copy()
    pom.observe("red", before @ _pose(0.1, 0.0, 0.0), 5.0)
    np.testing.assert_allclose(pom.pose("red"), before)
    assert pom.confidence("red") > 0.99


def test_attach_errors_name_what_is_wrong(pom: PersistentObjectMemory):
    pom.attach("red", to="left")
    with pytest.raises(ValueError, match="cannot attach 'red' to the right hand: the left hand already holds it"):
        pom.attach("red", to="right")
    with pytest.raises(ValueError, match="cannot attach 'green' to the left hand: it already holds 'red'"):
        pom.attach("green", to="left")
    with pytest.raises(KeyError, match="robot has no hand 'middle'"):
        pom.attach("green", to="middle")
    with pytest.raises(KeyError, match="no object 'blue'"):
        pom.attach("blue", to="right")
    with pytest.raises(KeyError, match="no frame 'nowhere'"):
        pom.tree.add("x", "nowhere", np.eye(4))
    with pytest.raises(KeyError, match="no frame 'green.side'"):
        pom.tree.pose("green.side")


def _moving_joints(pom: PersistentObjectMemory, task: Position) -> set[str]:
    jac = task.jacobian(pom.tree)
    return {name for name, column in zip(pom.robot.joint_names, jac.T) if np.abs(column).max() > 1e-9}


def test_a_task_on_objects_moves_whatever_chain_carries_them(pom: PersistentObjectMemory):
    """Paper Fig. 8: L1 in the left hand, L2 on the table -> only the left arm; both held -> both arms."""
    task = Position("red.bottom", relative_to="green.top")
    left = set(pom.robot.description.hand("left").arm_joints)
    right = set(pom.robot.description.hand("right").arm_joints)
    assert _moving_joints(pom, task) == set()
    pom.attach("red", to="left")
    assert _moving_joints(pom, task) == left
    pom.attach("green", to="right")
    assert _moving_joints(pom, task) == left | right
    pom.release("red", onto="green")
    assert _moving_joints(pom, task) == set(), "red resting on green moves with it: no relative motion"
    pom.release("green", onto=WORLD)
    assert _moving_joints(pom, Position("green.top")) == set()


def test_confidence_follows_equation_1(pom: PersistentObjectMemory):
    assert confidence(0.0) > 0.999
    assert 0.99 < confidence(5.0) < 0.995
    assert confidence(7.5) == pytest.approx(0.5)
    assert confidence(10.0) < 0.01
    pom.set_joint_positions(pom.tree.q, 7.5)
    assert pom.confidence("red") == pytest.approx(0.5)
    pom.observe("red", pom.pose("red"), 7.5)
    assert pom.confidence("red") > 0.999


def _tutor_hand_at(pom: PersistentObjectMemory, right_hand, time: float) -> None:
    """The tutor model's estimate, with its right hand at `right_hand` (3,)."""
    parts = {part: np.zeros(3) for part in ("head", "left_hand", "left_shoulder", "right_shoulder")}
    pom.tutor = TutorState(time, np.zeros(0), np.eye(4), {**parts, "right_hand": np.asarray(right_hand, float)},
                           frozenset(parts))
    pom.set_joint_positions(pom.tree.q, time)


def test_an_object_covered_by_the_tutors_hand_moves_with_it_from_where_the_hand_grips():
    memory = PersistentObjectMemory(builtin_humanoid(), known_objects=stacking_scene(0).objects,
                                    static=[table_element(stacking_scene(0).table)])
    memory.observe("red", _pose(0.6, 0.1, 0.72), 0.0)
    path = [(0.6, 0.1, 0.86), (0.6, 0.1, 0.80), (0.61, 0.1, 0.78),  # coming down, covering red
            (0.61, 0.1, 0.83), (0.5, 0.0, 0.90), (0.45, -0.05, 0.78)]  # gripped at 0.78: up, across, down
    seen = []
    for k, hand in enumerate(path):
        _tutor_hand_at(memory, hand, 0.1 * (k + 1))
        memory.carried_by_tutor("red", "right", 0.1 * (k + 1))
        seen.append(memory.pose("red")[:3, 3].copy())
    assert memory.carrier("red") == "right"
    np.testing.assert_allclose(seen[:3], [[0.6, 0.1, 0.72]] * 3, atol=1e-12, err_msg="not lifted before the grip")
    np.testing.assert_allclose(seen[3], [0.6, 0.1, 0.77], atol=1e-12, err_msg="moves as the hand from the grip")
    np.testing.assert_allclose(seen[4], [0.49, 0.0, 0.84], atol=1e-12)
    np.testing.assert_allclose(seen[5], [0.44, -0.05, 0.72], atol=1e-12, err_msg="never into the table")
    assert memory.objects["red"].last_update == 0.0, "a prediction is no sensor update"
    memory.observe("red", _pose(0.45, -0.05, 0.72), 0.7)
    assert memory.carrier("red") is None
    np.testing.assert_allclose(memory.pose("red")[:3, 3], [0.45, -0.05, 0.72], atol=1e-12, err_msg="seen: the filter restarts")


def test_an_object_the_robot_holds_is_not_carried_by_the_tutor(pom: PersistentObjectMemory):
    pom.attach("red", "left")
    before = pom.pose("red").copy()
    _tutor_hand_at(pom, (0.45, 0.2, 0.80), 0.1)
    pom.carried_by_tutor("red", "right", 0.1)
    _tutor_hand_at(pom, (0.45, 0.2, 0.95), 0.2)
    pom.carried_by_tutor("red", "right", 0.2)
    assert pom.carrier("red") is None
    np.testing.assert_allclose(pom.pose("red"), before)


def test_an_axisymmetric_object_is_kept_without_spin_and_a_box_with_its_yaw():
    memory = PersistentObjectMemory(builtin_humanoid(), known_objects=attention_scene(0).objects)
    yawed = _pose(0.45, 0.2, 0.72)
    yawed[:3, :3] = Rotation.from_euler("z", 70, degrees=True).as_matrix()
    memory.observe("red", yawed, 0.0)
    memory.observe("blue", yawed, 0.0)
    np.testing.assert_allclose(memory.pose("red")[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(memory.pose("blue")[:3, :3], yawed[:3, :3])

    tilted = _pose(0.45, 0.2, 0.9)
    tilted[:3, :3] = (Rotation.from_euler("y", 130, degrees=True) * Rotation.from_euler("z", -40, degrees=True)).as_matrix()
    memory.observe("red", tilted, 1.0)
    kept = memory.pose("red")[:3, :3]
    np.testing.assert_allclose(kept[:, 2], tilted[:3, 2], atol=1e-12)  # its axis as observed
    np.testing.assert_allclose(kept, Rotation.from_euler("y", 130, degrees=True).as_matrix(), atol=1e-12)  # no spin


def _without_spin_by_rotvec(pose: np.ndarray) -> np.ndarray:
    """`without_spin` as it was: the turn as a rotation vector, made a matrix by scipy (the reference)."""
    z = pose[:3, 2]
    axis = np.cross([0.0, 0.0, 1.0], z)
    sin, cos = float(np.linalg.norm(axis)), float(z[2])
    turn = axis / sin * np.arctan2(sin, cos) if sin > 1e-12 else np.array([np.pi if cos < 0.0 else 0.0, 0.0, 0.0])
    out = pose.copy()
    out[:3, :3] = Rotation.from_rotvec(turn).as_matrix()
    return out


def test_without_spin_in_closed_form_is_the_rotation_vectors_turn():
    """On random rotations, near upright, near upside down and exactly either: the same matrix (to 1e-15), a
    rotation, its z axis the pose's, turned about a horizontal axis (no spin about the world's z)."""
    rng = np.random.default_rng(0)
    rotations = list(Rotation.random(500, random_state=1).as_matrix())
    for angle in (1e-9, 1e-6, 1e-3, np.pi - 1e-3, np.pi - 1e-6, np.pi - 1e-9):
        axis = rng.normal(size=3)
        rotations.append(Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)).as_matrix())
    rotations += [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), Rotation.from_euler("z", 2.0).as_matrix()]
    for rotation in rotations:
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = rotation, rng.normal(size=3)
        got, expected = without_spin(pose), _without_spin_by_rotvec(pose)
        np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-15)
        np.testing.assert_allclose(got[:3, :3] @ got[:3, :3].T, np.eye(3), atol=1e-12)
        if rotation[2, 2] > -1.0 + 1e-9:
            np.testing.assert_allclose(got[:3, 2], rotation[:, 2], atol=1e-12)
        np.testing.assert_array_equal(got[:3, 3], pose[:3, 3])
        assert abs(got[0, 1] - got[1, 0]) < 1e-12, "the turn's axis is horizontal"
