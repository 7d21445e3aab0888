"""End to end: the paper's two experiments, synthesised, and the pipeline's contract."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tutelage.description.shapes import Cylinder, Sphere
from tutelage.learning.demonstration import Demonstration, ObjectTrack
from tutelage.learning.dtw import resample, warp_onto
from tutelage.learning.imitation_metric import imitation_metric
from tutelage.learning.segmentation import BodyTrack, segment
from tutelage.learning.skill_learning import learn_skill, select_task_space, update_skill
from tutelage.learning.synthetic import minimum_jerk, pouring_demonstrations, stacking_demonstrations
from tutelage.learning.task_space_pool import TaskSpace, project


SEEDS = range(6)
"""Seeds of the synthesised demonstrations: the properties below hold for each, whatever its numbers.

Which of a mirror pair leads (L2.top@L1.bottom or L1.bottom@L2.top) changes with the
seed, by a few per cent; that the pair leads, far ahead of the centres, does not.
"""
BOTTOM_ON_TOP = {"L1.bottom@L2.top", "L2.top@L1.bottom"}
CENTRES = ("L1.center@L2.center", "L2.center@L1.center")


def _centre_to_centre(selection):
    return [s for s in selection.positions if s.name in CENTRES]


@pytest.mark.parametrize("seed", SEEDS)
def test_stacking_selects_bottom_on_top_well_ahead_of_the_centres(seed):
    selection = select_task_space(stacking_demonstrations(5, np.random.default_rng(seed)))
    names = [s.name for s in selection.positions]
    assert len(names) == 18
    assert set(names[:2]) == BOTTOM_ON_TOP  # the best and its mirror, as in Fig. 11
    best, centres = selection.positions[0], _centre_to_centre(selection)
    assert best.score > 2.0 * max(s.score for s in centres)
    # Fig. 12: the chosen representation varies less at the end of the movement.
    assert best.terms[-10:].mean() > 0.6 > max(s.terms[-10:].mean() for s in centres)


@pytest.mark.parametrize("seed", SEEDS)
def test_pouring_selects_top_to_top(seed):
    selection = select_task_space(pouring_demonstrations(5, np.random.default_rng(seed)), include_angle=True)
    assert {s.name for s in selection.positions[:2]} == {"L1.top@L2.top", "L2.top@L1.top"}
    assert selection.positions[0].score > 1.3 * max(s.score for s in _centre_to_centre(selection))
    assert [s.name for s in selection.angles] == ["L1.angle@L2", "L2.angle@L1"]


@pytest.mark.parametrize("seed", SEEDS)
def test_pouring_from_one_bottle_ties_the_bottles_own_points_and_their_mirrors_order_them(seed):
    """In the bottle's own frame its three feature points differ by a constant: L2.top@L1.* tie;
    their mirrors, the bottle's points seen from the glass, tell them apart."""
    demonstrations = pouring_demonstrations(5, np.random.default_rng(seed), bottle_height=0.21)
    selection = select_task_space(demonstrations, include_angle=True)
    scores = selection.scores()
    twins = [f"L2.top@L1.{p}" for p in ("top", "center", "bottom")]
    assert scores[twins[0]] == pytest.approx(scores[twins[1]], rel=1e-9) == pytest.approx(scores[twins[2]], rel=1e-9)
    ranked = [s.name for s in selection.positions if s.name in twins]
    assert ranked == sorted(twins, key=lambda n: -scores[f"L1.{n.split('.')[-1]}@L2.top"])


def _tutor_stream(demonstration):
    """A demonstration inside a tutor stream: reach the object, carry it, let go, retreat.

    Returns times, the hand and the two objects as BodyTracks, and the stream as a
    Demonstration of L1 and L2.
    """
    rate = 100.0
    hand_radius, grasp = 0.04, np.array([0.0, 0.075, 0.0])  # hand sphere 5 mm from the cup's side
    reach, hold = 80, 40  # samples
    rest = demonstration.l1.positions[0] + [0.0, 0.35, 0.1]
    s = minimum_jerk(np.linspace(0.0, 1.0, reach))[:, None]
    approach = rest + (demonstration.l1.positions[0] + grasp - rest) * s
    carried = demonstration.l1.positions + grasp
    retreat = carried[-1] + approach[::-1] - approach[-1]
    hand = np.concatenate(
        [approach, np.repeat(approach[-1:], hold, 0), carried, np.repeat(carried[-1:], hold, 0), retreat]
    )
    pad = (reach + hold, hold + reach)

    def extend(track):
        positions = np.pad(track.positions, (pad, (0, 0)), mode="edge")
        rotations = np.pad(track.rotations, (pad, (0, 0), (0, 0)), mode="edge")
        return ObjectTrack(positions, rotations, track.feature_points)

    l1, l2 = extend(demonstration.l1), extend(demonstration.l2)
    times = np.arange(hand.shape[0]) / rate

    def body(name, track):
        return BodyTrack(name, Cylinder(0.03, half_length=track.feature_points["top"][2]), track.positions, track.rotations)

    hands = [BodyTrack("right_hand", Sphere(hand_radius), hand, np.tile(np.eye(3), (times.size, 1, 1)))]
    return times, hands, [body("L1", l1), body("L2", l2)], Demonstration(times, l1, l2, demonstration.label)


def test_segments_cut_from_tutor_streams_learn_the_stacking_skill():
    demonstrations = []
    for demonstration in stacking_demonstrations(4, np.random.default_rng(9)):
        times, hands, objects, stream = _tutor_stream(demonstration)
        segments = segment(times, hands, objects)
        assert [(s.hand, s.object) for s in segments] == [("right_hand", "L1")]
        demonstrations.append(stream.window(segments[0].start, segments[0].end))
    assert learn_skill(demonstrations).task_space in BOTTOM_ON_TOP


def test_learn_skill_returns_a_deterministic_skill_on_linked_objects():
    demonstrations = stacking_demonstrations(5, np.random.default_rng(2))
    skill = learn_skill(demonstrations, name="stacking", seed=3)
    again = learn_skill(demonstrations, name="stacking", seed=3)
    assert np.array_equal(skill.position.gmm.covariances, again.position.gmm.covariances)
    assert learn_skill(iter(demonstrations), seed=3).demonstrations == skill.demonstrations  # any iterable
    assert skill.task_space in BOTTOM_ON_TOP
    space = TaskSpace.parse(skill.task_space)
    assert skill.roles == {space.point_object: "point", space.frame_object: "frame"}
    assert next(iter(skill.pool_scores)) == skill.task_space and len(skill.pool_scores) == 18
    assert skill.demonstrations == tuple(f"stacking-{k}" for k in range(1, 6))
    assert skill.duration == pytest.approx(np.mean([d.duration for d in demonstrations]))
    assert 1 <= skill.position.gmm.n_components <= 8
    assert skill.position.responsibility_sums.sum() == pytest.approx(5 * 100)
    reproduction = skill.reproduce()
    assert reproduction.means.shape == (100, 3) and reproduction.covariances.shape == (100, 3, 3)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_stacking_skill_ends_bottom_on_top_before_and_after_an_update(seed):
    """The README's recipe: five demonstrations, then a sixth merged incrementally.

    Measured over seeds 0-5: the end within 1.5-5.9 mm of L1's bottom, the end's
    envelope 0.002-0.066 of the transport's (trace of the covariance at step 30).
    """
    demonstrations = stacking_demonstrations(6, np.random.default_rng(seed))
    skill = learn_skill(demonstrations[:5], name="stacking", seed=seed)
    for reproduction in (skill.reproduce(), update_skill(skill, demonstrations[5]).reproduce()):
        assert np.linalg.norm(reproduction.means[-1]) < 0.01  # ends with the bottom on the top, within 1 cm
        # The constrained end is reproduced with a tight envelope, the free transport with a wide one.
        assert np.trace(reproduction.covariances[-1]) < 0.1 * np.trace(reproduction.covariances[30])


@pytest.mark.parametrize("seed", SEEDS[:3])
def test_a_skill_in_feature_coordinates_generalises_to_objects_it_has_never_seen(seed):
    """Measured over seeds 0-5: 1.9-6.8 mm off the holder's top; learned between centres, 40-75 mm."""
    skill = learn_skill(stacking_demonstrations(5, np.random.default_rng(seed)), task_space="L1.bottom@L2.top")
    # A candle holder: 30 cm tall, its top off-centre, turned, elsewhere on the table.
    rotation = Rotation.from_euler("z", 40, degrees=True).as_matrix()
    position, top = np.array([0.6, -0.2, 0.95]), np.array([0.02, 0.0, 0.15])
    target = skill.reproduce_in_world(position, rotation, top)
    assert np.linalg.norm(target.means[-1] - (position + rotation @ top)) < 0.01
    # Learned between centres, the same skill puts a 4 cm candle's bottom well off the holder's top.
    centre = learn_skill(stacking_demonstrations(5, np.random.default_rng(seed)), task_space="L1.center@L2.center")
    candle_bottom = centre.reproduce_in_world(position, rotation, np.zeros(3)).means[-1] - [0.0, 0.0, 0.02]
    assert np.linalg.norm(candle_bottom - (position + rotation @ top)) > 0.03


def test_the_orientation_model_is_learned_on_request():
    skill = learn_skill(pouring_demonstrations(5, np.random.default_rng(4)), include_angle=True)
    assert skill.orientation is not None and skill.orientation.task_space in ("L1.angle@L2", "L2.angle@L1")
    assert skill.orientation.gmm.n_features == 2
    assert len(skill.pool_scores) == 20


@pytest.mark.parametrize("seed", SEEDS[:3])
def test_update_skill_merges_a_new_demonstration_without_the_old_ones(seed):
    demonstrations = stacking_demonstrations(6, np.random.default_rng(seed))
    skill = learn_skill(demonstrations[:3], seed=0)
    new = demonstrations[5]
    updated = update_skill(skill, new)
    assert updated.demonstrations == (*skill.demonstrations, "stacking-6")
    assert updated.position.responsibility_sums.sum() == pytest.approx(400)
    assert updated.task_space == skill.task_space and updated.pool_scores == skill.pool_scores
    # The new demonstration, on the skill's time base, is more likely under the updated model.
    trajectory = resample(new.times, project(new, TaskSpace.parse(skill.task_space)), skill.time_steps)
    on_time_base = warp_onto(trajectory, skill.reproduce().means)
    before = imitation_metric(skill.position.gmm, skill.times(), on_time_base)
    after = imitation_metric(updated.position.gmm, skill.times(), on_time_base)
    assert after > before


def test_a_named_task_space_learns_from_a_single_demonstration():
    skill = learn_skill(stacking_demonstrations(1, np.random.default_rng(6)), task_space="L1.bottom@L2.top")
    assert skill.task_space == "L1.bottom@L2.top" and skill.pool_scores == {}


def _constant_demonstration():
    count = 50
    track = ObjectTrack(
        np.tile([0.5, 0.0, 0.85], (count, 1)),
        np.tile(np.eye(3), (count, 1, 1)),
        {"top": [0, 0, 0.05], "center": [0, 0, 0], "bottom": [0, 0, -0.05]},
    )
    other = ObjectTrack(np.tile([0.3, 0.1, 0.85], (count, 1)), np.tile(np.eye(3), (count, 1, 1)), track.feature_points)
    return Demonstration(np.arange(count) * 0.01, track, other, "still")


def test_bad_input_gives_errors_that_say_what_is_wrong():
    demonstrations = stacking_demonstrations(3, np.random.default_rng(7))
    with pytest.raises(ValueError, match="task-space selection needs at least 2 demonstrations, got 1"):
        learn_skill(demonstrations[:1])
    with pytest.raises(ValueError, match="still: the pose of L1 relative to L2 is degenerate: it is constant"):
        learn_skill([*demonstrations[:2], _constant_demonstration()])
    with pytest.raises(ValueError, match="include_angle selects an angle space by consistency"):
        learn_skill(demonstrations, task_space="L1.bottom@L2.top", include_angle=True)
    with pytest.raises(ValueError, match="task_space must be a positional space"):
        learn_skill(demonstrations, task_space="L1.angle@L2")
    with pytest.raises(ValueError, match="demonstration 1 must be a Demonstration, got ndarray"):
        learn_skill([demonstrations[0], np.zeros((100, 3))])
    good = demonstrations[0]
    with pytest.raises(ValueError, match=r"flat: L1.positions must have shape \(\d+, 3\), got \(\d+, 2\)"):
        Demonstration(
            good.times,
            ObjectTrack(good.l1.positions[:, :2], good.l1.rotations, good.l1.feature_points),
            good.l2,
            "flat",
        )
    broken = good.l2.positions.copy()
    broken[10, 2] = np.nan
    with pytest.raises(ValueError, match=r"lost: L2.positions contains NaN at index \(10, 2\)"):
        Demonstration(good.times, good.l1, ObjectTrack(broken, good.l2.rotations, good.l2.feature_points), "lost")
