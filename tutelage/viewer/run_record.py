"""Run files: what the viewer needs of a run, recorded below the control rate, replayed later.

A run file is a ZIP archive in numpy's `.npz` layout (name it `NAME.run.npz`;
`numpy.load` opens its arrays), written atomically: a temporary file in the target's
directory, flushed and fsynced, then renamed over the target (`os.replace`), so a
reader never sees half a file and a failed save leaves an existing file untouched.
Members:

    header.json        UTF-8 JSON object, what does not change from sample to sample:
      format           "tutelage.run" (anything else is refused)
      version          1 (other versions are refused)
      scenario         e.g. "stacking"; options: e.g. {"hands": "both", "seed": 3}
      rate_hz          recording rate, samples per simulated second
      robot            {"model": model file name,
                        "links": [{"frame": F, "name": geom, "parts": [PART], "rgba": [4]}],
                                 # the visual geoms of the robot's model file, in frame F
                        "camera": {"frame": optical frame, "fovy_deg": .., "aspect": width/height},
                        "hands": {"left": grasp frame, "right": grasp frame}}
      static           {name: {"part": PART, "pose": [4][4]}}  predefined elements (the table)
      objects          {name: {"kind", "parts": [PART], "rgba": [4], "feature_points": {"top": [3], ..}}}
                       every object the POM came to know, in its object frame
      parents          {node: parent} of the tutor's nodes ("tutor.*") when first seen
      frames           [F frame names]: robot links, camera, grasp frames, POM nodes
      log              [progress lines]; postures: [[time, posture], ..] events
      tutor            the robot's model of the tutor (the fitted human kinematics), or null:
                       {"model": model file name, "stale": s, "links": [{"frame": F, "name",
                        "parts": [PART], "rgba": [4], "part": "head" | "left_hand" | "right_hand"}]},
                       link frames recorded as "tutor_model/F"; "part": the sensed part whose
                       percepts place the link (its arm's hand, else the head)
      chart, chart_transitions, learning, movements
                       what an interactive session reports (`tutelage.viewer.learning_record`):
                       its state chart's shape (or null), the transitions it took, the learning
                       as it happened, the learned movements as they started
      result           the run's result (as `tutelage run --result` writes it) or null
    states.json        JSON list of N per-sample objects:
      held             {side: object or null}, the body schema
      tasks            [names of the controller's active tasks]
      gaze             the frame the gaze task aims at, or null
      log              number of log lines at this sample
      confidence       {object: eq. (1) confidence}
      attention        {"saliency": {object: s}, "ranking": [objects], "gaze_point": [3] or
                        null, "target": what dominates the gaze or null}; when the run has them
      linked           {"L1": object or null, ..}, the linked objects; only when bound
      states           [active states of the state chart]; only when the run has them
      tutor_seen       {"head" | "left_hand" | "right_hand": seconds since that part's last
                       percept}; only while the robot models a tutor
      correlation      {"tutor left hand ~ red": f}, the online segmentation's f of eqs. (3)-(7);
                       only in an interactive session (`tutelage.viewer.learning_record`)
    times.npy          (N,) float64, simulated time [s] of each sample, increasing
    poses.npy          (N, F, 7) float32: world position [m] and orientation quaternion
                       (w, x, y, z) of frame f at sample n; NaN where the frame did not exist
    camera_times.npy   (M,) float64, time of each recorded head-camera frame
    camera_offsets.npy (M + 1,) int64, byte offsets of frame m's JPEG in camera_jpeg
    camera_jpeg.npy    (B,) uint8, the frames' JPEG images (RGB), concatenated
    camera.json        JSON list of M lists of detections
                       {"label": str, "bbox": [u, v, width, height] px, "centroid": [u, v] px}

PART = {"shape": "box" | "cylinder" | "sphere" | "capsule", "size": half sizes as
MuJoCo takes them, "pos": [3], "quat": [w, x, y, z]}, placed in its link's or object's frame.

A file that is not a ZIP archive, not a tutelage run, of another version, or whose
members disagree raises `RunFileError` naming the file and the problem.
"""

from __future__ import annotations

import bisect
import io
import json
import math
import os
import threading
import tokenize
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from tutelage.files import write_atomic

FORMAT = "tutelage.run"
VERSION = 1
_ARRAYS = ("times", "poses", "camera_times", "camera_offsets", "camera_jpeg")
_ARRAY_KINDS = {"times": ("f", "floats"), "poses": ("f", "floats"), "camera_times": ("f", "floats"),
                "camera_offsets": ("iu", "integers"), "camera_jpeg": ("u", "bytes (uint8)")}
"""What each array holds, as numpy dtype kinds (`dtype.kind`), and in words for the errors."""


def _session_fields() -> dict[str, Any]:
    """The header fields a run without a tutor model or an interactive session leaves empty (older files lack them)."""
    return {"tutor": None, "chart": None, "chart_transitions": [], "learning": [], "movements": []}


class RunFileError(ValueError):
    """A run file that cannot be read as a run; the message names the file."""


def pose_vectors(poses: np.ndarray) -> np.ndarray:
    """World poses (n, 4, 4) -> (n, 7) rows of position [m] and quaternion (w, x, y, z)."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
    quats = Rotation.from_matrix(poses[:, :3, :3]).as_quat(scalar_first=True)
    return np.hstack([poses[:, :3, 3], quats])


def pose_matrix(vector: np.ndarray) -> np.ndarray:
    """One (7,) row of position and quaternion (w, x, y, z) -> world pose (4, 4)."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat(np.asarray(vector[3:], dtype=float), scalar_first=True).as_matrix()
    pose[:3, 3] = vector[:3]
    return pose


@dataclass(frozen=True)
class RecordedFrame:
    """One recorded head-camera frame: time [s], its JPEG and its detections (dicts, see module doc)."""

    time: float
    jpeg: bytes
    detections: list[dict[str, Any]]

    def image(self) -> np.ndarray:
        """The decoded RGB image, shape (H, W, 3) uint8."""
        import cv2

        bgr = cv2.imdecode(np.frombuffer(self.jpeg, dtype=np.uint8), cv2.IMREAD_COLOR)
        return bgr[:, :, ::-1].copy()


@dataclass(frozen=True)
class Sample:
    """The recorded state at one time.

    poses: frame name -> (7,) world position [m] and quaternion (w, x, y, z), only for
    the frames that existed then; state: the per-sample object of the module doc.
    """

    index: int
    time: float
    poses: dict[str, np.ndarray]
    state: dict[str, Any]

    def position(self, frame: str) -> np.ndarray | None:
        """World position (3,) of `frame`, or None if it did not exist at this sample."""
        vector = self.poses.get(frame)
        return None if vector is None else vector[:3]


class RunRecord:
    """A run, growing while it is recorded and read by a viewer at the same time.

    `header` is the JSON header of the module doc; samples are appended with
    `add_sample`, camera frames with `add_camera`. Appends and reads take a lock, so a
    recording thread and a viewer thread can share one record.
    """

    def __init__(self, scenario: str, options: dict[str, Any], rate_hz: float) -> None:
        self.header: dict[str, Any] = {
            "format": FORMAT,
            "version": VERSION,
            "scenario": scenario,
            "options": dict(options),
            "rate_hz": float(rate_hz),
            "robot": None,
            "static": {},
            "objects": {},
            "parents": {},
            "frames": [],
            "log": [],
            "postures": [],
            **_session_fields(),
            "result": None,
        }
        self.times: list[float] = []
        self.states: list[dict[str, Any]] = []
        self.camera: list[RecordedFrame] = []
        self._poses: list[np.ndarray] = []
        self._frame_index: dict[str, int] = {}
        self.lock = threading.RLock()

    # -- writing -------------------------------------------------------------------------

    def add_sample(self, time: float, frames: list[str], poses: np.ndarray, state: dict[str, Any]) -> None:
        """Append the sample at `time` [s]: world poses (len(frames), 4, 4) of the named frames."""
        with self.lock:
            if self.times and time <= self.times[-1]:
                raise ValueError(f"sample times must increase: {time} after {self.times[-1]}")
            for name in frames:
                if name not in self._frame_index:
                    self._frame_index[name] = len(self.header["frames"])
                    self.header["frames"].append(name)
            row = np.full((len(self.header["frames"]), 7), np.nan, dtype=np.float32)
            if frames:
                row[[self._frame_index[name] for name in frames]] = pose_vectors(poses)
            self._poses.append(row)
            self.states.append(state)
            self.times.append(float(time))

    def add_camera(self, frame: RecordedFrame) -> None:
        """Append a head-camera frame (its time after the last one's)."""
        with self.lock:
            if self.camera and frame.time <= self.camera[-1].time:
                raise ValueError(f"camera frame times must increase: {frame.time} after {self.camera[-1].time}")
            self.camera.append(frame)

    # -- reading -------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self.times)

    @property
    def duration(self) -> float:
        """Time [s] of the last sample (0 while empty)."""
        return self.times[-1] if self.times else 0.0

    def index_at(self, time: float) -> int:
        """The last sample at or before `time` (the first one for earlier times); needs a sample."""
        with self.lock:
            if not self.times:
                raise IndexError("the run has no samples yet")
            return max(0, bisect.bisect_right(self.times, time + 1e-9) - 1)

    def sample(self, index: int) -> Sample:
        """Sample `index` (negative counts from the end)."""
        with self.lock:
            row = self._poses[index]
            names = self.header["frames"]
            poses = {names[f]: row[f].astype(float) for f in range(len(row)) if not np.isnan(row[f, 0])}
            index = index % len(self.times)
            return Sample(index, self.times[index], poses, self.states[index])

    def series(self, frame: str) -> np.ndarray:
        """(N, 7) poses of `frame` over all samples, NaN where it did not exist."""
        with self.lock:
            column = self._frame_index.get(frame)
            out = np.full((len(self._poses), 7), np.nan)
            if column is not None:
                for n, row in enumerate(self._poses):
                    if column < len(row):
                        out[n] = row[column]
            return out

    def camera_at(self, time: float) -> RecordedFrame | None:
        """The last camera frame at or before `time`, or None."""
        with self.lock:
            index = bisect.bisect_right(self.camera, time + 1e-9, key=lambda frame: frame.time) - 1
            return self.camera[index] if index >= 0 else None

    def log_until(self, index: int) -> list[str]:
        """The progress lines written up to sample `index`."""
        with self.lock:
            return self.header["log"][: self.states[index].get("log", 0)]

    # -- files ---------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> Path:
        """Write the run to `path` atomically (see the module doc); returns the path."""
        path = Path(path)
        with self.lock:
            members = self._members()

        def write(stream) -> None:
            with zipfile.ZipFile(stream, "w", compression=zipfile.ZIP_DEFLATED) as archive:
                for name, data in members.items():
                    archive.writestr(name, data)

        return write_atomic(path, write)

    def _members(self) -> dict[str, bytes]:
        frames = len(self.header["frames"])
        poses = np.full((len(self._poses), frames, 7), np.nan, dtype=np.float32)
        for n, row in enumerate(self._poses):
            poses[n, : len(row)] = row
        jpegs = [c.jpeg for c in self.camera]
        arrays = {
            "times": np.asarray(self.times, dtype=np.float64),
            "poses": poses,
            "camera_times": np.asarray([c.time for c in self.camera], dtype=np.float64),
            "camera_offsets": np.concatenate([[0], np.cumsum([len(j) for j in jpegs], dtype=np.int64)]).astype(np.int64),
            "camera_jpeg": np.frombuffer(b"".join(jpegs), dtype=np.uint8),
        }
        members = {"header.json": _json(self.header), "states.json": _json(self.states)}
        members["camera.json"] = _json([c.detections for c in self.camera])
        for name, array in arrays.items():
            buffer = io.BytesIO()
            np.lib.format.write_array(buffer, array, allow_pickle=False)
            members[f"{name}.npy"] = buffer.getvalue()
        return members


def _json(data: Any) -> bytes:
    return json.dumps(data, separators=(",", ":")).encode("utf-8")


def load_run(path: str | os.PathLike) -> RunRecord:
    """Read a run file written by `RunRecord.save`.

    Raises:
        RunFileError: naming the file, if it is missing, not a ZIP archive, not a
            tutelage run, of another version, or inconsistent.
    """
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
            if "header.json" not in names:
                raise RunFileError(f"{path}: not a tutelage run file (no header.json member)")
            header = _read_json(archive, "header.json", path)
            _check_header(header, path)
            missing = sorted(({"states.json", "camera.json"} | {f"{a}.npy" for a in _ARRAYS}) - names)
            if missing:
                raise RunFileError(f"{path}: run file lacks the member(s) {missing}")
            states = _read_json(archive, "states.json", path)
            detections = _read_json(archive, "camera.json", path)
            arrays = {}
            for name in _ARRAYS:
                try:
                    arrays[name] = np.lib.format.read_array(io.BytesIO(_member(archive, f"{name}.npy", path)),
                                                            allow_pickle=False)
                except (ValueError, SyntaxError, tokenize.TokenError) as error:  # how numpy fails on a damaged header
                    raise RunFileError(f"{path}: member {name}.npy is not a numpy array ({error})") from None
    except FileNotFoundError:
        raise RunFileError(f"{path}: no such run file") from None
    except (zipfile.BadZipFile, EOFError) as error:
        raise RunFileError(f"{path}: not a run file (not a ZIP archive: {error})") from None
    return _assemble(header, states, detections, arrays, path)


def _member(archive: zipfile.ZipFile, member: str, path: Path) -> bytes:
    """The bytes of `member`; RunFileError if they cannot be decompressed, fail their checksum, lie
    outside the file (a damaged offset: OSError from the seek) or claim a ZIP feature zipfile lacks."""
    try:
        return archive.read(member)
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, NotImplementedError) as error:
        raise RunFileError(f"{path}: member {member} is damaged ({error})") from None


def _read_json(archive: zipfile.ZipFile, member: str, path: Path) -> Any:
    try:
        return json.loads(_member(archive, member, path).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise RunFileError(f"{path}: member {member} is not valid UTF-8 JSON ({error})") from None


def _check_header(header: Any, path: Path) -> None:
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        found = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise RunFileError(f"{path}: not a tutelage run file (header format {found!r}, expected {FORMAT!r})")
    if header.get("version") != VERSION:
        raise RunFileError(f"{path}: run file version {header.get('version')!r} (header field 'version'); "
                           f"this tutelage reads version {VERSION}")
    fields = {"scenario": str, "options": dict, "rate_hz": (int, float), "static": dict, "objects": dict,
              "parents": dict, "frames": list, "log": list, "postures": list}
    for key, kind in fields.items():
        if not isinstance(header.get(key), kind):
            raise RunFileError(f"{path}: header field {key!r} is missing or not a {getattr(kind, '__name__', 'number')}")
    rate = header["rate_hz"]
    if isinstance(rate, bool) or not (_finite(rate) and rate > 0):  # the player steps by 1 / rate_hz
        raise RunFileError(f"{path}: header field 'rate_hz' must be a recording rate > 0 [Hz], got {rate!r}")
    if not all(isinstance(name, str) for name in header["frames"]):
        raise RunFileError(f"{path}: header field 'frames' must list frame names (strings)")
    for key, empty in _session_fields().items():
        value = header.setdefault(key, empty)
        kind = list if isinstance(empty, list) else dict
        if not (isinstance(value, kind) or (empty is None and value is None)):
            raise RunFileError(f"{path}: header field {key!r} is not a {kind.__name__}{' or null' if empty is None else ''}")


def _finite(number: int | float) -> bool:
    """Not NaN nor infinite, nor an integer too large for a float."""
    try:
        return math.isfinite(number)
    except OverflowError:
        return False


def _assemble(header: dict, states: Any, detections: Any, arrays: dict[str, np.ndarray], path: Path) -> RunRecord:
    for name, (kinds, holds) in _ARRAY_KINDS.items():
        if arrays[name].dtype.kind not in kinds or (name == "camera_jpeg" and arrays[name].dtype.itemsize != 1):
            raise RunFileError(f"{path}: {name}.npy must hold {holds}, got dtype {arrays[name].dtype}")
    times, poses = arrays["times"], arrays["poses"]
    if times.ndim != 1 or not np.all(np.isfinite(times)) or not np.all(np.diff(times) > 0):
        raise RunFileError(f"{path}: times.npy must be an increasing (N,) array of finite times, "
                           f"got shape {times.shape}")
    count, frames = times.shape[0], len(header["frames"])
    if poses.shape != (count, frames, 7):
        raise RunFileError(f"{path}: poses.npy has shape {poses.shape}, expected {(count, frames, 7)} "
                           "(N samples in times.npy, F frames in the header)")
    if not isinstance(states, list) or len(states) != count or not all(isinstance(s, dict) for s in states):
        raise RunFileError(f"{path}: states.json must be a list of {count} objects (one per sample)")
    for n, state in enumerate(states):
        lines = state.get("log", 0)
        if not isinstance(lines, int) or isinstance(lines, bool) or lines < 0:
            raise RunFileError(f"{path}: states.json sample {n}: field 'log' must be a number of log lines >= 0, "
                               f"got {lines!r}")
    camera_times, offsets, jpeg = arrays["camera_times"], arrays["camera_offsets"], arrays["camera_jpeg"]
    if camera_times.ndim != 1:
        raise RunFileError(f"{path}: camera_times.npy must be an (M,) array, got shape {camera_times.shape}")
    frames_m = camera_times.shape[0]
    if (offsets.shape != (frames_m + 1,) or offsets[0] != 0 or offsets[-1] != jpeg.size
            or np.any(np.diff(offsets) < 0)):
        raise RunFileError(f"{path}: camera_offsets.npy does not index camera_jpeg.npy "
                           f"for the {frames_m} frames of camera_times.npy")
    if (not isinstance(detections, list) or len(detections) != frames_m
            or not all(isinstance(d, list) for d in detections)):
        raise RunFileError(f"{path}: camera.json must list the detections (a list) of each of {frames_m} camera frames")
    record = RunRecord(header["scenario"], header["options"], header["rate_hz"])
    record.header = header
    record._frame_index = {name: f for f, name in enumerate(header["frames"])}
    record.times = [float(t) for t in times]
    record._poses = list(poses)
    record.states = states
    record.camera = [
        RecordedFrame(float(t), jpeg[offsets[m] : offsets[m + 1]].tobytes(), detections[m])
        for m, t in enumerate(camera_times)
    ]
    return record
