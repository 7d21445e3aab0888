"""The robot's head camera as a sensor: RGB-D images to object poses and the tutor's head and hands.

Each frame (at the camera's rate):

1. MuJoCo renders colour and depth from the robot's head camera.
2. Every known object's colour and the tutor's skin are segmented by hue
   (`color_segmentation`); connected components are the blobs.
3. A blob's pixels are back-projected with their depth to 3-D points in the camera's
   optical frame and moved into the world with the camera pose from the robot's *own*
   kinematics (the POM's tree at the last encoder reading: ego-motion compensation).
4. The object's tilt about the camera's optical axis comes from the blob's image moments
   against the moments of its predicted upright silhouette (`object_pose`); its position
   (and, for shapes not symmetric about their axis, its yaw) from fitting its known
   shape to the points.
5. A blob is that object only if it is not cut off by the image border, the fit is good
   and its area is close to the area the object should show at that pose: much smaller
   means occluded, much larger means merged with something of its colour. Objects
   without such a blob (out of view, hidden, occluded) are not updated.
6. Objects are reported with `pom.observe`, the tutor's head and hands with
   `pom.observe_tutor`; a known object that should be in plain sight but is not
   found is reported with `pom.missed` (hidden).

The sensor reads only the rendered images and the POM (the camera's pose, the known
objects' descriptions, their last poses to match same-coloured objects).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from tutelage.memory.pom import PersistentObjectMemory, feature_frame
from tutelage.perception.camera_geometry import PinholeIntrinsics, inverse_transform_points, transform_points
from tutelage.perception.color_segmentation import Blob, ColorModel, ColorSegmenter, ColorThresholds, principal_axis
from tutelage.perception.object_pose import fit_pose, object_rotation, silhouette, tilt_from_image_angle, yaw_of
from tutelage.perception.object_shape import ObjectShape, rotation_z
from tutelage.perception.tutor_parts import HEAD, TutorAppearance, locate_tutor_parts
from tutelage.scenarios.world import World

SKIN = "tutor:skin"
HAND_COVER = 0.25
"""A moving tutor hand this close [m] to an unseen object is taken to handle (and cover) it."""
CARRY_REACH = 0.12
"""A handling tutor hand this close [m] to the centre of an object it covers is taken to carry it."""
HANDLING_SPAN = 0.03
HANDLING_WINDOW = 0.5
"""A tutor hand that moved over HANDLING_SPAN [m] within HANDLING_WINDOW [s] is handling what it is near."""
IN_FRONT = 0.05
"""Depth differences [m] smaller than this are the same surface."""
TOP_IN_FRONT = 0.015
"""[m] something this much nearer than a point of an object's top face hides it (the top face's
depth is known to the pose's few millimetres, unlike the depth of what shows in front of a centre)."""
UPRIGHT = math.cos(math.radians(30.0))
"""An object whose axis is within 30 deg of the vertical stands upright: the camera above sees all its top face."""


@dataclass(frozen=True)
class DetectionLimits:
    """When a blob counts as an object and how its angle is read.

    Attributes:
        min_visible: the least blob area as a fraction of the predicted silhouette's;
            smaller blobs are occluded. (Blobs cut off by the image border are never
            taken: what is left of them does not place the object reliably.)
        max_oversize: the largest such fraction; larger blobs hold more than the object.
        max_rms: the largest robust RMS [m] of the points' distances to the fitted shape.
        min_inliers: the least fraction of points within 4 mm of the fitted shape.
        min_points: the least number of pixels with depth in a blob.
        max_range: pixels farther than this [m] have no depth (the background).
        min_elongation: below this elongation (of the blob or of its prediction) the
            image moments give no angle and the object is taken upright.
        upright_tolerance: tilts smaller than this [rad] are taken as upright (noise).
        fit_points: about this many points (evenly drawn) enter the shape fit.
    """

    min_visible: float = 0.5
    max_oversize: float = 1.6
    max_rms: float = 0.006
    min_inliers: float = 0.6
    min_points: int = 30
    max_range: float = 5.0
    min_elongation: float = 1.25
    upright_tolerance: float = math.radians(6.0)
    fit_points: int = 150


@dataclass(frozen=True)
class Detection:
    """A blob the camera recognised as an object or a part of the tutor.

    Attributes:
        label: the object's name, or "head", "left_hand", "right_hand" (the tutor's own sides).
        bbox: (u, v, width, height) [pixels] of the blob's bounding box.
        centroid: the blob's mean pixel (u, v).
        area: the blob's pixel count.
        position: world position (3,) [m]: an object's frame origin (bottom centre), a
            tutor part's centre.
        angle: tilt [rad] about the camera's optical axis (see `object_pose`); 0 for
            the tutor's parts.
        pose: the object's world pose (4, 4); None for the tutor's parts.
        expected_area: pixels the object's silhouette covers at that pose; None for the tutor.
    """

    label: str
    bbox: tuple[int, int, int, int]
    centroid: tuple[float, float]
    area: int
    position: np.ndarray
    angle: float = 0.0
    pose: np.ndarray | None = None
    expected_area: float | None = None


@dataclass(frozen=True)
class Rejection:
    """A blob of an object's colour that was not taken for it, and why.

    Attributes:
        label: the object whose colour the blob has (the first of them if several share it).
        bbox: (u, v, width, height) [pixels]; area: its pixel count.
        reason: why it was not taken (cut off, occluded, a bad fit, ...).
    """

    label: str
    bbox: tuple[int, int, int, int]
    area: int
    reason: str


@dataclass(frozen=True)
class CameraFrame:
    """One processed image of the head camera.

    Attributes:
        time: simulated time [s] the image was taken.
        rgb: colour image (H, W, 3) uint8.
        depth: depth image (H, W) float32 [m] along the optical axis.
        camera_pose: world pose (4, 4) of the optical frame (from the robot's kinematics).
        detections: the objects and tutor parts found.
        rejected: blobs of object colours not taken for their object.
    """

    time: float
    rgb: np.ndarray
    depth: np.ndarray
    camera_pose: np.ndarray
    detections: list[Detection] = field(default_factory=list)
    rejected: list[Rejection] = field(default_factory=list)

    def objects(self) -> dict[str, Detection]:
        """The detected objects by name."""
        return {d.label: d for d in self.detections if d.pose is not None}

    def tutor_parts(self) -> dict[str, np.ndarray]:
        """World positions (3,) of the tutor's parts seen, by "head", "left_hand", "right_hand"."""
        return {d.label: d.position for d in self.detections if d.pose is None}


class HeadCamera:
    """The robot's head camera: renders RGB-D at `rate_hz` and reports what it recognises to the POM.

    Args:
        world: the simulated world that renders the images (nothing else is read from it).
        pom: the memory: the camera's pose comes from its tree (call the joint encoders
            first in the same period), the objects to look for from its known objects,
            and detections go back into it.
        width, height: image size [pixels].
        rate_hz: frames per simulated second.
        tutor: the tutor's looks (the built-in tutor's by default).
        thresholds: colour tolerances.
        limits: when a blob counts as an object.
    """

    def __init__(
        self,
        world: World,
        pom: PersistentObjectMemory,
        width: int = 320,
        height: int = 240,
        rate_hz: float = 10.0,
        tutor: TutorAppearance | None = None,
        thresholds: ColorThresholds = ColorThresholds(),
        limits: DetectionLimits = DetectionLimits(),
    ) -> None:
        if rate_hz <= 0:
            raise ValueError(f"camera rate must be positive, got {rate_hz} Hz")
        head = pom.robot.description.head
        self.world = world
        self.pom = pom
        self.camera = head.camera
        self.optical_frame = head.optical_frame
        self.intrinsics = PinholeIntrinsics.from_fovy(width, height, head.fovy_deg)
        self.period = 1.0 / rate_hz
        self.tutor = TutorAppearance.from_description() if tutor is None else tutor
        self.limits = limits
        self.shapes = {name: ObjectShape(d) for name, d in pom.known_objects.items()}
        # One colour model per distinct colour; objects of the same colour share it.
        self.colours: dict[str, list[str]] = {}
        models = []
        for name, description in pom.known_objects.items():
            owner = next(
                (label for label, names in self.colours.items() if pom.known_objects[label].rgba == description.rgba),
                None,
            )
            if owner is None:
                self.colours[name] = [name]
                models.append(ColorModel.from_rgba(name, description.rgba, thresholds))
            else:
                self.colours[owner].append(name)
        models.append(ColorModel.from_rgba(SKIN, self.tutor.skin_rgba, thresholds))
        self.segmenter = ColorSegmenter(models)
        self._origin: float | None = None
        self._next_time = 0.0
        self._last_head: np.ndarray | None = None
        self._hand_history: dict[str, deque[tuple[float, np.ndarray]]] = {}
        self.last_frame: CameraFrame | None = None

    # -- the sensor ----------------------------------------------------------------------

    def sense(self) -> CameraFrame | None:
        """Take, process and report a frame if one is due by the camera's rate; None otherwise.

        Frames fall on the grid first_frame_time + k / rate_hz; a late call takes the
        frame then and the next one at the next grid time. In a blackout of the world's
        sensors (`World.sensors_dark`) it takes none.
        """
        now = self.world.time
        if self.world.sensors_dark:
            return None
        if self._origin is None:
            self._origin = now
        elif now < self._next_time - 1e-9:
            return None
        self._next_time = self._origin + (math.floor((now - self._origin) / self.period + 1e-6) + 1) * self.period
        return self.capture()

    def capture(self) -> CameraFrame:
        """Take, process and report a frame now, whatever the rate."""
        rgb, depth = self.render()
        frame = self.detect(rgb, depth, self.pom.tree.pose(self.optical_frame), self.world.time)
        self.report(frame)
        self.last_frame = frame
        return frame

    def render(self) -> tuple[np.ndarray, np.ndarray]:
        """The camera's image now: colour (H, W, 3) uint8 and depth (H, W) float32 [m]."""
        return self.world.render(self.camera, self.intrinsics.width, self.intrinsics.height)

    def report(self, frame: CameraFrame) -> None:
        """Put a frame's detections into the POM: objects by `observe`, the tutor by `observe_tutor`.

        A known object that is not detected although it should show is reported as
        missed (`_sight`): it has been taken out of sight (hidden); one that something
        covers is reported covered (`pom.covered`). One that a tutor's hand covers while
        handling it moves with that hand (`_carrier`), and is missed where it would be out
        of the image, or uncovered once the hand is still.
        """
        detected = frame.objects()
        for name, detection in detected.items():
            self.pom.observe(name, detection.pose, frame.time)
        handling = self._handling_hands(frame.time)
        for name in self.pom.objects:
            if name in detected:
                continue
            carrier = self._carrier(name, handling, frame)
            if carrier is not None:
                self.pom.carried_by_tutor(name, carrier, frame.time)
                # Carried out of the image, or uncovered where a hand that no longer moves put it: gone from sight.
                view = self._view(name, frame)
                gone = view is None or (carrier not in handling and self._in_front(frame, *view) != "other")
            else:
                sight = self._sight(name, frame, list(handling.values()))
                gone = sight == "should show"
                if sight == "covered":
                    self.pom.covered(name, frame.time)
            if gone:
                self.pom.missed(name, frame.time)
        parts = frame.tutor_parts()
        if parts:
            self.pom.observe_tutor(parts, frame.time)

    def _handling_hands(self, time: float) -> dict[str, np.ndarray]:
        """The tutor's hands by side (world (3,), as the tutor model has them) that moved over
        `HANDLING_SPAN` [m] within the last `HANDLING_WINDOW` seconds (a speed from two frames
        would alias a shake)."""
        tutor = self.pom.tutor
        if tutor is None:
            return {}
        moving = {}
        for side in ("left", "right"):
            part = tutor.parts[f"{side}_hand"]
            history = self._hand_history.setdefault(side, deque())
            history.append((time, part.copy()))
            while time - history[0][0] > HANDLING_WINDOW:
                history.popleft()
            positions = np.array([p for _, p in history])
            if np.max(np.ptp(positions, axis=0)) > HANDLING_SPAN:
                moving[side] = part
        return moving

    def _carrier(self, name: str, handling: dict[str, np.ndarray], frame: CameraFrame) -> str | None:
        """The side of the tutor's hand that carries unseen object `name`, or None.

        A carry goes on while the object stays unseen; one begins when a handling hand
        is within `CARRY_REACH` of the centre of an object in the image (the hand covers
        what it grips), unless that hand carries another object already: a hand setting
        what it carries down on an object covers the one below, and does not grip it
        too. An object the robot holds is never the tutor's.
        """
        if self.pom.tutor is None or self.pom.holder(name) is not None:
            return None
        carrier = self.pom.carrier(name)
        view = self._view(name, frame)
        if carrier is not None or view is None:
            return carrier
        near = {side: float(np.linalg.norm(hand - view[0])) for side, hand in handling.items()}
        side = min(near, key=near.get, default=None)
        if side is None or near[side] >= CARRY_REACH:
            return None
        return None if any(self.pom.carrier(other) == side for other in self.pom.objects if other != name) else side

    def _sight(self, name: str, frame: CameraFrame, handling: list[np.ndarray]) -> str:
        """Why object `name`, not detected in `frame`, is not seen, were it where it was last seen.

        "out of view" if its last known centre does not project into the image; "handled"
        if a moving tutor hand is within `HAND_COVER` of it (the tutor handles it and the
        hand covers it); "covered" if the depth image shows something in front of it other
        than the table (a hand, an arm, another object), or in front of part of its top face
        (what the robot carries, lowered over it, leaves too little of it to fit); else
        "should show": it has been taken out of sight (an object gone below the table's edge
        is hidden).
        """
        view = self._view(name, frame)
        if view is None:
            return "out of view"
        if any(np.linalg.norm(hand - view[0]) < HAND_COVER for hand in handling):
            return "handled"
        covered = self._in_front(frame, *view) == "other" or self._top_hidden(name, frame)
        return "covered" if covered else "should show"

    def _top_hidden(self, name: str, frame: CameraFrame) -> bool:
        """Whether the depth image shows something nearer than `TOP_IN_FRONT` in front of a
        point of object `name`'s top face, where the POM has it: its centre, and its corners
        halfway in to it. Only for an upright object: a tilted one may hide its own top face."""
        pose = self.pom.pose(name)
        if pose[2, 2] < UPRIGHT:
            return False
        corners = self.pom.description(name).proxy.corners()
        top = corners[corners[:, 2] > corners[:, 2].max() - 1e-9]
        centre = top.mean(axis=0)
        points = np.vstack([centre, 0.5 * (top + centre)])
        local = inverse_transform_points(frame.camera_pose, transform_points(pose, points))
        local = local[local[:, 2] > 0.1]
        pixels = np.round(self.intrinsics.project(local)).astype(int)
        inside = (pixels[:, 0] >= 0) & (pixels[:, 0] < self.intrinsics.width) & \
                 (pixels[:, 1] >= 0) & (pixels[:, 1] < self.intrinsics.height)
        seen = frame.depth[pixels[inside, 1], pixels[inside, 0]]
        return bool(np.any(seen < local[inside, 2] - TOP_IN_FRONT))

    def _view(
        self, name: str, frame: CameraFrame, margin: int = 8
    ) -> tuple[np.ndarray, np.ndarray, tuple[int, int]] | None:
        """Where object `name`'s centre, as the POM has it, is for `frame`: world (3,), camera
        frame (3,) and pixel (u, v); None if behind the camera or within `margin` pixels of the
        image border or beyond."""
        centre = self.pom.pose(feature_frame(name, "center"))[:3, 3]
        local = inverse_transform_points(frame.camera_pose, centre[None])[0]
        if local[2] <= 0.1:
            return None
        u, v = self.intrinsics.project(local[None])[0]
        if not (margin <= u < self.intrinsics.width - margin and margin <= v < self.intrinsics.height - margin):
            return None
        return centre, local, (int(round(u)), int(round(v)))

    def _in_front(self, frame: CameraFrame, centre: np.ndarray, local: np.ndarray, pixel: tuple[int, int]) -> str:
        """What the depth image shows in front of a point in the image (as `_view` gives it):
        "nothing", "static" (the table) or "other" (a hand, another object)."""
        seen = float(frame.depth[pixel[1], pixel[0]])
        if seen > local[2] - IN_FRONT:
            return "nothing"
        ray = (centre - frame.camera_pose[:3, 3]) / local[2]  # world step per metre of depth
        static = any(abs(seen - depth) < IN_FRONT for depth in self._static_depths(frame.camera_pose[:3, 3], ray))
        return "static" if static else "other"

    def _static_depths(self, origin: np.ndarray, ray: np.ndarray) -> list[float]:
        """Depths at which the ray origin + d * ray enters the POM's static boxes (the table)."""
        depths = []
        for element in self.pom.static.values():
            if element.part.shape.kind != "box":
                continue
            local_origin = element.pose[:3, :3].T @ (origin - element.pose[:3, 3])
            local_ray = element.pose[:3, :3].T @ ray
            half = np.asarray(element.part.shape.size)
            with np.errstate(divide="ignore", invalid="ignore"):
                t1, t2 = (-half - local_origin) / local_ray, (half - local_origin) / local_ray
            near, far = np.nanmax(np.minimum(t1, t2)), np.nanmin(np.maximum(t1, t2))
            if near <= far and far > 0.0:
                depths.append(float(max(near, 0.0)))
        return depths

    # -- processing ----------------------------------------------------------------------

    def detect(self, rgb: np.ndarray, depth: np.ndarray, camera_pose: np.ndarray, time: float) -> CameraFrame:
        """Everything recognised in one image taken from `camera_pose` (4, 4) at `time` [s].

        Args:
            rgb: colour (H, W, 3) uint8.
            depth: depth (H, W) [m] along the optical axis.
            camera_pose: world pose of the optical frame when the image was taken.
        """
        blobs = self.segmenter.blobs(rgb)
        frame = CameraFrame(time, rgb, depth, camera_pose)
        for label, names in self.colours.items():
            self._recognise(names, blobs[label], depth, camera_pose, frame)
        for part in locate_tutor_parts(blobs[SKIN], depth, self.intrinsics, camera_pose, self.tutor, self._last_head):
            frame.detections.append(
                Detection(part.label, part.blob.bbox, part.blob.centroid, part.blob.area, part.position)
            )
            if part.label == HEAD:
                self._last_head = part.position
        return frame

    def _recognise(
        self, names: list[str], blobs: list[Blob], depth: np.ndarray, camera_pose: np.ndarray, frame: CameraFrame
    ) -> None:
        """Estimate the objects of one colour from its blobs and match blobs to objects.

        Every blob (the largest few) is tried as every object of the colour. Objects the
        POM already holds take the accepted blob nearest their last pose first; the
        others take the largest accepted blobs left.
        """
        known = {n: self.pom.pose(n) for n in names if n in self.pom.objects}
        candidates: list[tuple[tuple[int, float], int, Detection]] = []
        reasons: dict[int, str] = {}
        for i, blob in enumerate(blobs[: len(names) + 2]):
            for name in names:
                result = self._estimate(name, blob, depth, camera_pose, known.get(name))
                if isinstance(result, str):
                    reasons.setdefault(i, result)
                    continue
                key = (
                    (0, float(np.linalg.norm(result.position - known[name][:3, 3])))
                    if name in known
                    else (1, -blob.area)
                )
                candidates.append((key, i, result))
        taken_blobs: set[int] = set()
        taken_names: set[str] = set()
        for _, i, detection in sorted(candidates, key=lambda c: c[0]):
            if i not in taken_blobs and detection.label not in taken_names:
                frame.detections.append(detection)
                taken_blobs.add(i)
                taken_names.add(detection.label)
        for i, blob in enumerate(blobs[: len(names) + 2]):
            if i not in taken_blobs:
                reason = reasons.get(i, "every object of its colour matched another blob")
                frame.rejected.append(Rejection(blob.label, blob.bbox, blob.area, reason))

    def _estimate(
        self, name: str, blob: Blob, depth: np.ndarray, camera_pose: np.ndarray, last_pose: np.ndarray | None
    ) -> Detection | str:
        """The pose of object `name` if `blob` is it, or why not.

        Upright fit first (its predicted silhouette is what the blob's moments are
        compared with); if the moments say the object is tilted, a second fit starts
        from that tilt and refines it with the position.

        Args:
            last_pose: the object's pose (4, 4) in the POM, if it holds it (its yaw is
                kept for shapes symmetric about their axis and is the first guess for others).
        """
        limits, intrinsics, shape = self.limits, self.intrinsics, self.shapes[name]
        if blob.touches_border(intrinsics.width, intrinsics.height):
            return "cut off by the image border"
        z = depth[blob.rows, blob.cols]
        near = z < limits.max_range
        if near.sum() < limits.min_points:
            return f"{int(near.sum())} pixels with depth, fewer than {limits.min_points}"
        points = transform_points(camera_pose, intrinsics.back_project(blob.cols[near], blob.rows[near], z[near]))
        points = points[:: max(1, points.shape[0] // limits.fit_points)]
        optical_axis = camera_pose[:3, 2]
        yaw = 0.0 if last_pose is None else yaw_of(last_pose[:3, :3], optical_axis)
        guess = np.eye(4)
        guess[:3, :3] = rotation_z(yaw)
        guess[:3, 3] = self._initial_position(shape, points, guess[:3, :3], camera_pose)
        # A lenient area check before any fitting: the guess may be a centimetre off.
        predicted = silhouette(shape, guess, camera_pose, intrinsics)
        if not 0.5 * limits.min_visible * predicted.sum() <= blob.area <= 2.0 * limits.max_oversize * predicted.sum():
            return self._area_mismatch(name, blob, float(predicted.sum()))
        fit = fit_pose(shape, points, optical_axis, guess[:3, 3], yaw)
        predicted = silhouette(shape, fit.pose, camera_pose, intrinsics)
        tilt = self._tilt(shape, blob, predicted, fit.pose, camera_pose)
        if tilt != 0.0:
            yaw = yaw_of(fit.pose[:3, :3], optical_axis)
            start = self._initial_position(shape, points, object_rotation(optical_axis, tilt, yaw), camera_pose)
            fit = fit_pose(shape, points, optical_axis, start, yaw, tilt, fit_tilt=True, search_yaw=False)
            predicted = silhouette(shape, fit.pose, camera_pose, intrinsics)
        if fit.rms > limits.max_rms or fit.inliers < limits.min_inliers:
            fit_quality = f"RMS {1000 * fit.rms:.1f} mm, {100 * fit.inliers:.0f} % inliers"
            return f"its points do not fit {name!r}'s shape ({fit_quality})"
        expected = float(predicted.sum())
        if not limits.min_visible * expected <= blob.area <= limits.max_oversize * expected:
            return self._area_mismatch(name, blob, expected)
        return Detection(
            name, blob.bbox, blob.centroid, blob.area, fit.pose[:3, 3].copy(), fit.tilt, fit.pose, expected
        )

    @staticmethod
    def _area_mismatch(name: str, blob: Blob, expected: float) -> str:
        return f"{blob.area} pixels where {name!r} would show {expected:.0f} (occluded, cut off or merged)"

    @staticmethod
    def _initial_position(
        shape: ObjectShape, points: np.ndarray, rotation: np.ndarray, camera_pose: np.ndarray
    ) -> np.ndarray:
        """A first guess (3,) of the object's frame origin from its visible points (N, 3) in the world.

        Along the object's axis (`rotation`'s z), the highest point is taken as its top
        (seen from above, the top is in view). Across it, the points' centroid moved a
        footprint radius away from the camera: the axis lies less than that behind the
        visible surface, and a start behind it brings the fit onto the outside of a thin
        wall, not onto its inside.
        """
        up = rotation[:, 2]
        centroid = points.mean(axis=0)
        away = centroid - camera_pose[:3, 3]
        away -= (away @ up) * up
        norm = np.linalg.norm(away)
        push = shape.footprint_radius * away / norm if norm > 1e-9 else np.zeros(3)
        return centroid + push + (float(np.max(points @ up)) - shape.top - centroid @ up) * up

    def _tilt(
        self, shape: ObjectShape, blob: Blob, predicted: np.ndarray, upright: np.ndarray, camera_pose: np.ndarray
    ) -> float:
        """The object's tilt [rad] about the optical axis from the blob's image moments (0: upright).

        The blob's major axis is compared with that of `predicted` (H, W), the object's
        silhouette at its `upright` world pose (4, 4); the image turn between them is
        converted into the turn about the optical axis that turns the projected up
        axis by as much (exact under perspective at the object's centre).
        """
        if not predicted.any():
            return 0.0
        predicted_angle, predicted_elongation = principal_axis(predicted)
        measured_angle, measured_elongation = principal_axis(blob.mask())
        if min(predicted_elongation, measured_elongation) < self.limits.min_elongation:
            return 0.0
        turn = (measured_angle - predicted_angle + math.pi / 2) % math.pi - math.pi / 2
        to_camera = np.linalg.inv(camera_pose)
        centre = transform_points(to_camera @ upright, shape.center[None, :])[0]
        up = to_camera[:3, :3] @ upright[:3, 2]
        du, dv = self.intrinsics.image_direction(centre, up)
        tilt = tilt_from_image_angle(self.intrinsics, centre, up, math.atan2(dv, du) + turn)
        if tilt is None or abs(tilt) < self.limits.upright_tolerance:
            return 0.0
        return tilt
