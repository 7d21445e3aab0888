"""The faults the world injects: when they come (from the world's state), what they do, seeded."""

from types import SimpleNamespace

import numpy as np
import pytest

from tutelage.scenarios import gestures as g
from tutelage.scenarios.faults import (
    BLACKOUT_SECONDS,
    FAULTS,
    MOVE_DISTANCE,
    Blackout,
    Slip,
    TutorMove,
    make_fault,
)
from tutelage.scenarios.scene import stacking_scene
from tutelage.scenarios.world import Pose


class FakeWorld:
    """What a fault reads and does in a world: the time, the hands' holds, object poses, the sensors."""

    def __init__(self) -> None:
        self.scene = stacking_scene(0)
        self.robot = SimpleNamespace(hands={"left": None, "right": None})
        self.time = 0.0
        self.held: dict[str, str | None] = {"left": None, "right": None}
        self.positions = {name: np.array([p.x, p.y, self.scene.table.height]) for name, p in self.scene.placements.items()}
        self.sensors_dark_until = -np.inf

    def held_object(self, side: str) -> str | None:
        return self.held[side]

    def object_pose(self, name: str) -> Pose:
        return Pose(np.eye(3), self.positions[name].copy())

    def slip(self, side: str) -> str | None:
        name, self.held[side] = self.held[side], None
        return name

    def carry(self, fault, share: float) -> None:
        """Red, held in the left hand, `share` of the way from where it was taken to over green; the fault steps."""
        self.time += 0.01
        start, goal = self.start, self.positions["green"]
        self.positions["red"] = start + share * (goal - start) + [0.0, 0.0, 0.1]
        fault.step(self, None)

    def take(self, fault) -> None:
        self.held["left"] = "red"
        self.start = self.positions["red"].copy()
        fault.step(self, None)


def test_faults_are_named_and_a_bad_name_is_refused_naming_them():
    assert make_fault("none", "red", "green", 0) is None
    assert {type(make_fault(name, "red", "green", 0)) for name in FAULTS[1:]} == {Slip, TutorMove, Blackout}
    with pytest.raises(ValueError, match="fault must be one of none, slip, move, blackout, got 'drop'"):
        make_fault("drop", "red", "green", 0)


def test_what_a_fault_draws_repeats_with_the_seed_and_varies_with_it():
    shares = [make_fault("slip", "red", "green", seed).share for seed in (0, 0, 1)]
    assert shares[0] == shares[1] != shares[2]
    assert all(0.4 <= share <= 0.6 for share in shares)


def test_the_carried_object_slips_once_at_its_share_of_the_carry():
    world, fault = FakeWorld(), make_fault("slip", "red", "green", 3)
    world.take(fault)
    for share in np.arange(0.0, fault.share - 0.01, 0.02):
        world.carry(fault, share)
    assert fault.injected_at is None and world.held["left"] == "red"
    world.carry(fault, fault.share + 0.005)
    assert fault.injected_at == pytest.approx(world.time) and world.held["left"] is None
    world.take(fault)  # taken again: no second slip
    world.carry(fault, 0.9)
    assert world.held["left"] == "red"
    record = fault.as_dict()
    assert record["name"] == "slip" and record["side"] == "left" and record["taken_again_at"] == pytest.approx(world.time, abs=0.011)


def test_nothing_slips_before_the_robot_holds_the_object():
    world, fault = FakeWorld(), make_fault("slip", "red", "green", 0)
    for _ in range(10):
        fault.step(world, None)
    assert fault.injected_at is None


def test_a_blackout_darkens_the_sensors_for_two_seconds_from_its_share():
    world, fault = FakeWorld(), make_fault("blackout", "red", "green", 0)
    world.take(fault)
    world.carry(fault, fault.share - 0.01)
    assert world.sensors_dark_until == -np.inf
    world.carry(fault, fault.share + 0.01)
    assert world.sensors_dark_until == pytest.approx(world.time + BLACKOUT_SECONDS)
    assert fault.as_dict()["until"] == pytest.approx(world.sensors_dark_until, abs=1e-3)


@pytest.mark.parametrize("seed", range(5))
def test_once_the_robot_holds_the_top_the_tutor_moves_the_bottom_by_five_to_ten_cm(seed):
    world, fault = FakeWorld(), make_fault("move", "red", "green", seed)
    added = []
    tutor = SimpleNamespace(add=added.append)
    world.held["left"] = "red"
    fault.step(world, tutor)
    (move,) = added
    assert isinstance(move, g.Move) and move.object == "green"
    goal, here = np.array(move.to), world.positions["green"][:2]
    assert MOVE_DISTANCE[0] - 1e-3 <= np.linalg.norm(goal - here) <= MOVE_DISTANCE[1] + 1e-3
    assert goal[0] <= here[0] + 1e-3, "never farther from the robot"
    assert fault.injected_at == world.time


def test_the_move_fault_needs_a_tutor():
    world, fault = FakeWorld(), make_fault("move", "red", "green", 0)
    world.held["left"] = "red"
    with pytest.raises(ValueError, match="needs a tutor"):
        fault.step(world, None)
