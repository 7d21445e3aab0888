"""Segmentation by hand-object correlation, eqs. (3)-(7), on synthesised tutor streams."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage.description.shapes import Box, Capsule, Cylinder, Sphere
from tutelage.learning.segmentation import (
    BodyTrack,
    SegmentationParams,
    correlation,
    hand_object_correlation,
    segment,
    threshold_segments,
)
from tutelage.learning.synthetic import minimum_jerk
from tutelage.learning.velocity import body_velocities

RATE = 100.0
HAND = Sphere(0.04)
CUP = Cylinder(radius=0.03, half_length=0.06)
TABLE = 0.8


def _still(times, position):
    return np.tile(np.asarray(position, dtype=float), (times.size, 1))


def _identity(times):
    return np.tile(np.eye(3), (times.size, 1, 1))


def _move(times, positions, start, end, origin, target, lift=0.0):
    """Overwrite positions (N, 3) between start and end s with a minimum-jerk move origin -> target."""
    inside = (times >= start) & (times <= end)
    s = minimum_jerk((times[inside] - start) / (end - start))[:, None]
    positions[inside] = origin + (np.asarray(target) - origin) * s + lift * 4 * s * (1 - s) * np.array([0, 0, 1])
    positions[times > end] = target


def _carry_stream(carries, duration):
    """Hand and cup over a stream in which the hand carries the cup once per entry of `carries`.

    Each carry (t0, destination): reach the cup in 0.8 s, hold 0.3 s, carry it 1.2 s to
    destination, hold 0.3 s, retreat 0.8 s.
    """
    times = np.arange(0.0, duration, 1.0 / RATE)
    cup = _still(times, [0.5, 0.0, TABLE + 0.06])
    hand = _still(times, [0.5, 0.35, TABLE + 0.1])
    grasp_offset = np.array([0.0, 0.07, 0.0])  # hand sphere touching the cup's side
    for t0, destination in carries:
        cup_start = cup[np.searchsorted(times, t0)].copy()
        rest = hand[np.searchsorted(times, t0)].copy()
        destination = np.asarray(destination, dtype=float)
        _move(times, hand, t0, t0 + 0.8, rest, cup_start + grasp_offset)
        _move(times, cup, t0 + 1.1, t0 + 2.3, cup_start, destination, lift=0.1)
        _move(times, hand, t0 + 1.1, t0 + 2.3, cup_start + grasp_offset, destination + grasp_offset, lift=0.1)
        _move(times, hand, t0 + 2.6, t0 + 3.4, destination + grasp_offset, rest)
    return times, hand, cup


def _tracks(hand, cup, times, rng=None, noise=0.0, angle_noise=0.0):
    def noisy(positions):
        return positions if rng is None else positions + rng.normal(0.0, noise, positions.shape)

    def rotations():
        if rng is None:
            return _identity(times)
        return Rotation.from_rotvec(rng.normal(0.0, angle_noise, (times.size, 3))).as_matrix()

    return BodyTrack("right_hand", HAND, noisy(hand), rotations()), BodyTrack("cup", CUP, noisy(cup), rotations())


def test_one_carry_is_one_segment_covering_the_transport():
    times, hand, cup = _carry_stream([(0.5, [0.5, -0.3, TABLE + 0.06])], 5.0)
    hand_track, cup_track = _tracks(hand, cup, times)
    segments = segment(times, [hand_track], [cup_track])
    assert len(segments) == 1
    found = segments[0]
    assert (found.hand, found.object) == ("right_hand", "cup")
    # The cup moves from 1.6 s to 2.8 s; the slow ends of the minimum-jerk move are not "moving together".
    assert 1.6 < found.start < 1.9 and 2.5 < found.end < 2.8


def test_two_demonstrations_in_one_stream_give_two_segments():
    carries = [(0.5, [0.5, -0.3, TABLE + 0.06]), (4.5, [0.4, 0.1, TABLE + 0.06])]
    times, hand, cup = _carry_stream(carries, 9.0)
    segments = segment(
        times, [BodyTrack("right_hand", HAND, hand, _identity(times))], [BodyTrack("cup", CUP, cup, _identity(times))]
    )
    assert [round(s.start) for s in segments] == [2, 6]
    assert all(s.end - s.start > 0.6 for s in segments)


@pytest.mark.parametrize("seed", range(5))
def test_a_few_millimetres_of_sensor_noise_keep_the_same_segments(seed):
    carries = [(0.5, [0.5, -0.3, TABLE + 0.06]), (4.5, [0.4, 0.1, TABLE + 0.06])]
    times, hand, cup = _carry_stream(carries, 9.0)
    clean = segment(times, *map(lambda t: [t], _tracks(hand, cup, times)))
    rng = np.random.default_rng(seed)
    noisy_hand, noisy_cup = _tracks(hand, cup, times, rng, noise=0.003, angle_noise=np.deg2rad(1.0))
    noisy = segment(times, [noisy_hand], [noisy_cup])
    assert len(noisy) == len(clean) == 2
    for a, b in zip(clean, noisy, strict=True):
        assert abs(a.start - b.start) < 0.1 and abs(a.end - b.end) < 0.1


@pytest.mark.parametrize("seed", range(5))
def test_a_hand_resting_near_a_still_object_scores_about_one_half_and_makes_no_segment(seed):
    times = np.arange(0.0, 2.0, 1.0 / RATE)
    rng = np.random.default_rng(seed)
    hand = BodyTrack(
        "hand", HAND, _still(times, [0.5, 0.08, TABLE + 0.06]) + rng.normal(0, 0.002, (times.size, 3)), _identity(times)
    )
    cup = BodyTrack("cup", CUP, _still(times, [0.5, 0.0, TABLE + 0.06]), _identity(times))
    result = hand_object_correlation(times, hand, cup)
    assert np.all(np.abs(result.f - 0.5) < 0.03)
    assert np.all(result.distance < 0.02)
    assert segment(times, [hand], [cup]) == []


def test_a_hand_passing_close_by_a_still_object_makes_no_segment():
    times = np.arange(0.0, 2.0, 1.0 / RATE)
    positions = np.column_stack(
        [np.full(times.size, 0.5), np.linspace(0.5, -0.5, times.size), np.full(times.size, TABLE + 0.06)]
    )
    positions[:, 0] += 0.08  # the hand sphere passes 1 cm from the cup's side
    hand = BodyTrack("hand", HAND, positions, _identity(times))
    cup = BodyTrack("cup", CUP, _still(times, [0.5, 0.0, TABLE + 0.06]), _identity(times))
    result = hand_object_correlation(times, hand, cup)
    assert result.distance.min() == pytest.approx(0.01, abs=1e-4)
    assert result.f.max() < 0.55
    assert segment(times, [hand], [cup]) == []


def _rotating_stick():
    """Fig. 4: a forearm turns about the elbow, the hand holding a 40 cm stick that sticks out."""
    times = np.arange(0.0, 3.0, 1.0 / RATE)
    angle = 1.5 * minimum_jerk((times - 1.0) / 1.0)  # turns 1.5 rad between 1 s and 2 s
    turns = Rotation.from_euler("z", angle[:, None])
    elbow = np.array([0.3, 0.0, TABLE + 0.2])
    hand = elbow + turns.apply([0.3, 0.0, 0.0])
    # The stick lies along the hand's x axis, touching the hand sphere's side (y offset).
    stick_rotation = turns * Rotation.from_euler("y", [[np.pi / 2]])
    stick = hand + turns.apply([0.2, 0.055, 0.0])
    return (
        times,
        BodyTrack("hand", HAND, hand, turns.as_matrix()),
        BodyTrack("stick", Capsule(radius=0.01, half_length=0.2), stick, stick_rotation.as_matrix()),
    )


def test_rotating_stick_moves_with_the_hand_at_the_closest_points():
    times, hand, stick = _rotating_stick()
    assert len(segment(times, [hand], [stick])) == 1
    # With the linear velocities of the body origins, hand and stick look unrelated mid-turn.
    hand_linear, _ = body_velocities(times, hand.positions, hand.rotations)
    stick_linear, _ = body_velocities(times, stick.positions, stick.rotations)
    result = hand_object_correlation(times, hand, stick)
    naive = correlation(result.distance, hand_linear, stick_linear)
    turning = (times > 1.3) & (times < 1.7)
    assert np.linalg.norm(hand_linear - stick_linear, axis=1)[turning].min() > 0.3
    assert naive[turning].max() < SegmentationParams().end_threshold
    assert result.f[turning].min() > 0.9


def test_correlation_is_trimodal_as_the_paper_describes():
    still, moving = np.zeros((1, 3)), np.array([[0.3, 0.0, 0.0]])
    assert correlation([0.5], moving, moving)[0] < 0.5  # far apart: no g term
    assert correlation([0.5], still, still)[0] == pytest.approx(0.0, abs=1e-2)
    assert correlation([0.0], still, still)[0] == pytest.approx(0.5, abs=1e-2)
    assert correlation([0.0], moving, moving)[0] == pytest.approx(1.0, abs=2e-2)


def test_thresholds_use_hysteresis_and_drop_blips():
    times = np.arange(0.0, 3.0, 0.01)
    f = np.full(times.size, 0.5)
    f[50:150] = 0.9
    f[100:110] = 0.7  # dips between the thresholds: the segment continues
    f[200:210] = 0.95  # 0.1 s blip: shorter than min_duration
    assert threshold_segments(times, f) == [(0.5, 1.5)]
    f[250:] = 0.9  # still open at the end of the stream: not a finished demonstration
    assert threshold_segments(times, f) == [(0.5, 1.5)]


def test_box_sizes_are_half_extents():
    times = np.arange(0.0, 0.5, 0.01)
    point = BodyTrack("hand", Sphere(0.01), _still(times, [0.3, 0.0, 0.0]), _identity(times))
    box = BodyTrack("box", Box((0.1, 0.2, 0.2)), _still(times, [0.0, 0.0, 0.0]), _identity(times))
    assert hand_object_correlation(times, point, box).distance == pytest.approx(np.full(times.size, 0.19))


def test_a_track_without_a_shape_is_an_error_naming_it():
    times = np.arange(0.0, 0.5, 0.01)
    point = BodyTrack("hand", "sphere", _still(times, [0.3, 0.0, 0.0]), _identity(times))
    box = BodyTrack("box", Box((0.1, 0.1, 0.1)), _still(times, [0.0, 0.0, 0.0]), _identity(times))
    with pytest.raises(TypeError, match="hand.shape must be a Sphere, Capsule, Cylinder or Box, got str"):
        hand_object_correlation(times, point, box)


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda h: BodyTrack(h.name, h.shape, h.positions[:, :2], h.rotations),
            r"right_hand.positions must have shape \(300, 3\)",
        ),
        (
            lambda h: BodyTrack(
                h.name, h.shape, np.where(np.arange(300)[:, None] == 7, np.nan, h.positions), h.rotations
            ),
            "right_hand.positions contains NaN at index",
        ),
        (
            lambda h: BodyTrack(h.name, h.shape, h.positions, 2.0 * h.rotations),
            r"right_hand.rotations\[0\] is not a rotation matrix",
        ),
        (
            lambda h: BodyTrack(h.name, Sphere(-1.0), h.positions, h.rotations),
            "Sphere.radius must be a positive length",
        ),
    ],
)
def test_bad_tracks_are_named_in_the_error(change, message):
    times, hand, cup = _carry_stream([], 3.0)
    hand_track, cup_track = _tracks(hand, cup, times)
    with pytest.raises(ValueError, match=message):
        segment(times, [change(hand_track)], [cup_track])


def test_thresholds_must_be_ordered():
    with pytest.raises(ValueError, match="end_threshold < start_threshold"):
        SegmentationParams(start_threshold=0.6, end_threshold=0.7)
