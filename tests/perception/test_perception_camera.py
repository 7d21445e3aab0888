"""The head camera in the world: object poses, ego-motion compensation, occlusion, the tutor.

The sensor sees only rendered images and the POM; the tests read the world's ground
truth to judge it. Every tolerance is MARGIN times the largest error measured for its
case on mujoco 4.1.0 (rendered with EGL), rounded up; the measured figures are in
docs/perception-camera.md ("Figures"). Every test counts its detections exactly, so a
test cannot pass on fewer detections than the scene shows.
"""

from __future__ import annotations

import tutelage  # noqa: F401  (first: the package selects headless rendering before mujoco loads)

# isort: split
import math

import mujoco
import numpy as np
import pytest

from tutelage.description.objects import ObjectDescription, bottle, box, candle, candle_holder, cylinder, glass
from tutelage.description.robot import builtin_humanoid
from tutelage.description.tutor import builtin_tutor
from tutelage.memory.pom import PersistentObjectMemory, TutorState
from tutelage.perception.head_camera import CameraFrame, HeadCamera
from tutelage.perception.object_pose import axis_rotation
from tutelage.perception.proprioception import JointEncoders
from tutelage.scenarios.scene import (
    BLUE,
    GREEN,
    RED,
    YELLOW,
    Placement,
    Region,
    SceneDescription,
    Table,
    place,
    stacking_scene,
)
from tutelage.scenarios.world import World

ROBOT = builtin_humanoid()
TUTOR_HEAD_SITE = "head_center"
TUTOR_HAND_GEOMS = {"left_hand": "tutor_l_hand", "right_hand": "tutor_r_hand"}  # the hands' boxes: their centres

MARGIN = 3.0  # each tolerance below is about MARGIN x the largest error measured (mujoco 4.1.0)
OBJECT_TOLERANCE = 0.0005  # [m] unoccluded solid objects, any head pose: measured 0.013-0.15 mm
THIN_WALL_TOLERANCE = 0.0031  # [m] glass 1.02 mm, bottle 0.77 mm (fitted to the inner wall: 4 mm off)
HOLDER_TOLERANCE = 0.0006  # [m] candle holder's frame 0.19 mm (candle 0.08 mm: OBJECT_TOLERANCE)
HOLDER_TOP_TOLERANCE = 0.0009  # [m] the holder's top feature point 0.28 mm (its yaw fitted)
BOX_YAW_TOLERANCE = math.radians(0.02)  # the blue box's yaw: measured 0.0063 deg, modulo a half turn
TILT_TOLERANCE = math.radians(0.25)  # tilts about the optical axis: measured within 0.075 deg
STALE_POSE_ERROR = 0.05  # [m] with the encoders unread the error is 152-166 mm: at least a third of that
HEAD_TOLERANCE = 0.0035  # [m] the tutor's head from head_center: measured 1.07-1.15 mm
HAND_TOLERANCE = 0.036  # [m] a hand from its box's centre: measured 6.1-11.7 mm


class Rig:
    """A world, the robot's POM with its encoders, and the head camera."""

    def __init__(
        self,
        scene: SceneDescription,
        known: dict[str, ObjectDescription] | None = None,
        pom_type=PersistentObjectMemory,
        **camera,
    ):
        self.world = World(ROBOT, scene, tutor=builtin_tutor())
        self.pom = pom_type(ROBOT, known_objects=dict(scene.objects) if known is None else known)
        self.encoders = JointEncoders(self.world, self.pom)
        self.encoders.sense()
        self.camera = HeadCamera(self.world, self.pom, **camera)

    def set_head(self, pan: float, tilt: float, encoders: bool = True) -> None:
        """Put the robot's head at (pan, tilt) [rad]; the encoders report it unless told not to."""
        self._set(
            self.world.robot_servos, self.world.joint_names, {ROBOT.head.pan_joint: pan, ROBOT.head.tilt_joint: tilt}
        )
        if encoders:
            self.encoders.sense()

    def set_tutor(self, **angles: float) -> None:
        self._set(self.world.tutor_servos, self.world.tutor_servos.joint_names, angles)

    def _set(self, servos, names: list[str], angles: dict[str, float]) -> None:
        q = self.world.data.qpos[servos.qpos].copy()
        for name, angle in angles.items():
            q[names.index(name)] = angle
        self.world.data.qpos[servos.qpos] = q
        self.world.data.ctrl[servos.ctrl] = q
        mujoco.mj_forward(self.world.model, self.world.data)

    def move_object(self, name: str, position, rotation: np.ndarray | None = None) -> None:
        """Teleport an object's frame (bottom centre) to a world position (upright unless `rotation` (3, 3))."""
        quat = np.array([1.0, 0.0, 0.0, 0.0])
        if rotation is not None:
            mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation).ravel())
        address = self.world.model.joint(f"{name}:free").qposadr[0]
        self.world.data.qpos[address : address + 7] = np.concatenate([position, quat])
        self.world.data.qvel[self.world.model.joint(f"{name}:free").dofadr[0] :][:6] = 0.0
        mujoco.mj_forward(self.world.model, self.world.data)

    def run(self, seconds: float) -> list[CameraFrame]:
        """Step the world with the robot holding still, sensing each period; the frames taken."""
        frames = []
        for _ in range(round(seconds / 0.01)):
            self.world.step()
            self.encoders.sense()
            frame = self.camera.sense()
            if frame is not None:
                frames.append(frame)
        return frames

    def error(self, frame: CameraFrame, name: str) -> float:
        """Distance [m] of the detected object frame from the true one."""
        return float(np.linalg.norm(frame.objects()[name].position - self.world.object_pose(name).position))

    def tutor_error(self, part: str, position: np.ndarray) -> float:
        """Distance [m] of a sensed tutor part from the truth: head_center, or the centre of the hand's box."""
        if part == "head":
            truth = self.world.tutor_site_pose(TUTOR_HEAD_SITE).position
        else:
            truth = self.world.data.geom(TUTOR_HAND_GEOMS[part]).xpos
        return float(np.linalg.norm(position - truth))


def four_colours(seed: int = 0) -> SceneDescription:
    """Red, green and yellow cylinders and a blue box, apart and in view of the resting head."""
    objects = [
        cylinder("red", radius=0.028, height=0.08, rgba=RED),
        cylinder("green", radius=0.032, height=0.10, rgba=GREEN),
        box("blue", (0.05, 0.08, 0.06), rgba=BLUE),
        cylinder("yellow", radius=0.03, height=0.07, rgba=YELLOW),
    ]
    spots = {"red": (0.42, 0.22), "green": (0.47, -0.18), "blue": (0.56, 0.05), "yellow": (0.38, -0.01)}
    return place(objects, {n: Region((x, x), (y, y)) for n, (x, y) in spots.items()}, seed)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_stacking_objects_are_placed_to_a_fraction_of_a_millimetre_and_upright(seed):
    rig = Rig(stacking_scene(seed))
    frame = rig.camera.capture()
    assert set(frame.objects()) == {"red", "green"}
    for name, detection in frame.objects().items():
        assert rig.error(frame, name) < OBJECT_TOLERANCE, name
        assert detection.angle == 0.0
        np.testing.assert_allclose(detection.pose[:3, 2], [0.0, 0.0, 1.0], atol=1e-9)
        assert rig.pom.objects[name].last_update == frame.time
        assert rig.pom.confidence(name) > 0.99


def test_four_differently_coloured_objects_are_placed_and_the_box_yaw_fitted():
    rig = Rig(four_colours())
    frame = rig.camera.capture()
    assert set(frame.objects()) == {"red", "green", "blue", "yellow"}
    for name in frame.objects():
        assert rig.error(frame, name) < OBJECT_TOLERANCE, name
    # A box is not symmetric about its axis: its yaw is fitted (modulo its half turn).
    true_yaw = rig.world.scene.placements["blue"].yaw
    pose = frame.objects()["blue"].pose
    yaw = math.atan2(pose[1, 0], pose[0, 0])
    assert abs((yaw - true_yaw + math.pi / 2) % math.pi - math.pi / 2) < BOX_YAW_TOLERANCE


HOLLOW_TOLERANCES = {"glass": THIN_WALL_TOLERANCE, "bottle": THIN_WALL_TOLERANCE, "holder": HOLDER_TOLERANCE}


@pytest.mark.parametrize("description", [glass(), bottle(), candle_holder(), candle()], ids=lambda d: d.name)
def test_hollow_and_many_part_objects_are_placed_on_their_outer_walls(description):
    """A glass's or bottle's outer wall must not be fitted to its inner wall (4 mm off); the holder's yaw is fitted."""
    scene = SceneDescription(
        Table(), {description.name: description}, {description.name: Placement(0.42, 0.05, 1.0)}, 0
    )
    rig = Rig(scene)
    frame = rig.camera.capture()
    assert set(frame.objects()) == {description.name}
    assert rig.error(frame, description.name) < HOLLOW_TOLERANCES.get(description.name, OBJECT_TOLERANCE)
    if description.name == "holder":
        top = frame.objects()["holder"].pose @ np.append(description.feature_point("top"), 1.0)
        assert np.linalg.norm(top[:3] - rig.world.feature_point("holder", "top")) < HOLDER_TOP_TOLERANCE


@pytest.mark.parametrize(("pan", "tilt"), [(0.35, 0.6), (-0.35, 0.95), (0.15, 1.1)])
def test_ego_motion_compensation_with_the_head_turned(pan, tilt):
    rig = Rig(four_colours())
    rig.set_head(pan, tilt)
    frame = rig.camera.capture()
    assert set(frame.objects()) == {"red", "green", "blue", "yellow"}
    for name in frame.objects():
        assert rig.error(frame, name) < OBJECT_TOLERANCE, name


def test_a_stale_head_pose_would_misplace_the_objects():
    """The camera pose comes from the robot's own kinematics: without the encoders' reading it is wrong."""
    rig = Rig(stacking_scene(0))
    rig.set_head(0.3, 0.6, encoders=False)
    frame = rig.camera.capture()
    assert set(frame.objects()) == {"red", "green"}
    for name in frame.objects():
        assert rig.error(frame, name) > STALE_POSE_ERROR, name


@pytest.mark.parametrize("degrees", [-40.0, -15.0, 25.0, 50.0])
def test_a_tilt_about_the_optical_axis_is_measured(degrees):
    rig = Rig(stacking_scene(0))
    axis = rig.pom.tree.pose(ROBOT.head.optical_frame)[:3, 2]
    truth = rig.world.object_pose("green").position + [0.0, 0.0, 0.05]
    rig.move_object("green", truth, axis_rotation(axis, math.radians(degrees)))
    frame = rig.camera.capture()
    assert set(frame.objects()) == {"red", "green"}
    assert frame.objects()["green"].angle == pytest.approx(math.radians(degrees), abs=TILT_TOLERANCE)
    assert rig.error(frame, "green") < OBJECT_TOLERANCE
    assert frame.objects()["red"].angle == 0.0


def test_frames_come_at_the_camera_rate():
    rig = Rig(stacking_scene(0), rate_hz=10.0)
    times = [frame.time for frame in rig.run(1.0)]
    np.testing.assert_allclose(times, 0.01 + 0.1 * np.arange(10), atol=1e-9)


def test_an_object_hidden_under_the_table_is_not_updated_and_its_confidence_decays():
    rig = Rig(stacking_scene(1), rate_hz=2.0)
    first = rig.camera.capture()
    assert set(first.objects()) == {"red", "green"}
    seen_at = rig.pom.pose("red")[:3, 3].copy()
    rig.move_object("red", [0.5, 0.2, 0.3])  # under the table top
    frames = rig.run(8.5)
    assert len(frames) == 17  # 2 Hz for 8.5 s
    assert [sorted(frame.objects()) for frame in frames] == [["green"]] * len(frames)
    assert rig.pom.objects["red"].last_update == first.time
    np.testing.assert_allclose(rig.pom.pose("red")[:3, 3], seen_at)
    assert rig.pom.confidence("red") < 0.3
    assert rig.pom.confidence("green") > 0.99
    assert rig.pom.objects["red"].last_missed is not None and not rig.pom.is_covered("red"), "hidden: missed, not covered"


def test_an_object_out_of_view_or_cut_off_is_not_updated_until_it_is_seen_again():
    rig = Rig(stacking_scene(0))
    rig.camera.capture()
    rig.run(0.5)
    moved = rig.world.object_pose("green").position + [0.05, 0.03, 0.0]
    rig.move_object("green", moved)
    # Looking to the left, green (on the right) is first cut off by the image border, then out of view.
    for pan, reason in [(0.8, "cut off by the image border"), (1.3, None)]:
        rig.set_head(pan, 0.75)
        frame = rig.camera.capture()
        assert set(frame.objects()) == {"red"}
        assert [r.reason for r in frame.rejected if r.label == "green"] == ([reason] if reason else [])
        assert rig.pom.objects["green"].last_update < frame.time
    rig.set_head(0.0, 0.75)
    again = rig.camera.capture()
    assert set(again.objects()) == {"red", "green"}
    assert rig.error(again, "green") < OBJECT_TOLERANCE
    assert rig.pom.objects["green"].last_update == again.time


@pytest.mark.parametrize(("wall_y", "seen"), [(0.245, False), (0.31, True)])
def test_an_object_mostly_hidden_behind_another_is_rejected_as_occluded(wall_y, seen):
    """A tall wall the robot does not know stands in front of red: covering most of it, or beside it."""
    red = cylinder("red", radius=0.028, height=0.08, rgba=RED)
    wall = box("wall", (0.02, 0.16, 0.2), rgba=BLUE)
    scene = SceneDescription(
        Table(), {"red": red, "wall": wall}, {"red": Placement(0.45, 0.2), "wall": Placement(0.40, wall_y)}, 0
    )
    rig = Rig(scene, known={"red": red})
    frame = rig.camera.capture()
    assert set(frame.objects()) == ({"red"} if seen else set())
    assert ("red" in rig.pom.objects) == seen
    if seen:
        assert rig.error(frame, "red") < OBJECT_TOLERANCE
    else:
        (rejection,) = [r for r in frame.rejected if r.label == "red"]
        assert "occluded" in rejection.reason


def test_a_known_object_something_stands_in_front_of_is_covered_not_missed():
    """The robot's own arm over an object hides it just so: it is unseen for a known reason."""
    red = cylinder("red", radius=0.028, height=0.08, rgba=RED)
    wall = box("wall", (0.02, 0.16, 0.2), rgba=BLUE)
    scene = SceneDescription(
        Table(), {"red": red, "wall": wall}, {"red": Placement(0.45, 0.2), "wall": Placement(0.40, 0.245)}, 0
    )
    rig = Rig(scene, known={"red": red})
    rig.pom.observe("red", rig.world.object_pose("red").matrix(), 0.0)
    frame = rig.camera.capture()
    assert "red" not in frame.objects()
    assert rig.pom.is_covered("red") and rig.pom.unseen_for("red") == 0.0


@pytest.mark.parametrize(("over", "sight"), [(True, "covered"), (False, "should show")])
def test_an_object_whose_top_face_something_hangs_over_is_covered_not_missed(over, sight):
    """What the robot carries, lowered over the object to stack on, may leave too little of it
    to fit, though its centre shows: were it not detected, it is unseen for a known reason.
    Without it, the same object taken away should show: it is missed."""
    red = box("red", (0.065, 0.065, 0.05), rgba=RED)
    lid = box("lid", (0.1, 0.1, 0.01), rgba=BLUE)
    scene = SceneDescription(
        Table(), {"red": red, "lid": lid}, {"red": Placement(0.45, -0.14), "lid": Placement(0.6, -0.3)}, 0
    )
    rig = Rig(scene, known={"red": red})
    assert "red" in rig.camera.capture().objects()
    red_at = rig.world.object_pose("red").position
    if over:  # 1.5 cm over red's top, over most of it from the far side (from the robot), not over its centre
        rig.move_object("lid", red_at + [0.035, 0.0, 0.05 + 0.015])
    else:  # red taken away; the lid nowhere near
        rig.move_object("red", [0.5, 0.2, 0.3])
    frame = rig.camera.capture()
    assert rig.camera._in_front(frame, *rig.camera._view("red", frame)) != "other", "its centre shows"
    assert rig.camera._sight("red", frame, handling=[]) == sight


@pytest.mark.parametrize(("carrying", "carrier"), [(True, None), (False, "left")])
def test_a_hand_setting_what_it_carries_down_on_an_object_does_not_carry_that_one_too(carrying, carrier):
    """The tutor's moving hand over yellow, which is unseen: the hand takes yellow along, unless
    it carries blue (unseen in it) already: then it covers yellow while setting blue down on it."""
    yellow = box("yellow", (0.065, 0.065, 0.05), rgba=YELLOW)
    blue = box("blue", (0.05, 0.05, 0.06), rgba=BLUE)
    scene = SceneDescription(
        Table(), {"yellow": yellow, "blue": blue}, {"yellow": Placement(0.45, -0.1), "blue": Placement(0.5, 0.2)}, 0
    )
    rig = Rig(scene)
    assert set(rig.camera.capture().objects()) == {"yellow", "blue"}
    below = rig.world.object_pose("yellow").position
    hand = below + [0.0, 0.0, 0.05 + 0.06 + 0.02]  # just over where blue comes to stand on yellow
    parts = {"head": np.array([1.0, 0.0, 1.6]), "left_hand": hand, "right_hand": np.array([0.9, -0.3, 0.9]),
             "left_shoulder": np.array([0.95, 0.2, 1.35]), "right_shoulder": np.array([0.95, -0.2, 1.35])}
    frame = rig.camera.capture()
    rig.pom.tutor = TutorState(frame.time, np.zeros(19), np.eye(4), parts, frozenset(parts))
    if carrying:
        rig.pom.carried_by_tutor("blue", "left", frame.time)
    assert rig.camera._carrier("yellow", {"left": hand}, frame) == carrier


def test_no_detection_of_known_objects_that_are_not_in_the_scene():
    scene = stacking_scene(2)
    distractors = [
        box("blue_box", (0.05, 0.07, 0.06), BLUE),
        cylinder("yellow", 0.03, 0.07, YELLOW),
        candle(),
        candle_holder(),
        glass(),
        bottle(),
    ]
    rig = Rig(scene, known={**scene.objects, **{d.name: d for d in distractors}})
    # Looking left green is cut off by the image border; looking at the tutor no object is in view.
    views = [((0.0, 0.75), {"red", "green"}), ((0.4, 0.5), {"red"}), ((-0.4, 1.0), {"red", "green"}), ((0.0, 0.0), set())]
    for (pan, tilt), in_view in views:
        rig.set_head(pan, tilt)
        assert set(rig.camera.capture().objects()) == in_view, (pan, tilt)
    assert set(rig.pom.objects) == {"red", "green"}


def test_the_tutors_head_is_found_when_the_robot_looks_up():
    rig = Rig(stacking_scene(0))
    rig.set_head(0.0, 0.0)
    parts = rig.camera.capture().tutor_parts()
    assert set(parts) == {"head", "left_hand", "right_hand"}
    assert rig.tutor_error("head", parts["head"]) < HEAD_TOLERANCE


def test_the_tutors_hands_are_found_on_their_own_sides():
    rig = Rig(stacking_scene(0))
    rig.set_head(0.0, 0.35)
    parts = rig.camera.capture().tutor_parts()
    assert set(parts) == {"left_hand", "right_hand"}
    for side in ("left_hand", "right_hand"):
        assert rig.tutor_error(side, parts[side]) < HAND_TOLERANCE, side
    assert parts["left_hand"][1] < parts["right_hand"][1]  # facing the robot, the tutor's left is the world's -y


@pytest.mark.parametrize(
    ("tutor", "pan", "tilt", "side"),
    [
        ({}, 0.6, 0.35, "right_hand"),
        ({}, -0.6, 0.35, "left_hand"),
        # The left arm reaches forward out of view; the robot looks down at the table, the
        # head seen last far above the image (projecting it into the image would flip sides).
        ({"l_shoulder_pitch": -1.3, "l_elbow": -0.2}, -0.2, 0.9, "right_hand"),
    ],
)
def test_a_lone_hand_takes_its_side_from_where_the_head_was_last_seen(tutor, pan, tilt, side):
    rig = Rig(stacking_scene(0))
    rig.set_head(0.0, 0.0)
    assert "head" in rig.camera.capture().tutor_parts()
    rig.set_tutor(**tutor)
    rig.set_head(pan, tilt)  # one hand in view, the head not
    parts = rig.camera.capture().tutor_parts()
    assert list(parts) == [side]
    assert rig.tutor_error(side, parts[side]) < HAND_TOLERANCE


def test_a_raised_left_hand_is_the_left_hand_not_the_head():
    rig = Rig(stacking_scene(0))
    rig.set_tutor(l_shoulder_pitch=-2.5)
    rig.set_head(0.0, -0.45)
    parts = rig.camera.capture().tutor_parts()
    assert set(parts) == {"head", "left_hand"}
    assert rig.tutor_error("head", parts["head"]) < HEAD_TOLERANCE
    assert rig.tutor_error("left_hand", parts["left_hand"]) < HAND_TOLERANCE
    assert parts["left_hand"][2] > parts["head"][2]


class RecordingMemory(PersistentObjectMemory):
    """A POM that records the tutor reports it gets."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.tutor_reports: list[tuple[dict[str, np.ndarray], float]] = []

    def observe_tutor(self, parts: dict[str, np.ndarray], time: float) -> None:
        self.tutor_reports.append((parts, time))


def test_the_tutor_is_reported_to_the_memory():
    rig = Rig(stacking_scene(0), pom_type=RecordingMemory)
    rig.set_head(0.0, 0.0)
    frame = rig.camera.capture()
    assert [(sorted(parts), time) for parts, time in rig.pom.tutor_reports] == [
        (sorted(frame.tutor_parts()), frame.time)
    ]
