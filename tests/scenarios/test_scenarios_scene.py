"""Scene and object descriptions: seeded placements, catalogue objects, clear errors."""

import numpy as np
import pytest

from tutelage.description.objects import bottle, candle, candle_holder, glass, object_from_dict
from tutelage.description.robot import builtin_humanoid
from tutelage.scenarios.scene import Region, place, scene_from_dict, stacking_scene
from tutelage.scenarios.world import World


def test_same_seed_same_scene_other_seed_other_scene():
    a, b, c = stacking_scene(4), stacking_scene(4), stacking_scene(5)
    assert a.placements == b.placements
    assert a.placements != c.placements


def test_candle_holder_top_is_not_above_its_centre():
    holder = candle_holder()
    top, center = holder.feature_point("top"), holder.feature_point("center")
    assert np.hypot(*(top - center)[:2]) > 0.03


def test_containers_are_hollow_with_many_geoms():
    for container in (glass(), bottle()):
        assert container.container and len(container.parts) > 10
        # Nothing solid on the axis between the floor and the top: the inside is empty.
        for part in container.parts[1:]:
            assert np.hypot(*part.pos[:2]) > 0.01


def test_grains_rest_inside_their_containers_and_are_counted_there():
    regions = {"glass": Region((0.5, 0.5), (0.0, 0.0)), "bottle": Region((0.42, 0.42), (0.2, 0.2))}
    scene = place([glass("glass"), bottle("bottle")], regions, seed=0, contents={"glass": 6, "bottle": 8})
    world = World(builtin_humanoid(), scene)
    for _ in range(200):
        world.step()
    assert world.grains_in("glass") == 6 and world.grains_in("bottle") == 8
    assert np.all(world.grain_positions()[:, 2] > scene.table.height), "no grain fell through a wall or floor"


def test_only_containers_hold_grains():
    red = object_from_dict({"kind": "cylinder", "name": "red", "radius": 0.03, "height": 0.08, "rgba": [1, 0, 0, 1]}, "here")
    with pytest.raises(ValueError, match="contents: 'red' is not a container"):
        place([red], {"red": Region((0.5, 0.5), (0.0, 0.0))}, seed=0, contents={"red": 3})
    with pytest.raises(ValueError, match="contents: 'glass' must hold a whole number of grains"):
        place([glass("glass")], {"glass": Region((0.5, 0.5), (0.0, 0.0))}, seed=0, contents={"glass": -1})


def test_object_from_dict_names_the_field():
    with pytest.raises(ValueError, match=r"scene.toml, objects\[1\]: field 'radius' must be a positive number"):
        object_from_dict({"kind": "cylinder", "name": "red", "radius": -1, "height": 0.1, "rgba": [1, 0, 0, 1]}, "scene.toml, objects[1]")
    with pytest.raises(ValueError, match="field 'kind' must be one of"):
        object_from_dict({"kind": "teapot", "name": "t"}, "here")
    with pytest.raises(ValueError, match="unknown field 'colour'"):
        object_from_dict({"kind": "glass", "name": "g", "colour": "red"}, "here")
    with pytest.raises(ValueError, match=r"needs field\(s\) \['radius', 'height', 'rgba'\]"):
        object_from_dict({"kind": "cylinder", "name": "c"}, "here")


def test_scene_from_dict_reads_a_scene_and_names_bad_fields():
    data = {
        "table": {"height": 0.7},
        "objects": [
            {"kind": "candle", "name": "candle", "at": [0.4, 0.2]},
            {"kind": "candle_holder", "name": "holder", "region": [[0.38, 0.46], [-0.2, -0.1]]},
        ],
    }
    scene = scene_from_dict(data, seed=1, where="candle.toml")
    assert scene.table.height == 0.7 and set(scene.objects) == {"candle", "holder"}
    assert scene.placements["candle"].x == 0.4
    with pytest.raises(ValueError, match=r"candle.toml, objects\[0\]: give exactly one of 'at'"):
        scene_from_dict({"objects": [{"kind": "candle", "name": "c"}]}, 0, "candle.toml")
    with pytest.raises(ValueError, match=r"\[table\] has unknown field\(s\) \['colour'\]"):
        scene_from_dict({"table": {"colour": 1}, "objects": data["objects"]}, 0, "x.toml")
    with pytest.raises(ValueError, match="is used twice"):
        scene_from_dict({"objects": [data["objects"][0], data["objects"][0]]}, 0, "x.toml")


def test_candle_is_thin_and_tall():
    c = candle()
    assert c.height > 4 * c.proxy.shape.radius
