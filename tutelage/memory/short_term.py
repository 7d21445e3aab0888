"""The short-term memory: the complete state of the POM over the last few minutes (paper Sect. 3.1).

Snapshots are taken at a fixed rate and kept for `horizon` seconds; `window(start,
end)` returns a time window as arrays, which is what segmentation and the learning
of demonstrations work on.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from tutelage.memory.pom import PersistentObjectMemory


@dataclass(frozen=True)
class Snapshot:
    """The POM at one instant: object poses (4, 4), tutor parts (3,), robot joints (nv,), linked objects."""

    time: float
    objects: dict[str, np.ndarray]
    confidence: dict[str, float]
    tutor: dict[str, np.ndarray]
    q: np.ndarray
    linked: dict[str, str | None]


@dataclass(frozen=True)
class Window:
    """A stretch of the short-term memory as arrays (NaN where something was not known).

    Attributes:
        times: snapshot times [s], shape (N,).
        positions: object name -> world positions of its frame, shape (N, 3).
        rotations: object name -> world rotations, shape (N, 3, 3).
        tutor: tutor part -> world positions, shape (N, 3).
        q: robot joint angles, shape (N, nv).
    """

    times: np.ndarray
    positions: dict[str, np.ndarray]
    rotations: dict[str, np.ndarray]
    tutor: dict[str, np.ndarray]
    q: np.ndarray


class ShortTermMemory:
    """Keeps snapshots of the POM taken every 1/`rate` seconds for the last `horizon` seconds."""

    def __init__(self, horizon: float = 300.0, rate: float = 50.0) -> None:
        if horizon <= 0 or rate <= 0:
            raise ValueError(f"horizon and rate must be positive, got {horizon} and {rate}")
        self.horizon = horizon
        self.period = 1.0 / rate
        self.snapshots: deque[Snapshot] = deque(maxlen=int(round(horizon * rate)) + 1)

    def record(self, pom: PersistentObjectMemory) -> None:
        """Take a snapshot of `pom` if one is due."""
        if self.snapshots and pom.time - self.snapshots[-1].time < self.period - 1e-9:
            return
        tutor = {} if pom.tutor is None else {part: p.copy() for part, p in pom.tutor.parts.items()}
        self.snapshots.append(
            Snapshot(
                pom.time,
                {name: pom.pose(name).copy() for name in pom.objects},
                {name: pom.confidence(name) for name in pom.objects},
                tutor,
                pom.tree.q.copy(),
                dict(pom.linked),
            )
        )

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
        )

    def linked_at(self, time: float) -> dict[str, str | None]:
        """The linked objects (L1, L2, ...) of the last snapshot at or before `time` ({} if none)."""
        before = [s for s in self.snapshots if s.time <= time + 1e-9]
        return dict(before[-1].linked) if before else {}

    def latest(self) -> Snapshot | None:
        return self.snapshots[-1] if self.snapshots else None
