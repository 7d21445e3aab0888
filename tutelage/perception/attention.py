"""Attention-based gazing: the gaze point of eq. (2) (paper Sect. 3.6).

    p_g = sum_i p_i s_i w_i / sum_i s_i w_i,  over the objects i with conf_i > c_s,

with s_i the saliency and w_i a weight that grows for objects near the border of the
camera's field of view, so that the robot keeps every salient object in view. The
tutor's hands join the sum with a saliency that grows with their speed (a gesturing
hand draws the eye, and the robot must see it to read the gesture) or with the time no
sensor has reported them (a lost hand is looked for where the tutor model holds it:
demonstrations and postures both come from the hands), and the tutor's
head with its own weight, raised strongly while the robot waits for the tutor's
answer, so the robot then looks at the tutor. Salient objects the robot has looked away
from for long (their confidence is low) are looked back for while they are out of view.
When nothing is salient the robot looks in a default direction (the middle of the table); when it waits for
the tutor before it has ever seen the tutor, it looks where a tutor would stand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tutelage.memory.pom import PersistentObjectMemory
from tutelage.perception.saliency import Saliency


@dataclass(frozen=True)
class GazeSettings:
    """Constants of the gaze point.

    Attributes:
        confidence: c_s, the confidence an object needs to attract the gaze.
        border_gain: how much the weight rises at the border of the field of view.
        border_start: fraction of the half field of view where the rise starts.
        look_back_saliency: an object whose confidence is below `confidence` still draws the
            gaze where the memory holds it when it is out of the camera's view and at least this
            salient: the robot looks back for what it found important after it looked away
            (at the tutor, waiting for an answer). One in view that it does not see draws nothing.
        hand_saliency: a tutor hand's saliency at `hand_speed` or faster (less when slower),
            or when no sensor has reported it for `lost_hand_after` + `lost_hand_ramp`
            seconds (rising from 0 at `lost_hand_after`).
        head_saliency: the tutor head's saliency in the sum.
        head_weight: its weight normally, `waiting_head_weight` while waiting (the robot
            looks at the tutor) and `expecting_head_weight` while expecting (the tutor is
            kept in view beside the salient objects: a posture may come, or a demonstration).
        default: where to look when nothing is salient (world, (3,)).
        tutor_default: where to look for a tutor not seen yet (world, (3,)).
    """

    confidence: float = 0.5
    border_gain: float = 3.0
    border_start: float = 0.5
    hand_saliency: float = 0.4
    hand_speed: float = 0.3
    lost_hand_after: float = 1.0
    lost_hand_ramp: float = 1.0
    look_back_saliency: float = 0.3
    head_saliency: float = 0.15
    head_weight: float = 0.0
    waiting_head_weight: float = 400.0
    expecting_head_weight: float = 10.0
    default: tuple[float, float, float] = (0.5, 0.0, 0.72)
    tutor_default: tuple[float, float, float] = (0.95, 0.0, 1.55)


class Attention:
    """Computes the gaze point from saliency, confidence and the camera's view.

    Args:
        pom: the memory (object poses, confidences, the camera frame, the tutor).
        saliency: the saliency mechanism.
        camera_frame: the camera's optical frame in the POM tree (z forward).
        fovy_deg: the camera's vertical field of view [deg] (the horizontal one follows
            from `aspect`).
    """

    def __init__(
        self,
        pom: PersistentObjectMemory,
        saliency: Saliency,
        camera_frame: str,
        fovy_deg: float,
        aspect: float = 4.0 / 3.0,
        settings: GazeSettings = GazeSettings(),
    ) -> None:
        self.pom = pom
        self.saliency = saliency
        self.camera_frame = camera_frame
        self.half_fov = np.array([math.atan(aspect * math.tan(math.radians(fovy_deg) / 2.0)), math.radians(fovy_deg) / 2.0])
        self.settings = settings
        self.waiting_for_tutor = False
        self.expecting_tutor = False
        self.gaze_point = np.array(settings.default, dtype=float)
        self.target = "default"

    def border_weight(self, point: np.ndarray) -> float:
        """w_i of a world point (3,): 1 in the middle of the view, up to 1 + border_gain at and beyond its border."""
        return float(self.border_weights(np.asarray(point, dtype=float)[None])[0])

    def border_weights(self, points: np.ndarray) -> np.ndarray:
        """`border_weight` of world points, shape (n, 3) -> (n,)."""
        rise = (self.off_centre(points) - self.settings.border_start) / (1.0 - self.settings.border_start)
        return 1.0 + self.settings.border_gain * np.clip(rise, 0.0, 1.0)

    def off_centre(self, points: np.ndarray) -> np.ndarray:
        """How far world points (n, 3) are off the view's centre, (n,): the larger of their horizontal
        and vertical angles from the optical axis over the half field of view (beyond 1: out of
        view; behind the camera: inf)."""
        camera = self.pom.pose(self.camera_frame)
        local = (points - camera[:3, 3]) @ camera[:3, :3]
        depth = np.maximum(local[:, 2], 1e-6)
        angles = (np.abs(np.arctan2(local[:, :2], depth[:, None])) / self.half_fov).max(axis=1)
        angles[local[:, 2] <= 1e-6] = np.inf
        return angles

    def _lost(self, side: str) -> float:
        """0 while the tutor's hand on `side` is reported (or was never), rising to 1 as it stays unreported."""
        percept = self.pom.tutor_percepts.get(f"{side}_hand")
        if percept is None:
            return 0.0
        unseen = self.pom.time - percept.time - self.settings.lost_hand_after
        return float(np.clip(unseen / self.settings.lost_hand_ramp, 0.0, 1.0))

    def update(self) -> np.ndarray:
        """The gaze point now, world (3,); also kept in `gaze_point`, and what dominates it in `target`."""
        settings = self.settings
        if self.waiting_for_tutor and self.pom.tutor is None:
            self.gaze_point, self.target = np.array(settings.tutor_default, dtype=float), "tutor (expected)"
            return self.gaze_point
        points, weights, names = [], [], []  # the points' weights before the border weight
        remembered = []  # salient objects no sensor has reported for long: looked back for if out of view
        for name, value in self.saliency.values.items():
            if value <= 0.0:
                continue
            centre = self.pom.pose(name)[:3, 3] + [0.0, 0.0, 0.5 * self.pom.description(name).height]
            if self.pom.confidence(name) > settings.confidence:
                points.append(centre)
                weights.append(value)
                names.append(name)
            elif value >= settings.look_back_saliency:
                remembered.append((name, centre, value))
        if remembered:
            out_of_view = self.off_centre(np.array([centre for _, centre, _ in remembered])) > 1.0
            for (name, centre, value), out in zip(remembered, out_of_view):
                if out:
                    points.append(centre)
                    weights.append(value)
                    names.append(name)
        if self.pom.tutor is not None:
            for side in ("left", "right"):
                activity = max(min(1.0, self.saliency.hand_speed(side) / settings.hand_speed), self._lost(side))
                if activity > 0.0:
                    points.append(self.pom.tutor.parts[f"{side}_hand"])
                    weights.append(settings.hand_saliency * activity)
                    names.append(f"tutor.{side}_hand")
        if points:
            weights = list(np.array(weights) * self.border_weights(np.array(points)))
        head_weight = (settings.waiting_head_weight if self.waiting_for_tutor
                       else settings.expecting_head_weight if self.expecting_tutor else settings.head_weight)
        if self.pom.tutor is not None and head_weight > 0.0:
            points.append(self.pom.tutor.parts["head"])
            weights.append(settings.head_saliency * head_weight)
            names.append("tutor.head")
        if not weights or sum(weights) <= 0.0:
            self.gaze_point, self.target = np.array(settings.default, dtype=float), "default"
            return self.gaze_point
        weights = np.array(weights)
        self.gaze_point = (np.array(points) * weights[:, None]).sum(axis=0) / weights.sum()
        self.target = names[int(np.argmax(weights))]
        return self.gaze_point
