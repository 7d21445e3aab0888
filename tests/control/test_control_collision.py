"""Collision avoidance: which arm a shape belongs to comes from the kinematic tree, not from names."""

import numpy as np
import pytest

from tutelage.architecture.session import table_element
from tutelage.control.collision import CollisionAvoidance
from tutelage.description.robot import builtin_humanoid
from tutelage.kinematics.configuration import Configuration
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.scenarios.scene import stacking_scene


def _pom_with(name: str) -> PersistentObjectMemory:
    """A POM that has seen the stacking scene's red cylinder, known under `name`, on the table."""
    scene = stacking_scene(0)
    pom = PersistentObjectMemory(builtin_humanoid(), {name: scene.objects["red"]}, static=[table_element(scene.table)])
    on_table = np.eye(4)
    on_table[:3, 3] = [0.45, 0.2, 0.72]
    pom.observe(name, on_table, 0.0)
    return pom


def _checked(collision: CollisionAvoidance) -> set[frozenset[str]]:
    return {frozenset((a.name, b.name)) for a, b, _ in collision._pairs}


def test_robot_shapes_belong_to_the_arm_whose_joints_move_them():
    collision = CollisionAvoidance(_pom_with("red"))
    robot = {s.name: (s.side, s.part) for s in collision.shapes if s.part not in ("object", "static")}
    assert robot == {
        "pedestal": (None, "body"), "torso": (None, "body"), "head": (None, "body"),
        "l_shoulder": ("left", "shoulder"), "l_upper_arm": ("left", "shoulder"), "l_elbow": ("left", "arm"),
        "l_forearm": ("left", "arm"), "l_palm": ("left", "hand"), "l_fingers": ("left", "hand"),
        "r_shoulder": ("right", "shoulder"), "r_upper_arm": ("right", "shoulder"), "r_elbow": ("right", "arm"),
        "r_forearm": ("right", "arm"), "r_palm": ("right", "hand"), "r_fingers": ("right", "hand"),
    }


def test_an_object_named_like_an_arm_is_avoided_by_that_arm():
    """An object called "left_cup" is no part of the left arm: the left hand must not run into it."""
    collision = CollisionAvoidance(_pom_with("left_cup"))
    cup = next(s for s in collision.shapes if s.owner == "left_cup")
    assert (cup.side, cup.part) == (None, "object")
    assert {frozenset(("left_cup", "l_palm")), frozenset(("left_cup", "l_forearm"))} <= _checked(collision)


def test_a_held_object_is_not_avoided_by_its_own_hand():
    pom = _pom_with("left_cup")
    pom.attach("left_cup", to="right")
    collision = CollisionAvoidance(pom)
    checked = _checked(collision)
    assert frozenset(("left_cup", "r_palm")) not in checked
    assert frozenset(("left_cup", "l_palm")) in checked and frozenset(("left_cup", "table")) in checked


def test_objects_kept_apart_are_avoided_only_within_their_own_distance():
    """A held bottle 2 cm above a glass is near for the default 5 cm, not for `keep_apart(..., 0.01)`; 5 mm is both."""
    scene = stacking_scene(0)
    objects = {"red": scene.objects["red"], "green": scene.objects["green"]}
    pom = PersistentObjectMemory(builtin_humanoid(), objects, static=[table_element(scene.table)])
    green, red = np.eye(4), np.eye(4)
    green[:3, 3] = [0.45, -0.1, 0.72]
    pom.observe("green", green, 0.0)
    pom.observe("red", red, 0.0)
    pom.attach("red", "left")
    collision = CollisionAvoidance(pom)

    def near(gap: float) -> list[float]:
        lifted = np.eye(4)
        lifted[:3, 3] = green[:3, 3] + [0.0, 0.0, scene.objects["green"].height + gap]
        pom.tree.set_world_pose("red", lifted)
        return [p.activation for p in collision.proximities(pom.tree) if {p.a.owner, p.b.owner} == {"red", "green"}]

    assert near(0.02) == [collision.activation]
    collision.keep_apart("red", "green", within=0.01)
    assert near(0.02) == [] and near(0.005) == [0.01]
    value, _ = collision.value_and_gradient(Configuration.mirroring(pom.tree, pom.tree.q))
    assert value == pytest.approx(0.5 * 0.005**2 / 0.01, rel=0.05)  # H of eq. (13) with the pair's own distance
