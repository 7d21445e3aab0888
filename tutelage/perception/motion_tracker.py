"""The motion tracker: markers on the objects and the tutor, like the paper's magnetic tracker.

It reads the simulator's poses of the tracked objects and of the tutor's head and hands,
as a real tracker measures its markers, and reports them to the Persistent Object
Memory with the imperfections of a real one: Gaussian noise on positions and
orientations, a latency, and dropouts (a marker lost for a stretch of time). Objects
outside the tracked volume (around the table) are not reported: that is how an object
hidden under the table goes out of sight.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from tutelage.kinematics.rotations import rotation_vector_matrix
from tutelage.memory.pom import PersistentObjectMemory
from tutelage.scenarios.world import World

TUTOR_MARKERS = {"head": "head_center", "left_hand": "l_palm", "right_hand": "r_palm"}
"""Tutor part reported to the POM -> the tutor's model frame carrying its marker."""


@dataclass(frozen=True)
class TrackerSettings:
    """How good the tracker is.

    Attributes:
        position_noise: standard deviation of each position coordinate [m].
        angle_noise: standard deviation of the orientation error [rad].
        latency: how old a reading is when it reaches the POM [s].
        dropout_rate: how often a marker is lost [1/s].
        dropout_duration: how long a lost marker stays lost [s].
        rate: readings per second [Hz].
        margin: how far around the table (and up to `height` above it) objects are tracked [m].
        height: the tracked volume's height above the table top [m].
    """

    position_noise: float = 0.002
    angle_noise: float = 0.01
    latency: float = 0.01
    dropout_rate: float = 0.0
    dropout_duration: float = 0.5
    rate: float = 100.0
    margin: float = 0.1
    height: float = 0.9


class MotionTracker:
    """Reports tracked objects' poses and the tutor's head and hands to the POM.

    Args:
        world: the simulated world it measures.
        pom: the memory it reports to.
        settings: noise, latency, dropouts, rate and volume.
        seed: seeds the noise and dropouts.
        tracked: names of the objects carrying markers; all objects by default.
    """

    def __init__(
        self,
        world: World,
        pom: PersistentObjectMemory,
        settings: TrackerSettings = TrackerSettings(),
        seed: int = 0,
        tracked: list[str] | None = None,
    ) -> None:
        self.world = world
        self.pom = pom
        self.settings = settings
        self.rng = np.random.default_rng(seed)
        self.tracked = list(world.scene.objects) if tracked is None else list(tracked)
        for name in self.tracked:
            world.object_pose(name)
        table = world.scene.table
        half = np.array([table.size[0] / 2.0, table.size[1] / 2.0]) + settings.margin
        self._low = np.array([table.center[0] - half[0], table.center[1] - half[1], table.height - 0.05])
        self._high = np.array([table.center[0] + half[0], table.center[1] + half[1], table.height + settings.height])
        self._markers = self.tracked + (list(TUTOR_MARKERS) if world.tutor is not None else [])
        self._lost_until = dict.fromkeys(self._markers, -np.inf)
        self._pending: deque[tuple[float, dict[str, np.ndarray], dict[str, np.ndarray]]] = deque()
        self._next = 0.0

    def sense(self) -> None:
        """Take a reading if one is due and report every reading that has come through the latency.

        In a blackout of the world's sensors (`World.sensors_dark`) it takes none.
        """
        now = self.world.time
        if now >= self._next - 1e-9 and not self.world.sensors_dark:
            self._next = now + 1.0 / self.settings.rate
            self._pending.append((now, *self._read(now)))
        while self._pending and self._pending[0][0] <= now - self.settings.latency + 1e-9:
            taken, objects, tutor = self._pending.popleft()
            for name in self.tracked:
                if name in objects:
                    self.pom.observe(name, objects[name], taken)
                else:
                    self.pom.missed(name, taken)
            if tutor:
                self.pom.observe_tutor(tutor, taken)

    def _read(self, now: float) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """One reading of every visible marker: object poses (4, 4) and tutor positions (3,)."""
        settings = self.settings
        rotations, positions = self.world.object_poses(self.tracked)
        inside = np.all((positions >= self._low) & (positions <= self._high), axis=1)
        seen = [k for k, name in enumerate(self.tracked) if self._visible(name, now) and inside[k]]
        objects = {}
        if seen:
            noise = self.rng.normal(0.0, 1.0, (len(seen), 2, 3)) * np.array([[settings.position_noise], [settings.angle_noise]])
            poses = np.zeros((len(seen), 4, 4))
            turns = np.array([rotation_vector_matrix(*turn) for turn in noise[:, 1].tolist()])
            poses[:, :3, :3] = turns @ rotations[seen]
            poses[:, :3, 3] = positions[seen] + noise[:, 0]
            poses[:, 3, 3] = 1.0
            objects = {self.tracked[k]: pose for k, pose in zip(seen, poses)}
        tutor = {}
        if self.world.tutor is not None:
            for part, site in TUTOR_MARKERS.items():
                if self._visible(part, now):
                    tutor[part] = self.world.tutor_site_pose(site).position + self.rng.normal(0.0, settings.position_noise, 3)
        return objects, tutor

    def _visible(self, marker: str, now: float) -> bool:
        """Whether a marker is read now; a marker gets lost at `dropout_rate` for `dropout_duration`."""
        settings = self.settings
        if now < self._lost_until[marker]:
            return False
        if settings.dropout_rate > 0 and self.rng.random() < settings.dropout_rate / settings.rate:
            self._lost_until[marker] = now + settings.dropout_duration
            return False
        return True
