"""What the recorder takes from an interactive session: its chart, its learning, its learned movements.

An `InteractiveSession` (`session.interactive`) reports to the record's header, each
entry stamped with the simulated time [s] it was first recorded at:

- `chart`: the state chart's shape (`tutelage.sequencing.chart.chart_document`), once;
- `chart_transitions`: every transition the chart took, `{"t", "event", "source", "target"}`;
- `learning`: the learning as it happened, one event per change:
    {"t", "kind": "segment", "index", "start", "end", "hand", "moved", "linked"}
        a segment of the tutor's hand moving an object (index from 0);
    {"t", "kind": "verdict", "index", "verdict"}
        what became of it: "remembered", "ignored" or "not a demonstration: why";
    {"t", "kind": "learned", "count", "ranking": {space: score}, "metric", "request",
     "relearned", "skill": SKILL}
        the learner's report after a remembered demonstration (`LearningReport`);
- `movements`: each learned movement when it started:
    {"t", "name", "task_space", "frame": the POM frame its path is expressed in
     (e.g. "magenta.top"), "path": (Q, 3) the targets x*(t) it tracks [m, in that frame],
     "optimised": null or {"knots": (K,) [s], "attractors": (K, 3) [m, in that frame]}}
    (the controller's attractor follows the vectors interpolated linearly between the knots).

Per sample it adds `correlation`: {"tutor left hand ~ red": f, ...}, the hand-object
correlation f of eqs. (3)-(7) as the session's online segmentation last judged it (0.1 s
behind the sample: f needs the velocities around it), pairs with f < `F_SHOWN` left out.

SKILL = {"name", "task_space", "frame_role": "L2", "frame_feature": "top", "duration" [s],
"components": [{"time": s, "mean": [3], "covariance": [3][3]}] (the GMM's spatial
marginals), "means": (Q, 3), "covariances": (Q, 3, 3)} (the GMR), in the task frame [m].
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tutelage.learning.skill import LearnedSkill
from tutelage.learning.task_space_pool import TaskSpace
from tutelage.sequencing.chart import chart_document

F_SHOWN = 0.005
"""A hand-object pair whose correlation f is below this is not recorded (it counts as 0)."""


def _rounded(array: Any, decimals: int = 5) -> list:
    return np.round(np.asarray(array, dtype=float), decimals).tolist()


def skill_drawing(skill: LearnedSkill) -> dict[str, Any]:
    """A skill as the viewer draws it: the SKILL object of the module doc."""
    space = TaskSpace.parse(skill.task_space)
    gmm = skill.position.gmm
    series = skill.reproduce()
    return {
        "name": skill.name,
        "task_space": skill.task_space,
        "frame_role": space.frame_object,
        "frame_feature": space.frame_feature,
        "duration": float(skill.duration),
        "components": [{"time": round(float(gmm.means[k, 0]), 4), "mean": _rounded(gmm.means[k, 1:]),
                        "covariance": _rounded(gmm.covariances[k, 1:, 1:], 7)} for k in range(gmm.n_components)],
        "means": _rounded(series.means),
        "covariances": _rounded(series.covariances, 7),
    }


def movement_document(movement: Any, time: float) -> dict[str, Any]:
    """A started `LearnedMovement` as a `movements` entry (module doc), stamped `time` [s]."""
    optimised = movement.optimised
    entry: dict[str, Any] = {
        "t": round(float(time), 4),
        "name": movement.name,
        "task_space": movement.skill.task_space,
        "frame": movement.task.relative_to,
        "path": _rounded(movement.targets),
        "optimised": None,
    }
    if optimised is not None:
        entry["optimised"] = {"knots": _rounded(optimised.knots, 4), "attractors": _rounded(optimised.attractors[:, :3])}
    return entry


class SessionLog:
    """Follows an interactive session and appends what changed to a record's header (module doc).

    `update(interactive, header, time)` is called with the record's lock held, once per
    recorded sample; it compares the session with what it has recorded so far.
    """

    def __init__(self) -> None:
        self._verdicts: list[str] = []
        self._reports = 0
        self._transitions = 0
        self._movement: Any = None

    def update(self, interactive: Any, header: dict[str, Any], time: float) -> None:
        if header.get("chart") is None:
            header["chart"] = chart_document(interactive.chart)
        t = round(float(time), 4)
        transitions = interactive.recorder.transitions
        header["chart_transitions"].extend({**entry, "t": round(entry["t"], 4)} for entry in transitions[self._transitions:])
        self._transitions = len(transitions)
        self._learning(interactive, header["learning"], t)
        movement = interactive.movement
        if movement is not None and movement is not self._movement and getattr(movement, "task", None) is not None \
                and hasattr(movement, "targets"):
            header["movements"].append(movement_document(movement, time))
            self._movement = movement

    @staticmethod
    def sample_state(interactive: Any) -> dict[str, Any]:
        """The per-sample fields of an interactive session: the `correlation` of the module doc."""
        judged = interactive.segmenter.last_f
        return {"correlation": {f"tutor {hand.replace('_', ' ')} ~ {obj}": round(value, 3)
                                for (hand, obj), value in judged.items() if value >= F_SHOWN}}

    def _learning(self, interactive: Any, events: list[dict[str, Any]], t: float) -> None:
        for index, record in enumerate(interactive.demonstrations):
            if index == len(self._verdicts):
                events.append({"t": t, "kind": "segment", "index": index, "start": round(record.start, 3),
                               "end": round(record.end, 3), "hand": record.hand, "moved": record.moved,
                               "linked": dict(record.linked)})
                self._verdicts.append("pending")
            if record.verdict != self._verdicts[index]:
                events.append({"t": t, "kind": "verdict", "index": index, "verdict": record.verdict})
                self._verdicts[index] = record.verdict
        for report in interactive.reports[self._reports:]:
            events.append({
                "t": t, "kind": "learned", "count": report.count,
                "ranking": {name: round(score, 3) for name, score in report.ranking.items()},
                "metric": None if report.metric is None else round(report.metric, 4),
                "request": report.request, "relearned": report.relearned,
                "skill": None if report.skill is None else skill_drawing(report.skill),
            })
        self._reports = len(interactive.reports)
