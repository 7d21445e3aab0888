"""The pouring's success is read from the simulator: grains in the glass, glass and bottle upright, bottle let go."""

import pytest

from tutelage.description.robot import builtin_humanoid
from tutelage.scenarios.scene import pouring_scene
from tutelage.scenarios.success import check_pouring
from tutelage.scenarios.world import World, grain_name


def _settled_world(grains_at_glass: int) -> World:
    """The pouring scene after 1 s, `grains_at_glass` of the bottle's 10 grains dropped into the glass."""
    world = World(builtin_humanoid(), pouring_scene(0))
    m, d = world.model, world.data
    glass = world.feature_point("glass", "top")
    for i in range(grains_at_glass):
        address = m.jnt_qposadr[m.body_jntadr[m.body(grain_name("bottle", i)).id]]
        d.qpos[address : address + 3] = glass + [0.0, 0.0, 0.02 + 0.02 * i]
    for _ in range(500):
        world.step()
    return world


def test_a_bottle_never_poured_is_no_success():
    outcome = check_pouring(_settled_world(0), "bottle", "glass")
    assert not outcome.success
    assert (outcome.grains_in_glass, outcome.grains_in_bottle, outcome.grains_spilled) == (0, 10, 0)
    assert outcome.bottle_on_table and not outcome.held and outcome.settled


@pytest.mark.parametrize("poured, success", [(9, True), (8, False)])
def test_nine_of_ten_grains_in_the_glass_is_a_success(poured, success):
    outcome = check_pouring(_settled_world(poured), "bottle", "glass")
    assert outcome.grains_in_glass == poured and outcome.grains_in_bottle == 10 - poured
    assert outcome.success is success


def test_only_a_bottle_that_held_grains_can_be_judged():
    with pytest.raises(ValueError, match="'glass' held no grains at the start"):
        check_pouring(_settled_world(0), "glass", "bottle")
