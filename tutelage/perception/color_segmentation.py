"""Colour segmentation of uniformly coloured things by hue, with thresholds derived from their rgba.

The lighting model behind the thresholds: every light of the world is white, so a
surface of colour c = (r, g, b) in [0, 1] renders as p = clip(a c + b 1), where a > 0
is its shading (ambient plus diffuse) and b >= 0 the white of a specular highlight.
Under that model, for a class of colour c with hue h_c, saturation s_c and value v_c:

- the hue of p is h_c exactly while no channel clips (a scales the chroma, b adds white),
  up to the 8-bit quantisation, whose hue error grows as 1 / chroma of the pixel: a
  pixel matches if |hue - h_c| <= max(min_hue_tolerance, hue_noise * 60 / 255 / chroma);
- its saturation s_c a c_max / (a c_max + b) is at most s_c (plus quantisation) and, off
  strong highlights, at least (1 - max_highlight) s_c;
- its value a v_c + b is at least min_shading v_c;
- where the brightest channel clips (value 1), the hue moves away from that channel's
  primary towards the hue of c with its middle channel raised to the brightest one (for
  skin (0.87, 0.68, 0.55): from 24 deg towards 60 deg, yellow); such pixels match on that
  hue interval with a saturation of at most s_c.

An unclipped pixel takes the label of the best-matching colour (the smallest hue
distance in units of its tolerance) or none; a clipped one every label it fits, and it
counts only within a blob of unclipped pixels (see `ColorSegmenter`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

LEVEL = 1.0 / 255.0
#: The value of a pixel with a channel at 255 (HSV value is the largest channel).
CLIPPED = 1.0 - 0.5 * LEVEL


@dataclass(frozen=True)
class ColorThresholds:
    """How far rendered pixels of a colour may stray from it (see the module docstring).

    Attributes:
        min_shading: the darkest shading a of a lit surface (MuJoCo's headlight ambient
            is 0.35 in the world); darker pixels match no colour.
        max_highlight: the largest loss of saturation, as a fraction of s_c, from a
            specular highlight on an unclipped pixel.
        hue_noise: hue tolerance in 8-bit levels of chroma (times 60 deg / 255 / chroma).
        min_hue_tolerance: the hue tolerance of strongly coloured pixels [deg].
        saturation_noise: saturation tolerance in 8-bit levels of value (times 1 / 255 / v).
        min_clipped_saturation: a clipped pixel must keep this fraction of s_c; whiter
            ones carry no colour.
    """

    min_shading: float = 0.3
    max_highlight: float = 0.4
    hue_noise: float = 1.5
    min_hue_tolerance: float = 1.0
    saturation_noise: float = 2.5
    min_clipped_saturation: float = 0.3


def rgb_to_hsv(rgb: np.ndarray) -> np.ndarray:
    """HSV (..., 3) float32 of colours (..., 3) in [0, 1]: hue [deg, 0-360), saturation, value in [0, 1]."""
    return cv2.cvtColor(np.asarray(rgb, dtype=np.float32).reshape(-1, 1, 3), cv2.COLOR_RGB2HSV).reshape(np.shape(rgb))


def hue_difference(hue: np.ndarray, reference: float) -> np.ndarray:
    """Signed hue difference hue - reference [deg], wrapped into [-180, 180)."""
    return (np.asarray(hue) - reference + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class ColorModel:
    """The pixels a surface of one colour may render as, derived from its rgba.

    Attributes:
        label: what the pixels are labelled with (e.g. an object's name).
        hue, saturation, value: the colour's own HSV (hue in degrees).
        clipped_span: signed width [deg] of the hue interval from `hue` that clipped
            pixels may take (0 for colours whose two weaker channels are equal).
        thresholds: the tolerances.
    """

    label: str
    hue: float
    saturation: float
    value: float
    clipped_span: float
    thresholds: ColorThresholds

    @classmethod
    def from_rgba(
        cls, label: str, rgba: tuple[float, ...], thresholds: ColorThresholds = ColorThresholds()
    ) -> ColorModel:
        """The model of colour `rgba` (components in [0, 1]; alpha is ignored).

        Raises:
            ValueError: for a colour too grey (saturation < 0.05) or too dark (value <
                0.05) to be told apart by hue.
        """
        c = np.asarray(rgba[:3], dtype=float)
        hue, saturation, value = (float(x) for x in rgb_to_hsv(c))
        if saturation < 0.05 or value < 0.05:
            raise ValueError(
                f"colour {tuple(rgba)} of {label!r} is too grey or too dark to segment by hue "
                f"(saturation {saturation:.2f}, value {value:.2f}; both must be at least 0.05)"
            )
        order = np.argsort(c)
        span = 0.0
        if c[order[1]] - c[order[0]] > 1e-6:
            raised = c.copy()
            raised[order[1]] = c[order[2]]
            span = float(hue_difference(rgb_to_hsv(raised)[0], hue))
        return cls(label, hue, saturation, value, span, thresholds)

    def unclipped_score(self, hsv: np.ndarray) -> np.ndarray:
        """How well unclipped pixels (N, 3) of an HSV image match: <= 1 a match, inf none, shape (N,)."""
        h, s, v = hsv[:, 0], hsv[:, 1], hsv[:, 2]
        t = self.thresholds
        hue_tol = _hue_tolerance(t, s * v)
        sat_tol = t.saturation_noise * LEVEL / np.maximum(v, 1e-6)
        ok = (
            (v < CLIPPED)
            & (v >= t.min_shading * self.value)
            & (s >= (1.0 - t.max_highlight) * self.saturation - sat_tol)
            & (s <= self.saturation + sat_tol)
        )
        return np.where(ok, np.abs(hue_difference(h, self.hue)) / hue_tol, np.inf)

    def clipped_match(self, hsv: np.ndarray) -> np.ndarray:
        """Which clipped pixels (N, 3) of an HSV image fit the colour, shape (N,) bool.

        Their hue must lie on [hue, hue + clipped_span] (within tolerance) and their
        saturation between min_clipped_saturation * s_c and s_c.
        """
        h, s, v = hsv[:, 0], hsv[:, 1], hsv[:, 2]
        t = self.thresholds
        dh = hue_difference(h, self.hue)
        if self.clipped_span != 0.0:
            along = dh / self.clipped_span
            outside = np.maximum(0.0, np.maximum(-along, along - 1.0)) * abs(self.clipped_span)
        else:
            outside = np.abs(dh)
        return (
            (v >= CLIPPED)
            & (s >= t.min_clipped_saturation * self.saturation)
            & (s <= self.saturation + t.saturation_noise * LEVEL)
            & (outside <= _hue_tolerance(t, s))
        )

    def candidates(self, hsv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat indices of the unclipped and of the clipped pixels of an HSV image (H, W, 3) that may match.

        A fast superset (cv2.inRange on the widest bounds) for `unclipped_score` and
        `clipped_match` to decide on.
        """
        t = self.thresholds
        darkest = t.min_shading * self.value
        hue_tol = float(_hue_tolerance(t, darkest * self.saturation))
        sat_tol = t.saturation_noise * LEVEL / darkest
        s_lo, s_hi = (1.0 - t.max_highlight) * self.saturation - sat_tol, self.saturation + sat_tol
        unclipped = np.zeros(hsv.shape[:2], dtype=np.uint8)
        for h_lo, h_hi in _hue_intervals(self.hue - hue_tol, self.hue + hue_tol):
            unclipped |= cv2.inRange(hsv, (h_lo, s_lo, darkest), (h_hi, s_hi, CLIPPED))
        span_lo, span_hi = sorted((self.hue, self.hue + self.clipped_span))
        s_min = t.min_clipped_saturation * self.saturation
        tol = float(_hue_tolerance(t, s_min))
        clipped = np.zeros(hsv.shape[:2], dtype=np.uint8)
        for h_lo, h_hi in _hue_intervals(span_lo - tol, span_hi + tol):
            clipped |= cv2.inRange(hsv, (h_lo, s_min, CLIPPED), (h_hi, s_hi, 2.0))
        return np.flatnonzero(unclipped), np.flatnonzero(clipped)


def _hue_tolerance(t: ColorThresholds, chroma: np.ndarray | float) -> np.ndarray:
    """Hue tolerance [deg] of pixels of that chroma (saturation * value), shape of `chroma`."""
    return np.maximum(t.min_hue_tolerance, t.hue_noise * 60.0 * LEVEL / np.maximum(chroma, 1e-6))


def _hue_intervals(lo: float, hi: float) -> list[tuple[float, float]]:
    """The hue interval [lo, hi] [deg] (possibly past 0 or 360) as intervals within [0, 360]."""
    if hi - lo >= 360.0:
        return [(0.0, 360.0)]
    lo, hi = lo % 360.0, hi % 360.0
    return [(lo, hi)] if lo <= hi else [(0.0, hi), (lo, 360.0)]


@dataclass(frozen=True)
class Blob:
    """One connected region of pixels with the same label.

    Attributes:
        label: the colour model's label.
        rows, cols: pixel indices, shape (N,) each.
        bbox: (u, v, width, height) [pixels] of the bounding box (u, v its top-left pixel).
        clipped: how many of the pixels are clipped (a channel at 255).
    """

    label: str
    rows: np.ndarray
    cols: np.ndarray
    bbox: tuple[int, int, int, int]
    clipped: int

    @property
    def area(self) -> int:
        """Number of pixels."""
        return int(self.rows.size)

    @property
    def centroid(self) -> tuple[float, float]:
        """Mean pixel position (u, v)."""
        return float(self.cols.mean()), float(self.rows.mean())

    def mask(self) -> np.ndarray:
        """The blob as a binary image (height, width) uint8 of its bounding box."""
        u, v, w, h = self.bbox
        out = np.zeros((h, w), dtype=np.uint8)
        out[self.rows - v, self.cols - u] = 1
        return out

    def touches_border(self, width: int, height: int) -> bool:
        """Whether the blob reaches the edge of an image of that size (it may be cut off)."""
        u, v, w, h = self.bbox
        return u == 0 or v == 0 or u + w == width or v + h == height


def principal_axis(mask: np.ndarray) -> tuple[float, float]:
    """Major axis angle and elongation of a binary image (H, W) from its image moments (cv2.moments).

    Returns:
        angle [rad] in (-pi/2, pi/2] of the major axis from the image's +u (right)
        towards +v (down), i.e. clockwise as the image is displayed; and the elongation
        sqrt(lambda_max / lambda_min) of the second central moments (1 for a disc).
    """
    m = cv2.moments(mask, binaryImage=True)
    if m["m00"] == 0:
        raise ValueError("the moments of an empty mask have no axis")
    a, b, c = m["mu20"], m["mu11"], m["mu02"]
    angle = 0.5 * math.atan2(2.0 * b, a - c)
    spread = math.hypot(a - c, 2.0 * b)
    major, minor = (a + c + spread) / 2.0, max((a + c - spread) / 2.0, 1e-9)
    if angle <= -math.pi / 2:
        angle += math.pi
    return angle, math.sqrt(major / minor)


class ColorSegmenter:
    """Labels an RGB image with colour models and splits each label into blobs.

    An unclipped pixel belongs to the one model it matches best; a clipped pixel (a
    channel at 255, where colours are ambiguous: a clipped light-blue glass looks like
    a highlight on a blue box) to every model it fits. A blob is a connected component
    of a model's pixels in which at least `min_support` of the pixels are unclipped
    matches, so a highlight joins the blob around it and never makes a blob alone.

    Args:
        models: the colour models; their labels must be unique.
        min_area: connected components with fewer pixels are dropped as noise.
        min_support: the least fraction of unclipped pixels in a blob.
    """

    def __init__(self, models: list[ColorModel], min_area: int = 12, min_support: float = 0.2) -> None:
        labels = [m.label for m in models]
        if len(set(labels)) != len(labels):
            raise ValueError(f"colour model labels must be unique, got {labels}")
        self.models = list(models)
        self.min_area = min_area
        self.min_support = min_support

    def masks(self, rgb: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per model label, its unclipped and its clipped pixels (masks (H, W) bool) in an RGB image (H, W, 3) uint8."""
        hsv = cv2.cvtColor(rgb.astype(np.float32) * np.float32(LEVEL), cv2.COLOR_RGB2HSV)
        flat = hsv.reshape(-1, 3)
        n = flat.shape[0]
        best_label = np.full(n, -1, dtype=np.int16)
        best = np.full(n, np.inf, dtype=np.float32)
        clipped_masks = []
        for k, model in enumerate(self.models):
            unclipped, clipped = model.candidates(hsv)
            score = model.unclipped_score(flat[unclipped])
            better = (score <= 1.0) & (score < best[unclipped])
            best_label[unclipped[better]] = k
            best[unclipped[better]] = score[better]
            mask = np.zeros(n, dtype=bool)
            mask[clipped[model.clipped_match(flat[clipped])]] = True
            clipped_masks.append(mask.reshape(hsv.shape[:2]))
        labels = best_label.reshape(hsv.shape[:2])
        return {m.label: (labels == k, clipped_masks[k]) for k, m in enumerate(self.models)}

    def blobs(self, rgb: np.ndarray) -> dict[str, list[Blob]]:
        """Blobs (8-connected, at least `min_area` pixels, enough support) of every label, largest first."""
        out: dict[str, list[Blob]] = {}
        for label, (unclipped, clipped) in self.masks(rgb).items():
            out[label] = []
            if not unclipped.any():
                continue
            count, components, stats, _ = cv2.connectedComponentsWithStats(
                (unclipped | clipped).astype(np.uint8), connectivity=8
            )
            for j in range(1, count):
                u, v, w, h, area = (int(x) for x in stats[j])
                if area < self.min_area:
                    continue
                rows, cols = np.nonzero(components[v : v + h, u : u + w] == j)
                rows, cols = rows + v, cols + u
                n_clipped = int(clipped[rows, cols].sum())
                if area - n_clipped < self.min_support * area:
                    continue
                out[label].append(Blob(label, rows, cols, (u, v, w, h), n_clipped))
            out[label].sort(key=lambda b: -b.area)
        return out
