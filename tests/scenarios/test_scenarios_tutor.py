"""The scripted tutor: scripts are checked before they run, gestures really move objects."""

import numpy as np
import pytest

from tutelage.description.objects import bottle, glass
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.scenarios import gestures as g
from tutelage.scenarios.scene import Region, attention_scene, place, pouring_scene, stacking_scene
from tutelage.scenarios.tutor import ScriptedTutor, TutorError
from tutelage.scenarios.tutor_script import SHIPPED_SCRIPTS, ScriptError, TutorScript, load_script, script_from_dict
from tutelage.scenarios.world import World, grain_name

GOOD = """
[scene]
builtin = "attention"

[[steps]]
do = "tap"
object = "red"

[[steps]]
do = "pick_and_place"
object = "red"
onto = "green"

[[steps]]
do = "raise_hand"
hand = "both"
"""


def test_a_script_file_is_read(tmp_path):
    path = tmp_path / "teach.toml"
    path.write_text(GOOD)
    script = load_script(path, seed=0)
    assert [s.kind for s in script.steps] == ["tap", "pick_and_place", "raise_hand"]
    assert script.steps[1].onto == "green" and set(script.scene.objects) == {"red", "green", "blue"}


@pytest.mark.parametrize(
    "step, message",
    [
        ({"do": "tap", "object": "blu"}, r"step 1 \(tap\): field 'object': unknown object 'blu'"),
        ({"do": "taps", "object": "red"}, r"step 1: field 'do' must be one of"),
        ({"do": "raise_hand", "hand": "middle"}, r"step 1 \(raise_hand\): field 'hand' must be one of"),
        ({"do": "wait", "seconds": -1}, r"field 'seconds' must be a positive number"),
        ({"do": "show", "object": "red", "at": [0.4, 0.1]}, r"'red' is not hidden"),
        ({"do": "pick_and_place", "object": "red"}, r"give exactly one of 'onto'"),
        ({"do": "move", "object": "red", "to": [0.4]}, r"field 'to' must be \[x, y\]"),
        ({"do": "pour", "object": "red", "into": "green"}, r"'red' is a cylinder, not a container"),
        ({"do": "tap", "object": "red", "speed": 2}, r"unknown field 'speed'"),
        ({"do": "point"}, r"missing field\(s\) \['object'\]"),
    ],
)
def test_script_errors_name_the_step_and_field(step, message):
    with pytest.raises(ScriptError, match=message):
        script_from_dict({"scene": {"builtin": "attention"}, "steps": [step]}, seed=0, where="teach.toml")


def test_syntax_errors_name_the_file_and_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('[scene]\nbuiltin = "attention"\n[[steps]]\ndo = tap\n')
    with pytest.raises(ScriptError, match=r"broken.toml: not valid TOML: .*line 4"):
        load_script(path, seed=0)


def test_the_python_api_checks_too():
    with pytest.raises(ScriptError, match="hidden"):
        TutorScript(attention_scene(0), [g.Hide("blue"), g.Tap("blue")])


def _play(world: World, steps: list, seed: int = 0, limit: float = 40.0, linger: float = 1.0) -> ScriptedTutor:
    """Play `steps`, then let the tutor hold its last pose for `linger` seconds."""
    tutor = ScriptedTutor(world, steps, seed)
    while not tutor.done and world.time < limit:
        tutor.step(world.time)
        world.step()
    assert tutor.done
    end = world.time + linger
    while world.time < end:
        tutor.step(world.time)
        world.step()
    return tutor


def test_the_tutor_really_puts_one_object_on_another():
    world = World(builtin_humanoid(), stacking_scene(2), tutor=builtin_tutor())
    _play(world, [g.PickAndPlace("red", onto="green")])
    for _ in range(100):
        world.step()
    red, green_top = world.object_pose("red").position, world.feature_point("green", "top")
    assert np.hypot(*(red - green_top)[:2]) < 0.015 and abs(red[2] - green_top[2]) < 0.005
    assert world.in_contact("red", "green")


def test_hide_takes_an_object_off_the_table_and_show_brings_it_back():
    world = World(builtin_humanoid(), attention_scene(1), tutor=builtin_tutor())
    tutor = ScriptedTutor(world, [g.Hide("blue"), g.Wait(1.0), g.Show("blue", at=(0.47, 0.0))], seed=0)
    lowest = np.inf
    while not tutor.done and world.time < 30:
        tutor.step(world.time)
        world.step()
        lowest = min(lowest, world.object_pose("blue").position[2])
    assert lowest < world.scene.table.height - 0.06, "hidden below the table top"
    for _ in range(100):
        world.step()
    blue = world.object_pose("blue").position
    assert np.hypot(blue[0] - 0.47, blue[1]) < 0.02 and abs(blue[2] - world.scene.table.height) < 0.003
    assert tutor.timeline[0].gesture == {"gesture": "hide", "object": "blue"}


def test_demonstrations_vary_with_the_seed_and_repeat_with_it():
    def carry(seed: int) -> np.ndarray:
        world = World(builtin_humanoid(), stacking_scene(0), tutor=builtin_tutor())
        tutor = ScriptedTutor(world, [g.PickAndPlace("red", onto="green")], seed)
        path = []
        while not tutor.done and world.time < 20:
            tutor.step(world.time)
            world.step()
            path.append(world.object_pose("red").position.copy())
        return np.array(path)

    a, b, c = carry(3), carry(3), carry(4)
    np.testing.assert_array_equal(a, b)
    n = min(len(a), len(c))
    assert len(a) != len(c) or np.abs(a[:n] - c[:n]).max() > 0.01


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_the_tutor_pours_grains_from_the_bottle_into_the_glass(seed):
    """The pour is physically robust: 9 or more of the 10 grains land in the glass, which stays upright
    (benchmarks/tutor_pour.py: 10 of 10 for every seed 0-19)."""
    world = World(builtin_humanoid(), pouring_scene(seed), tutor=builtin_tutor())
    home, glass = world.object_pose("bottle").position.copy(), world.object_pose("glass").position.copy()
    tutor = ScriptedTutor(world, [g.Pour("bottle", into="glass")], seed)
    tilted = []
    while not tutor.done and world.time < 30:
        tutor.step(world.time)
        world.step()
        assert not world.in_contact("tutor_r_hand", "l_hand"), f"the tutor's hand touches the robot's at {world.time:.2f} s"
        rotation = world.object_pose("bottle").rotation
        tilt = np.degrees(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0)))
        offset = world.feature_point("bottle", "top") - world.feature_point("glass", "top")
        tilted.append((tilt, np.hypot(*offset[:2]), offset[2]))
    tilt, across, above = max(tilted)
    assert tilt > 100, "the bottle is tipped well past horizontal"
    assert across < 0.05 and 0.0 < above < 0.08, "its mouth is over the glass's rim"
    for _ in range(100):
        world.step()
    standing = world.object_pose("glass")
    assert standing.rotation[2, 2] > np.cos(np.radians(5)) and np.hypot(*(standing.position - glass)[:2]) < 0.01, "the glass stands where it stood"
    bottle = world.object_pose("bottle")
    assert bottle.rotation[2, 2] > np.cos(np.radians(5)) and np.hypot(*(bottle.position - home)[:2]) < 0.03
    assert world.grains_in("bottle") == 0 and world.grains_in("glass") >= 9, "9 or more of the 10 grains are in the glass"


def test_the_tutor_takes_a_low_glass_high_enough_that_its_hand_clears_the_table():
    """The pouring lesson's low glass is 7 cm tall: held at half its height, the level hand's
    8 cm wide edge would scrape the table and catch on it."""
    world = World(builtin_humanoid(), load_script(SHIPPED_SCRIPTS / "pouring.toml", 6).scene, tutor=builtin_tutor())
    tutor = ScriptedTutor(world, [g.Shake("low", seconds=1.0)], seed=6)
    lifted = 0.0
    while not tutor.done and world.time < 20:
        tutor.step(world.time)
        world.step()
        assert not world.in_contact("tutor_l_hand", "table"), f"the hand touches the table at {world.time:.2f} s"
        lifted = max(lifted, world.object_pose("low").position[2] - world.scene.table.height)
    assert lifted > 0.05, "the glass was taken up and shaken"


def test_the_tutor_passes_over_a_tall_object_in_its_way_and_leaves_a_tall_one_standing():
    """The way of the tutor's right hand to the bowl passes the 17 cm flask: it goes over it.
    Shaken itself, the slender flask is let go of, drawn back from and left standing."""
    flask, bowl = bottle("flask", radius=0.03, height=0.17), glass("bowl", radius=0.045, height=0.09)
    regions = {"flask": Region((0.46, 0.46), (0.42, 0.42)), "bowl": Region((0.28, 0.28), (0.22, 0.22))}
    world = World(builtin_humanoid(), place([flask, bowl], regions, 1, contents={"flask": 10}), tutor=builtin_tutor())
    tutor = ScriptedTutor(world, [g.Shake("bowl", seconds=1.0), g.Shake("flask", seconds=1.0)], seed=1)
    while not tutor.done and world.time < 40:
        tutor.step(world.time)
        world.step()
        if tutor.timeline[-1].index == 0:
            assert not world.in_contact("tutor_r_hand", "flask"), f"the hand hits the flask at {world.time:.2f} s"
    assert tutor.done
    for _ in range(250):
        world.step()
    assert world.object_pose("flask").rotation[2, 2] > np.cos(np.radians(5)), "the flask stands"
    assert world.grains_in("flask") == 10


def test_the_world_refills_a_container_for_the_next_demonstration_and_says_so():
    world = World(builtin_humanoid(), pouring_scene(0), tutor=builtin_tutor())
    m, d = world.model, world.data
    for i in range(10):  # the grains lie poured out on the table, in front of the glass
        address = m.jnt_qposadr[m.body_jntadr[m.body(grain_name("bottle", i)).id]]
        d.qpos[address : address + 3] = [0.35, -0.1 + 0.02 * i, world.scene.table.height + 0.01]
    said = []
    tutor = ScriptedTutor(world, [g.Refill("bottle"), g.Refill("glass")], 0, say=said.append)
    with pytest.raises(TutorError, match="step 2 \\(refill\\): 'glass' held no grains at the start"):
        while not tutor.done and world.time < 5:
            tutor.step(world.time)
            world.step()
            assert world.grains_in("bottle") in (0, 10)
    assert world.grains_in("bottle") == 10 and world.time > 1.0, "they settled inside during the first refill"
    assert said == ["(the world) bottle is refilled: 10 grains put back into it"]


def test_the_shipped_pouring_lesson_pours_five_times_with_the_world_refilling_after_each():
    script = load_script(SHIPPED_SCRIPTS / "pouring.toml", 0)
    kinds = [step.kind for step in script.steps]
    pours = [i for i, kind in enumerate(kinds) if kind == "pour"]
    refills = [i for i, kind in enumerate(kinds) if kind == "refill"]
    assert len(pours) == len(refills) == kinds.count("raise_hand") == 5
    assert all(pour < refill < after for pour, refill, after in zip(pours, refills, pours[1:] + [len(kinds)]))
    assert script.scene.contents == {"bottle": 10}


def test_a_gesture_added_after_the_script_is_over_is_played():
    world = World(builtin_humanoid(), stacking_scene(0), tutor=builtin_tutor())
    tutor = _play(world, [g.Wait(0.2)], linger=0.1)
    tutor.add(g.Wait(0.3))
    assert not tutor.done
    while not tutor.done:
        tutor.step(world.time)
        world.step()
    assert [record.gesture["gesture"] for record in tutor.timeline] == ["wait", "wait"]
    assert tutor.timeline[1].end - tutor.timeline[1].start == pytest.approx(0.3, abs=0.011)
