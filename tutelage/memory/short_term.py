"""The short-term memory: the complete state of the POM over the last few minutes (paper Sect. 3.1).

Snapshots are taken at a fixed rate and kept for `horizon` seconds; `window(start,
end)` returns a time window as arrays, which is what segmentation and the learning
of demonstrations work on.

The POM keeps an object where it was last seen while no sensor reports it (a lost
marker, an occlusion), and the tutor model lets an unseen arm sink towards rest.
Those are guesses, not sightings: each snapshot says which objects and tutor parts a
sensor reported within the last `SENSED_WITHIN` seconds (`Snapshot.sensed`), so that
what works on the history can tell the two apart. An object the POM moves with the
tutor's hand that covers it (its occlusion filter) counts as sensed: that estimate
follows the hand a sensor sees. `Window.bridged` fills an object's gaps in sight.

A full memory holds 15 001 snapshots (5 min at 50 Hz), so a snapshot is kept compact:
each kind of value (object poses, confidences, tutor parts, update times) lies in one
read-only array behind a mapping by name (`Rows`), and the linked objects and the
sensed set are shared with the snapshot before when they are the same. That is about
2.3 KB a snapshot, 34 MB when full (as dicts of arrays, 4.6 KB and 70 MB).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from tutelage.memory.pom import PersistentObjectMemory

SENSED_WITHIN = 0.25
"""An object a sensor reported at most this long ago [s] counts as sensed: longer than the
camera's frame period and the tracker's latency, shorter than a lost marker's gap. It
equals the tutor model's `stale`, which decides the same for the tutor's parts."""


class Rows(Mapping[str, np.ndarray]):
    """Names -> the rows of one read-only array: a snapshot's values of one kind, in one buffer.

    `index` (name -> row) is shared by the snapshots with the same names.
    """

    __slots__ = ("_index", "_rows")

    def __init__(self, index: Mapping[str, int], rows: np.ndarray) -> None:
        rows.flags.writeable = False
        self._index, self._rows = index, rows

    def __getitem__(self, name: str) -> np.ndarray:
        return self._rows[self._index[name]]

    def __iter__(self) -> Iterator[str]:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)


@dataclass(frozen=True, slots=True)
class Snapshot:
    """The POM at one instant: object poses (4, 4), tutor parts (3,), robot joints (nv,), linked objects.

    `sensed` names the objects and tutor parts a sensor reported lately (see the module
    docstring); the others' poses are the POM's guesses. `updated` holds when a sensor
    last reported each object [s]. Read a snapshot, never change it: its values may be
    shared with other snapshots.
    """

    time: float
    objects: Mapping[str, np.ndarray]
    confidence: Mapping[str, float]
    tutor: Mapping[str, np.ndarray]
    q: np.ndarray
    linked: dict[str, str | None]
    sensed: frozenset[str] = frozenset()
    updated: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Window:
    """A stretch of the short-term memory as arrays (NaN where something was not known).

    Attributes:
        times: snapshot times [s], shape (N,).
        positions: object name -> world positions of its frame, shape (N, 3).
        rotations: object name -> world rotations, shape (N, 3, 3).
        tutor: tutor part -> world positions, shape (N, 3).
        q: robot joint angles, shape (N, nv).
        sensed: object or tutor part -> whether a sensor reported it lately, shape (N,) bool.
        updated: object name -> when a sensor last reported it [s], shape (N,).
    """

    times: np.ndarray
    positions: dict[str, np.ndarray]
    rotations: dict[str, np.ndarray]
    tutor: dict[str, np.ndarray]
    q: np.ndarray
    sensed: dict[str, np.ndarray]
    updated: dict[str, np.ndarray]

    def bridged(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Object `name`'s positions (N, 3) and rotations (N, 3, 3), with its gaps in sight filled in.

        Through a stretch of samples no sensor saw, the POM held the pose of the last
        sighting. The stretch, and the held samples before it, are interpolated between
        that sighting (at its own time, which may be before the window) and the first
        sample after the gap: positions linearly, rotations by slerp. A gap at the end of
        the window stays held; an object not known before its gap is where it first shows.

        Raises:
            ValueError: if no sample of the object was sensed.
        """
        sensed = self.sensed.get(name)
        if sensed is None or not sensed.any():
            raise ValueError(f"{name} was never sensed between {self.times[0]:.2f} s and {self.times[-1]:.2f} s")
        positions, rotations = self.positions[name].copy(), self.rotations[name].copy()
        updated = self.updated[name]
        for first, last in _runs(~sensed):
            after = last + 1
            if after == len(sensed):
                continue
            sighting = updated[first]
            if not np.isfinite(sighting):  # not known before the gap: it is where it first shows
                positions[first:after], rotations[first:after] = positions[after], rotations[after]
                continue
            while first > 0 and updated[first - 1] == sighting:
                first -= 1  # held samples of the same sighting
            ends, at = np.array([sighting, self.times[after]]), self.times[first:after]
            for axis in range(3):
                positions[first:after, axis] = np.interp(at, ends, positions[[first, after], axis])
            rotations[first:after] = Slerp(ends, Rotation.from_matrix(rotations[[first, after]]))(at).as_matrix()
        return positions, rotations


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) indices of every stretch of True in `mask` (N,) bool."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


class ShortTermMemory:
    """Keeps snapshots of the POM taken every 1/`rate` seconds for the last `horizon` seconds."""

    def __init__(self, horizon: float = 300.0, rate: float = 50.0) -> None:
        if horizon <= 0 or rate <= 0:
            raise ValueError(f"horizon and rate must be positive, got {horizon} and {rate}")
        self.horizon = horizon
        self.period = 1.0 / rate
        self.snapshots: deque[Snapshot] = deque(maxlen=int(round(horizon * rate)) + 1)
        self._indices: dict[str, tuple[tuple[str, ...], dict[str, int]]] = {}  # per kind: the last names, their index

    def record(self, pom: PersistentObjectMemory) -> None:
        """Take a snapshot of `pom` if one is due."""
        if self.snapshots and pom.time - self.snapshots[-1].time < self.period - 1e-9:
            return
        before = self.snapshots[-1] if self.snapshots else None
        names = tuple(pom.objects)
        objects = self._index("objects", names)
        tutor: Mapping[str, np.ndarray] = {}
        if pom.tutor is not None:
            parts = tuple(pom.tutor.parts)
            tutor = Rows(self._index("tutor", parts), np.array([pom.tutor.parts[p] for p in parts]).reshape(-1, 3))
        sensed = {name for name, record in pom.objects.items()
                  if pom.time - record.last_update <= SENSED_WITHIN or record.carry is not None}
        if pom.tutor is not None:
            sensed |= pom.tutor.seen
        linked, seen = dict(pom.linked), frozenset(sensed)
        self.snapshots.append(
            Snapshot(
                pom.time,
                Rows(objects, np.array([pom.pose(name) for name in names]).reshape(-1, 4, 4)),
                Rows(objects, np.array([pom.confidence(name) for name in names], dtype=float)),
                tutor,
                pom.tree.q.copy(),
                before.linked if before is not None and before.linked == linked else linked,
                before.sensed if before is not None and before.sensed == seen else seen,
                Rows(objects, np.array([pom.objects[name].last_update for name in names], dtype=float)),
            )
        )

    def _index(self, kind: str, names: tuple[str, ...]) -> dict[str, int]:
        """Name -> row for `names`, the same dict as long as the names of this kind stay the same."""
        last = self._indices.get(kind)
        if last is None or last[0] != names:
            last = self._indices[kind] = (names, {name: row for row, name in enumerate(names)})
        return last[1]

    def window(self, start: float, end: float) -> Window:
        """The snapshots with start <= time <= end as arrays.

        Raises:
            ValueError: if the window is empty or reaches back beyond the horizon.
        """
        chosen = [s for s in self.snapshots if start - 1e-9 <= s.time <= end + 1e-9]
        if not chosen:
            raise ValueError(f"no snapshot between {start:.2f} s and {end:.2f} s in short-term memory")
        names = sorted({n for s in chosen for n in s.objects})
        parts = sorted({p for s in chosen for p in s.tutor})
        nan_pose = np.full((4, 4), np.nan)
        nan_point = np.full(3, np.nan)
        poses = {n: np.stack([s.objects.get(n, nan_pose) for s in chosen]) for n in names}
        return Window(
            times=np.array([s.time for s in chosen]),
            positions={n: p[:, :3, 3] for n, p in poses.items()},
            rotations={n: p[:, :3, :3] for n, p in poses.items()},
            tutor={part: np.stack([s.tutor.get(part, nan_point) for s in chosen]) for part in parts},
            q=np.stack([s.q for s in chosen]),
            sensed={key: np.array([key in s.sensed for s in chosen]) for key in [*names, *parts]},
            updated={n: np.array([s.updated.get(n, np.nan) for s in chosen]) for n in names},
        )

    def linked_at(self, time: float) -> dict[str, str | None]:
        """The linked objects (L1, L2, ...) of the last snapshot at or before `time` ({} if none)."""
        before = [s for s in self.snapshots if s.time <= time + 1e-9]
        return dict(before[-1].linked) if before else {}

    def latest(self) -> Snapshot | None:
        return self.snapshots[-1] if self.snapshots else None
