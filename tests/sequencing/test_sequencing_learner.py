"""The skill learner: one confirmed demonstration at a time, with its reasons to ask for more."""

import numpy as np
import pytest

from tutelage.architecture.session import table_element
from tutelage.description.objects import box
from tutelage.description.robot import builtin_humanoid
from tutelage.learning import synthetic
from tutelage.learning.demonstration import Demonstration, ObjectTrack
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.memory.short_term import ShortTermMemory
from tutelage.scenarios.scene import Table, stacking_scene
from tutelage.sequencing.learner import (
    NotADemonstration,
    SkillLearner,
    demonstration_from_memory,
    mirror_space,
    support_gap_at,
)

ROBOT = builtin_humanoid()

STACKING_PAIR = {"L1.bottom@L2.top", "L2.top@L1.bottom"}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stacking_demonstrations_one_by_one_select_the_stacking_pair(seed):
    learner = SkillLearner("stacking", seed=seed)
    reports = [learner.remember(d) for d in synthetic.stacking_demonstrations(5, np.random.default_rng(seed))]
    assert reports[0].skill is None and reports[0].ranking == {} and "only 1 demonstration" in reports[0].request
    assert all(r.skill is not None and np.isfinite(r.metric) for r in reports[1:])
    assert reports[-1].skill.task_space in STACKING_PAIR
    assert set(list(reports[-1].ranking)[:2]) == STACKING_PAIR
    assert len(reports[-1].skill.demonstrations) == 5
    assert reports[-1].request is None


def test_a_skill_kept_in_its_space_is_updated_not_relearned():
    learner = SkillLearner("stacking")
    reports = [learner.remember(d) for d in synthetic.stacking_demonstrations(4, np.random.default_rng(3))]
    spaces = [r.skill.task_space for r in reports[1:]]
    for previous, report, space in zip(spaces, reports[2:], spaces[1:]):
        assert report.relearned == (space != previous)


def test_it_keeps_only_the_last_demonstrations_and_counts_them_all():
    learner = SkillLearner("stacking", kept=3)
    demonstrations = synthetic.stacking_demonstrations(5, np.random.default_rng(4))
    reports = [learner.remember(d) for d in demonstrations]
    assert list(learner.demonstrations) == demonstrations[-3:]
    assert [r.count for r in reports] == [1, 2, 3, 4, 5] and learner.remembered == 5
    with pytest.raises(ValueError, match="at least 3"):
        SkillLearner("stacking", kept=2)


def test_a_forced_space_learns_from_the_first_demonstration():
    learner = SkillLearner("stacking", task_space="L1.center@L2.center")
    report = learner.remember(synthetic.stacking_demonstrations(1, np.random.default_rng(0))[0])
    assert report.skill.task_space == "L1.center@L2.center" and report.ranking == {}


def test_mirror_of_a_space():
    assert mirror_space("L1.bottom@L2.top") == "L2.top@L1.bottom"
    with pytest.raises(ValueError):
        SkillLearner("x", task_space="L1.side@L2.top")


@pytest.mark.parametrize("begin, end, verdict", [
    ((0.45, 0.2, 0.0), (0.45, -0.10, 0.10), "stacked"),  # from the table onto green's top (green is 10 cm tall)
    ((0.45, 0.2, 0.0), (0.45, 0.05, 0.0), "beside"),  # onto the table: a bad demonstration, but a demonstration
    ((0.45, 0.2, 0.0), (0.45, -0.10, 0.15), "ended in the air"),  # held 5 cm above green, as at the turn of a shake
    ((0.45, 0.2, 0.05), (0.45, -0.10, 0.10), "began in the air"),  # from mid-shake, 5 cm up, onto green
])
def test_a_demonstration_starts_and_ends_with_the_moved_object_standing_on_something(begin, end, verdict):
    table = Table()
    pom = PersistentObjectMemory(ROBOT, known_objects=stacking_scene(0).objects, static=[table_element(table)])
    memory = ShortTermMemory()
    start, stop = np.array(begin), np.array(end)
    for k in range(150):  # 2 s of carrying, then 1 s holding still (the filters settle)
        s = min(k / 100, 1.0)
        where = start + s * (stop - start) + [0.0, 0.0, 0.08 * np.sin(np.pi * s)]
        t = 0.02 * k
        pom.set_joint_positions(pom.tree.q, t)
        pom.observe("red", pose_at(*where[:2], table.height + where[2]), t)
        pom.observe("green", pose_at(0.45, -0.10, table.height), t)
        pom.bind({"L1": "red", "L2": "green"})
        memory.record(pom)
    if verdict.endswith("in the air"):
        with pytest.raises(NotADemonstration, match=f"d: red {verdict}, 5.0 cm from anything it could stand on"):
            demonstration_from_memory(memory, pom, 0.0, 2.98, "red", "d")
    else:
        assert demonstration_from_memory(memory, pom, 0.0, 2.98, "red", "d").label == "d"


def test_the_window_reaches_back_to_where_the_object_last_stood():
    pom, memory = _carry(steep=True)
    with pytest.raises(NotADemonstration, match="began in the air"):
        demonstration_from_memory(memory, pom, 2.5, 3.98, "red", "d")  # 1.5 s after it stood: beyond LOOK_BACK
    demonstration = demonstration_from_memory(memory, pom, 1.4, 3.98, "red", "d")  # the segment began mid-lift
    assert 1.0 <= demonstration.times[0] < 1.1  # the last snapshot standing on the table (the filter lags a little)


@pytest.mark.parametrize("turn, verdict", [(0.0, "never turned more than 0 deg"), (np.pi / 2, None)])
def test_a_demonstration_that_ends_where_it_began_counts_only_if_it_turned_the_object(turn, verdict):
    pom, memory = _carry(back=True, turn=turn)  # a shake, or a pour that puts the bottle back
    if verdict is None:
        assert demonstration_from_memory(memory, pom, 1.0, 5.98, "red", "d").label == "d"
    else:
        with pytest.raises(NotADemonstration, match=verdict):
            demonstration_from_memory(memory, pom, 1.0, 5.98, "red", "d")


def test_a_shake_is_no_demonstration_though_the_seen_yaw_of_the_object_beside_wobbles():
    """Green 30 cm away, seen turned by 15 deg, would swing a red that stood still 8 cm about it."""
    pom, memory = _carry(back=True, green_yaw=np.radians(15.0))
    with pytest.raises(NotADemonstration, match=r"red ended 0\.[0-9] cm from where it began"):
        demonstration_from_memory(memory, pom, 1.0, 5.98, "red", "d")


def test_a_shake_whose_lift_the_sensors_missed_is_no_demonstration():
    pom, memory = _carry(back=True, lost=(0.95, 1.6))  # the marker is lost as the shake lifts red 7 cm
    with pytest.raises(NotADemonstration, match=r"red ended [0-2]\.[0-9] cm from where it began"):
        # the segment shows only once red is seen again; the pose the POM held meanwhile is not a rest
        demonstration_from_memory(memory, pom, 1.65, 5.98, "red", "d")


def test_an_object_knocked_over_lies_on_the_table_it_is_not_in_the_air():
    table = Table()
    pom = PersistentObjectMemory(ROBOT, known_objects=stacking_scene(0).objects, static=[table_element(table)])
    lying = pose_at(0.45, 0.2, table.height + 0.028)  # red (radius 2.8 cm) on its side
    lying[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    upright_above = pose_at(0.45, 0.2, table.height + 0.028)
    pom.observe("red", upright_above, 0.0)
    assert support_gap_at(pom, "red", {"red": lying}) == pytest.approx(0.0, abs=0.002)  # the proxy's margin
    assert support_gap_at(pom, "red", {"red": upright_above}) == pytest.approx(0.028, abs=0.002)


def _carry(steep: bool = False, back: bool = False, turn: float = 0.0,
           lost: tuple[float, float] = (np.inf, np.inf), green_yaw: float = 0.0,
           ) -> tuple[PersistentObjectMemory, ShortTermMemory]:
    """1 s standing on the table, then red goes up and over onto green in 2 s (or out and back in 4 s), 1 s still.

    `steep`: it leaves the table steeply, 4.6 cm up after 0.1 s (as a hand's correlation
    with it rises only then). With `back` it ends where it stood, turned by `turn` [rad]
    about x halfway. Red's marker is lost from `lost[0]` to `lost[1]` [s]. Green, still,
    is seen turned about z by up to `green_yaw` [rad] as time goes on (a camera's wobbling yaw);
    then it is a box, whose yaw the memory keeps (a cylinder's spin it drops).
    """
    table = Table()
    objects = dict(stacking_scene(0).objects)
    if green_yaw:
        objects["green"] = box("green", (0.07, 0.07, 0.1), rgba=(0.1, 0.7, 0.2, 1.0))
    pom = PersistentObjectMemory(ROBOT, known_objects=objects, static=[table_element(table)])
    memory = ShortTermMemory()
    start, stop = np.array([0.45, 0.2, 0.0]), np.array([0.45, -0.10, 0.10])
    duration = 4.0 if back else 2.0
    for k in range(int((1.0 + duration + 1.0) * 50)):
        t = 0.02 * k
        s = min(max(t - 1.0, 0.0) / duration, 1.0)
        if back:
            where = start + [0.0, -0.15 * np.sin(np.pi * s), 0.15 * np.sin(np.pi * s)]
        else:
            where = start + s * (stop - start) + [0.0, 0.0, 0.08 * np.sin(np.pi * s) ** (0.3 if steep else 1.0)]
        pose = pose_at(*where[:2], table.height + where[2])
        angle = turn * np.sin(np.pi * s)
        pose[:3, :3] = [[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]]
        pom.set_joint_positions(pom.tree.q, t)
        if lost[0] <= t < lost[1]:
            pom.missed("red", t)
        else:
            pom.observe("red", pose, t)
        green = pose_at(0.45, -0.10, table.height)
        yaw = green_yaw * t / 6.0
        green[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
        pom.observe("green", green, t)
        pom.bind({"L1": "red", "L2": "green"})
        memory.record(pom)
    return pom, memory


def pose_at(x: float, y: float, z: float) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = [x, y, z]
    return pose


def test_an_object_tipped_over_another_does_not_stand_on_it():
    """A bottle tipped 100 degrees just above a glass's rim is pouring: it is in the air, not put down."""
    table = Table()
    pom = PersistentObjectMemory(ROBOT, known_objects=stacking_scene(0).objects, static=[table_element(table)])
    green = pose_at(0.45, -0.10, table.height)  # 10 cm tall, its top at table + 0.10
    tipped = pose_at(0.45, -0.10, table.height + 0.10 + 0.035)  # red's side 0.7 cm above green's top
    angle = np.radians(100.0)
    tipped[:3, :3] = [[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]]
    upright = pose_at(0.45, -0.10, table.height + 0.107)
    pom.observe("red", upright, 0.0)
    pom.observe("green", green, 0.0)
    assert support_gap_at(pom, "red", {"red": upright, "green": green}) == pytest.approx(0.007, abs=1e-6)
    assert support_gap_at(pom, "red", {"red": tipped, "green": green}) > 0.09  # the table, far below


@pytest.mark.parametrize("seed", [0, 1])
def test_pours_that_agree_while_pouring_need_no_more_though_each_ends_where_its_bottle_stood(seed):
    learner = SkillLearner("pouring", include_angle=True, seed=seed)
    reports = [learner.remember(d) for d in synthetic.pouring_demonstrations(5, np.random.default_rng(seed))]
    assert reports[-1].skill.task_space in {"L1.top@L2.top", "L2.top@L1.top"}
    assert reports[-1].request is None


def test_demonstrations_that_agree_nowhere_ask_for_more():
    demonstrations = synthetic.stacking_demonstrations(4, np.random.default_rng(4))
    scattered = []
    for k, d in enumerate(demonstrations):  # each put down 3 cm further along y than the one before
        l1 = ObjectTrack(d.l1.positions + [0.0, 0.03 * k, 0.0], d.l1.rotations, d.l1.feature_points)
        scattered.append(Demonstration(d.times, l1, d.l2, d.label))
    learner = SkillLearner("stacking", task_space="L1.bottom@L2.top")
    reports = [learner.remember(d) for d in scattered]
    assert "agree nowhere closer than" in reports[-1].request
