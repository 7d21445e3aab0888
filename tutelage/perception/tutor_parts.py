"""The tutor's head and hands from skin-coloured blobs (paper Sect. 3.2).

Which blob is which, by the area it shows (in square metres, from its depth): a blob at
least as large as the geometric mean of the head's disc and the hand's broad face is
the head (the largest such one; size, not height, tells it from a raised hand); smaller
ones down to 0.3 of the hand's narrow side are hands (the two largest). Blobs larger
than three head discs are neither. The tutor faces the robot, so the
tutor's *left* hand is the one further to the *right* as the robot sees it: of two hands
the one further along the camera's x axis (image right, taken horizontally in the
world), of one hand the side it is on relative to the head (seen now, or where it was
last seen, which may be far out of view) or, before the head was ever seen, relative to
the optical axis. Blobs cut by the image border are not used.

Positions (world frame): the head is the centre of a sphere of the head's radius fitted
to the blob's surface points; a hand is the centroid of its surface points moved half
the hand's thickness further along the viewing ray (the centre of the hand; its palm
frame lies within half a thickness of it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tutelage.description.tutor import TutorDescription, builtin_tutor
from tutelage.rendering import mujoco
from tutelage.perception.camera_geometry import PinholeIntrinsics, transform_points
from tutelage.perception.color_segmentation import Blob

HEAD, LEFT_HAND, RIGHT_HAND = "head", "left_hand", "right_hand"


@dataclass(frozen=True)
class TutorAppearance:
    """What the camera knows of the tutor's looks, read from the tutor's model file.

    Attributes:
        skin_rgba: colour of head and hands.
        head_radius: radius [m] of the head's sphere.
        hand_size: full size [m] of the hand's box, sorted (thickness, width, length).
    """

    skin_rgba: tuple[float, float, float, float]
    head_radius: float
    hand_size: tuple[float, float, float]

    @classmethod
    def from_description(cls, tutor: TutorDescription | None = None) -> TutorAppearance:
        """Read the head's skin sphere and the hands' skin boxes from the tutor's model file (built-in by default).

        Raises:
            ValueError: if the head frame's body has no skin-coloured sphere, or a hand
                body no skin-coloured box.
        """
        tutor = builtin_tutor() if tutor is None else tutor
        spec = mujoco.MjSpec.from_file(str(tutor.mjcf_path))
        skin = np.asarray(tutor.skin_rgba[:3])

        def skin_geoms(body: mujoco.MjsBody, kind: mujoco.mjtGeom) -> list[mujoco.MjsGeom]:
            return [g for g in body.geoms if g.type == kind and np.allclose(g.rgba[:3], skin, atol=1e-3)]

        head = spec.site(tutor.head)
        spheres = skin_geoms(head.parent, mujoco.mjtGeom.mjGEOM_SPHERE)
        if not spheres:
            raise ValueError(
                f"{tutor.mjcf_path}: the body of the head frame {tutor.head!r} has no skin-coloured sphere"
            )
        sphere = min(spheres, key=lambda g: float(np.linalg.norm(np.asarray(g.pos) - np.asarray(head.pos))))
        sizes = []
        for arm in tutor.arms.values():
            boxes = skin_geoms(spec.body(arm.hand_body), mujoco.mjtGeom.mjGEOM_BOX)
            if not boxes:
                raise ValueError(f"{tutor.mjcf_path}: the hand body {arm.hand_body!r} has no skin-coloured box")
            sizes.append(sorted(2.0 * float(s) for s in boxes[0].size))
        hand = np.max(sizes, axis=0)
        return cls(tuple(tutor.skin_rgba), float(sphere.size[0]), (float(hand[0]), float(hand[1]), float(hand[2])))

    @property
    def head_area(self) -> float:
        """Area [m^2] the head shows the camera: its disc."""
        return math.pi * self.head_radius**2

    @property
    def hand_area(self) -> float:
        """Area [m^2] of the hand's broad face."""
        return self.hand_size[1] * self.hand_size[2]


@dataclass(frozen=True)
class TutorPart:
    """One part of the tutor the camera found: which, its blob and its world position (3,)."""

    label: str
    blob: Blob
    position: np.ndarray


def blob_area(blob: Blob, depth: np.ndarray, intrinsics: PinholeIntrinsics) -> float:
    """Area [m^2] of the surface a blob shows, each pixel (depth / focal)^2 (facing the camera)."""
    z = depth[blob.rows, blob.cols].astype(float)
    return float(np.sum((z / intrinsics.focal) ** 2))


def locate_tutor_parts(
    blobs: list[Blob],
    depth: np.ndarray,
    intrinsics: PinholeIntrinsics,
    camera_pose: np.ndarray,
    appearance: TutorAppearance,
    last_head: np.ndarray | None = None,
) -> list[TutorPart]:
    """The head and hands among skin blobs, with world positions (see the module docstring).

    Args:
        blobs: the skin blobs of one image.
        depth: the image's depth (H, W) [m].
        camera_pose: world pose (4, 4) of the camera's optical frame.
        last_head: where (3,) in the world the head was last seen, for telling a lone
            hand's side while the head is out of view.
    """
    whole = [b for b in blobs if not b.touches_border(intrinsics.width, intrinsics.height)]
    areas = {id(b): blob_area(b, depth, intrinsics) for b in whole}
    head_threshold = math.sqrt(appearance.head_area * appearance.hand_area)
    smallest = 0.3 * appearance.hand_size[0] * appearance.hand_size[2]
    largest = 3.0 * appearance.head_area
    heads = [b for b in whole if head_threshold <= areas[id(b)] <= largest]
    hands = sorted((b for b in whole if smallest <= areas[id(b)] < head_threshold), key=lambda b: -areas[id(b)])[:2]
    parts = []
    reference = camera_pose[:3, 3] if last_head is None else last_head
    if heads:
        head = max(heads, key=lambda b: areas[id(b)])
        reference = _sphere_centre(_points(head, depth, intrinsics, camera_pose), camera_pose, appearance.head_radius)
        parts.append(TutorPart(HEAD, head, reference))
    right = camera_pose[:3, 0] * [1.0, 1.0, 0.0]
    right /= np.linalg.norm(right)
    behind = 0.25 * (appearance.hand_size[0] + appearance.hand_size[1])
    found = []
    for blob in hands:
        centroid = _points(blob, depth, intrinsics, camera_pose).mean(axis=0)
        ray = centroid - camera_pose[:3, 3]
        found.append((blob, centroid + behind * ray / np.linalg.norm(ray)))
    if len(found) == 2:
        found.sort(key=lambda hand: -float(hand[1] @ right))
        sides = [LEFT_HAND, RIGHT_HAND]
    else:
        sides = [LEFT_HAND if (position - reference) @ right > 0.0 else RIGHT_HAND for _, position in found]
    parts += [TutorPart(side, blob, position) for side, (blob, position) in zip(sides, found, strict=True)]
    return parts


def _points(blob: Blob, depth: np.ndarray, intrinsics: PinholeIntrinsics, camera_pose: np.ndarray) -> np.ndarray:
    """World points (N, 3) of a blob's pixels."""
    return transform_points(camera_pose, intrinsics.back_project(blob.cols, blob.rows, depth[blob.rows, blob.cols]))


def _sphere_centre(points: np.ndarray, camera_pose: np.ndarray, radius: float, scale: float = 0.005) -> np.ndarray:
    """Centre (3,) of the sphere of `radius` best fitting surface points (N, 3) (Huber-weighted Gauss-Newton).

    Starts behind the points' centroid by 2/3 of the radius along the viewing ray (the
    mean depth of a hemisphere's visible surface).
    """
    centroid = points.mean(axis=0)
    ray = centroid - camera_pose[:3, 3]
    centre = centroid + (2.0 / 3.0) * radius * ray / np.linalg.norm(ray)
    for _ in range(10):
        offset = points - centre
        distance = np.maximum(np.linalg.norm(offset, axis=1), 1e-9)
        residual = distance - radius
        jacobian = -offset / distance[:, None]
        weights = np.minimum(1.0, scale / np.maximum(np.abs(residual), 1e-12))
        jw = jacobian * weights[:, None]
        step = -np.linalg.solve(jw.T @ jacobian + 1e-9 * np.eye(3), jw.T @ residual)
        centre = centre + step
        if np.linalg.norm(step) < 1e-5:
            break
    return centre
