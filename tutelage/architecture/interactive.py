"""The interactive session: the robot watches its tutor, learns, and reproduces (Sect. 5.1, 6.1).

One loop, once per control period:

    sense -> turn what was perceived into events -> the chart -> tick the active primitives -> controller

The session (`Session`) senses and moves. The events come from perception (a posture
recognised, a demonstration segment started or ended by the online segmentation of
the tutor's hands against the objects, the linked objects changed, a linked object
lost) and from the primitives the chart's active states run (converged, failed with a
reason). The state chart (`tutelage.sequencing.chart`) decides what they mean where;
this host starts and stops what its states ask for, and keeps the learning: a
confirmed demonstration goes to the `SkillLearner`, the learned skill to skill memory
(on disk, atomically), and into the sequence of procedural memory the tutor asks for.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tutelage.architecture.session import GAZE_NODE, Session
from tutelage.description.robot import RobotDescription
from tutelage.description.shapes import Sphere
from tutelage.description.tutor import TutorDescription
from tutelage.learning.online_segmentation import OnlineSegmenter, SegmentEvent
from tutelage.memory.pom import PersistentObjectMemory, confidence, feature_frame
from tutelage.memory.procedural import FilledSequence, ProceduralMemory, SkillDoesNotFit, Step
from tutelage.memory.skill_memory import SkillMemory
from tutelage.perception.attention import Attention
from tutelage.perception.motion_tracker import TrackerSettings
from tutelage.scenarios.faults import Fault
from tutelage.scenarios.gestures import Gesture
from tutelage.scenarios.scene import SceneDescription
from tutelage.sequencing.chart import ConfigurationRecorder, SessionChart, Task, active_configuration, session_chart
from tutelage.sequencing.events import (
    ChartEvent,
    LinkedObjectsChanged,
    ObjectDropped,
    ObjectLost,
    ObjectSure,
    ObjectUnsure,
    Posture,
    PostureRecognised,
    PrimitiveConverged,
    PrimitiveFailed,
    SegmentEnded,
    SegmentStarted,
)
from tutelage.sequencing.learned import LearnedMovement
from tutelage.sequencing.movement_planning import (
    MovementOptimisation,
    MovementPlanner,
    PlannedAhead,
    plan_request,
)
from tutelage.sequencing.learner import (
    REST_GAP,
    LearningReport,
    NotADemonstration,
    SkillLearner,
    demonstration_from_memory,
    support_gap_at,
)
from tutelage.sequencing.primitive import Primitive, RobotContext, Status
from tutelage.sequencing.scripted import AwaitRest, LookAt
from tutelage.sequencing.steps import scripted_primitive

TUTOR_HAND = Sphere(0.045)
"""The tutor's hand as segmentation sees it [m]: a sphere about the tracked hand centre."""
AT_REST = 1.5
"""[s] a demonstration goes on this long after its segment, the moved object at rest where it
was put: the relation the movement ends in is the one the demonstrations agree on most."""
RAISING_BELOW_SHOULDER = 0.4
"""[m] a tutor's hand this far below its shoulder, or higher, is going up to a posture ..."""
HAND_AT_OBJECT = 0.15
"""[m] ... unless it is this near an object (it lifts the object)."""
LOST_CONFIDENCE = 0.2
"""A linked object whose confidence (eq. 1) falls below this is lost."""
UNSURE_AFTER = 0.25
"""[s] unseen this long, a linked object is unsure: the robot holds still until it is seen again.
Not while a sensor sees something in front of it (`pom.is_covered`): reaching over an object, the
robot's own arm or what it carries hides it from the head camera, and holding still would keep it
hidden."""
SURE = confidence(UNSURE_AFTER)
"""The confidence (eq. 1) a linked object needs for a step to act on it. Eq. (1) with the paper's
parameters stays near 1 for seconds (it is how long the robot believes in an object it does not
see); acting needs fresher percepts, so the threshold is its value at `UNSURE_AFTER` (1 - 5e-7)."""
HANDLING = 0.2
"""[m] a tutor's hand this near a linked object's centre may be moving it: the robot is unsure of it."""
CENTRES = "L1.center@L2.center"
"""The space the result's learning record sets beside the selected one (the paper's Fig. 12 / 13)."""


@dataclass
class DemonstrationRecord:
    """A segment the robot saw, and what became of it."""

    start: float
    end: float
    hand: str
    moved: str
    linked: dict[str, str]
    verdict: str = "pending"  # "remembered", "ignored", or why it is not a demonstration
    metric: float | None = None
    ranking: dict[str, float] = field(default_factory=dict)
    request: str | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "start": round(self.start, 3),
            "end": round(self.end, 3),
            "hand": self.hand,
            "moved": self.moved,
            "linked": self.linked,
            "verdict": self.verdict,
            "metric": None if self.metric is None else round(self.metric, 4),
            "best_space": next(iter(self.ranking), None),
            "request": self.request,
        }


class InteractiveSession:
    """The robot's mind in a session with its tutor: it watches, learns and reproduces.

    Args:
        robot, scene, tutor: the robot, the scene and the tutor's body.
        gestures: the tutor's script (demonstrations, confirmations, instructions).
        procedural: the named sequences, each with a slot for the learned skill.
        skill_name: the name under which the skill is learned and stored.
        skills: the skill memory's directory (a temporary one if None).
        task_space: force this space instead of selecting one (the ablation).
        include_angle: also select and model an angle space (pouring, footnote 1).
        sensor, tracker, seed: how the robot sees, and the seed of noise and tutor.
        echo: called with every progress line.
        fault: a fault the world injects into the reproduction (`tutelage.scenarios.faults`), or None.
    """

    def __init__(
        self,
        robot: RobotDescription,
        scene: SceneDescription,
        tutor: TutorDescription,
        gestures: list[Gesture],
        procedural: ProceduralMemory,
        skill_name: str,
        skills: str | Path | None = None,
        task_space: str | None = None,
        sensor: str = "tracker",
        tracker: TrackerSettings = TrackerSettings(),
        seed: int = 0,
        echo: Callable[[str], None] | None = print,
        optimise: bool = False,
        include_angle: bool = False,
        fault: Fault | None = None,
    ) -> None:
        self.session = Session(robot, scene, echo=echo, tutor=tutor, gestures=gestures, sensor=sensor,
                               tracker=tracker, seed=seed, fault=fault)
        self.procedural = procedural
        self.learner = SkillLearner(skill_name, task_space=task_space, include_angle=include_angle, seed=seed)
        self._temporary = tempfile.TemporaryDirectory(prefix="tutelage-skills-") if skills is None else None
        self.skill_memory = SkillMemory(skills if skills is not None else self._temporary.name)
        self.segmenter = OnlineSegmenter(
            {"left_hand": TUTOR_HAND, "right_hand": TUTOR_HAND},
            {name: (obj.proxy.shape, np.asarray(obj.proxy.pos)) for name, obj in scene.objects.items()},
        )
        self.demonstrations: list[DemonstrationRecord] = []
        self.reports: list[LearningReport] = []
        self.requests: list[dict[str, Any]] = []
        self.roles: dict[str, str] = {}
        self.filled: FilledSequence | None = None
        self.homes: dict[str, np.ndarray] = {}
        self._pending: tuple[DemonstrationRecord, str] | None = None  # under confirmation, and its label
        self._running: dict[tuple[str, str], tuple[Task, Primitive]] = {}
        self._postures_seen = 0
        self._segmented_until = -np.inf
        self._linked: dict[str, str | None] = {}
        self._lost: set[str] = set()
        self._unsure: dict[str, str] = {}
        self.incidents: list[dict[str, Any]] = []
        """What the robot noticed go wrong while reproducing: {"t", "event", "name", "role", "why"} each."""
        self.planner = MovementPlanner() if optimise else None
        self.planned: PlannedAhead | None = None
        self.movement: LearnedMovement | None = None
        """The learned movement of the last sequence the robot ran."""
        self.chart: SessionChart = session_chart(procedural, self)
        self.session.interactive = self
        self.recorder = ConfigurationRecorder(self.chart, lambda: self.session.world.time,
                                              on_change=lambda active: setattr(self.session, "active_states", active))

    # -- the loop ------------------------------------------------------------------------

    @property
    def ctx(self) -> RobotContext:
        return self.session.ctx

    def run(self, max_time: float) -> str | None:
        """Run until the chart reaches an outcome (a sequence done, or failed) or `max_time` [s].

        Returns the chart's outcome (e.g. "one_handed_done", "grasp_failed") or None.
        """
        session = self.session
        end = session.world.time + max_time
        while session.world.time < end and self.chart.outcome is None:
            self.step()
        return self.chart.outcome

    def step(self) -> None:
        """One control period: the primitives act, the world moves and is sensed, events go to the chart."""
        self._tick_primitives()
        self.session.tick()
        for event in self._perceived():
            self.chart.dispatch(event)

    def _tick_primitives(self) -> None:
        self.ctx.time = self.session.world.time
        for key, (task, primitive) in list(self._running.items()):
            if self._running.get(key, (None, None))[1] is not primitive:
                continue  # stopped by an event of a primitive ticked before it
            status = primitive.tick(self.ctx)
            if status is Status.RUNNING:
                continue
            del self._running[key]
            if status is Status.DONE:
                self.chart.dispatch(PrimitiveConverged(self.ctx.time, task.state, task.primitive))
            else:
                self.chart.dispatch(PrimitiveFailed(self.ctx.time, task.state, task.primitive,
                                                    reason=primitive.failure or "failed"))

    def _perceived(self) -> list[ChartEvent]:
        """What perception reported since the last control period, as chart events."""
        session, now = self.session, self.session.world.time
        events: list[ChartEvent] = []
        postures = session.postures
        for time, posture in postures[self._postures_seen:]:
            events.append(PostureRecognised(time, Posture(posture)))
        self._postures_seen = len(postures)
        linked = {role: obj for role, obj in session.pom.linked.items()}
        if linked != self._linked:
            self._linked = linked
            events.append(LinkedObjectsChanged(now, {r: o for r, o in linked.items() if o is not None}))
        # Reproducing, the sequence's roles are what must stay in sight; the attention's binding may
        # move on to an object the robot has not looked at since (and so whose confidence fell).
        for role, obj in (self._bound_roles() or linked).items():
            if obj is None or obj not in session.pom.objects:
                continue
            lost = session.pom.confidence(obj) < LOST_CONFIDENCE
            if lost and obj not in self._lost:
                events.append(ObjectLost(now, obj, role))
            self._lost = (self._lost | {obj}) if lost else (self._lost - {obj})
        events += self._dropped(now) + self._sureness(now)
        events += self._segment_events()
        return events

    def _dropped(self, now: float) -> list[ChartEvent]:
        """Objects the body schema has in a hand that touch no longer feels there: they dropped.

        The body schema lets go of them, so that the sensors place them where they fall.
        """
        pom, events = self.session.pom, []
        for name in [n for n in pom.objects if pom.holder(n) is not None]:
            side = pom.holder(name)
            if self.ctx.hands.holding(side) == name:
                continue
            pom.release(name)
            if self.ctx.collision is not None:
                self.ctx.collision.refresh()
            role = next((r for r, o in self.roles.items() if o == name), None)
            self._incident(now, "dropped", name, role, f"touch feels nothing in the {side} hand")
            events.append(ObjectDropped(now, name, side, role))
        return events

    def _sureness(self, now: float) -> list[ChartEvent]:
        """ObjectUnsure / ObjectSure as the bound linked objects no hand holds turn unsure or sure again, while reproducing."""
        pom, events = self.session.pom, []
        unsure = {role: why for role, obj in self._bound_roles().items() if obj in pom.objects
                  and pom.holder(obj) is None for why in [self._why_unsure(obj)] if why is not None}
        for role, why in unsure.items():
            if role not in self._unsure:
                self._incident(now, "unsure", self.roles[role], role, why)
                events.append(ObjectUnsure(now, self.roles[role], role, why))
        for role in [r for r in self._unsure if r not in unsure]:  # in order: a set's would vary from run to run
            self._incident(now, "sure", self.roles[role], role, None)
            events.append(ObjectSure(now, self.roles[role], role))
        self._unsure = unsure
        return events

    def _bound_roles(self) -> dict[str, str]:
        """The linked objects' roles a sequence bound, from its start to its outcome; else empty."""
        return self.roles if self.chart.outcome is None else {}

    def _why_unsure(self, name: str) -> str | None:
        """Why the robot is not sure enough where object `name` is to act on it, or None."""
        pom = self.session.pom
        certainty = pom.confidence(name)
        if certainty < SURE and not pom.is_covered(name):
            return f"no sensor has reported it for {pom.time - pom.objects[name].last_update:.2f} s " \
                   f"(confidence 1 - {1.0 - certainty:.1e}, below 1 - {1.0 - SURE:.1e})"
        tutor = pom.tutor
        if tutor is not None:
            centre = pom.pose(feature_frame(name, "center"))[:3, 3]
            for side in ("left", "right"):
                if np.linalg.norm(tutor.parts[f"{side}_hand"] - centre) < HANDLING:
                    return f"the tutor's {side} hand is at it"
        return None

    def _incident(self, now: float, event: str, name: str, role: str | None, why: str | None) -> None:
        self.incidents.append({"t": round(now, 3), "event": event, "name": name, "role": role, "why": why})

    def unsure(self) -> dict[str, str]:
        return dict(self._unsure)

    def _segment_events(self) -> list[ChartEvent]:
        """Push the short-term memory's new snapshots through the online segmentation."""
        new = []
        for snapshot in reversed(self.session.perception.short_term.snapshots):
            if snapshot.time <= self._segmented_until:
                break
            new.append(snapshot)
        events: list[ChartEvent] = []
        for snapshot in reversed(new):
            hands = {part: x for part, x in snapshot.tutor.items() if part.endswith("_hand") and part in snapshot.sensed}
            known = {name: pose for name, pose in snapshot.objects.items() if np.all(np.isfinite(pose))}
            sensed = {name: pose for name, pose in known.items() if name in snapshot.sensed}
            moving = {obj for _, obj in self.segmenter.open_segments if obj in known}
            airborne = [obj for obj in moving if support_gap_at(self.session.pom, obj, known) > REST_GAP]
            found = self.segmenter.push(snapshot.time, hands, sensed, airborne)
            events += [self._segment_event(segment) for segment in found]
            self._segmented_until = snapshot.time
        return events

    def _segment_event(self, found: SegmentEvent) -> ChartEvent:
        if found.kind == "started":
            self.ctx.say(f"the tutor's {found.hand.replace('_', ' ')} moves {found.object}")
            return SegmentStarted(found.time)
        memory = self.session.perception.short_term
        linked = {r: o for r, o in memory.linked_at(found.time).items() if o is not None}
        record = DemonstrationRecord(found.start, found.time, found.hand, found.object, linked)
        self.demonstrations.append(record)
        label = f"demonstration {len(self.demonstrations)}"
        try:
            end = min(found.time + self.segmenter.merge_gap, self.session.world.time)  # until the object rests
            demonstration = demonstration_from_memory(memory, self.session.pom, found.start, end, found.object, label,
                                                      linked_at=found.time)
            demonstration.check_relative_motion()
        except (NotADemonstration, ValueError) as why:
            record.verdict = f"not a demonstration: {why}"
            roles = tuple(r for r, o in linked.items() if o == found.object)
            return SegmentEnded(found.time, found.start, roles, why=str(why).removeprefix(f"{label}: "))
        self._pending = (record, label)
        return SegmentEnded(found.time, found.start, tuple(linked))

    # -- ChartHost -----------------------------------------------------------------------

    def start_primitive(self, task: Task) -> None:
        primitive = self._primitive(task)
        if primitive is None:
            return
        self.ctx.time = self.session.world.time
        primitive.start(self.ctx)
        self._running[(task.state, task.primitive)] = (task, primitive)

    def stop_primitive(self, task: Task) -> None:
        _, primitive = self._running.pop((task.state, task.primitive), (None, None))
        if primitive is not None:
            primitive.stop(self.ctx)

    def learn(self) -> None:
        if self._pending is None:
            self.log("There is no demonstration to remember.")
            return
        record, label = self._pending
        self._pending = None
        memory, end = self.session.perception.short_term, min(record.end + AT_REST, self.session.world.time)
        try:  # the window now reaches on to where the object rests, and may tell otherwise
            demonstration = demonstration_from_memory(memory, self.session.pom, record.start, end, record.moved,
                                                      label, linked_at=record.end)
        except NotADemonstration as why:
            record.verdict = f"not a demonstration: {why}"
            self.log(f"I cannot learn from that after all: {why}.")
            return
        report = self.learner.remember(demonstration)
        self.reports.append(report)
        record.verdict, record.metric, record.ranking, record.request = (
            "remembered", report.metric, report.ranking, report.request)
        if report.skill is not None:
            path = self.skill_memory.store(report.skill)
            where = path if self._temporary is None else f"{path.name} of a temporary skill memory"
            top = ", ".join(f"{name} {score:.1f}" for name, score in list(report.ranking.items())[:3])
            how = "learned anew" if report.relearned else "updated incrementally"
            self.log(f"skill {report.skill.name} {how} from {report.count} demonstrations in "
                     f"{report.skill.task_space} (metric {report.metric:.2f}; pool: {top}); stored in {where}")
        if report.request is not None:
            self.requests.append({"t": round(self.session.world.time, 3), "after": report.count,
                                  "reason": report.request})

    def discard(self) -> None:
        if self._pending is not None:
            self._pending[0].verdict = "ignored"
        self._pending = None

    def has_skill(self) -> bool:
        return self.learner.skill is not None

    def learning_request(self) -> str | None:
        return self.reports[-1].request if self.reports else None

    def log(self, message: str) -> None:
        self.ctx.say(message)

    # -- primitives of the chart's tasks -------------------------------------------------

    def _primitive(self, task: Task) -> Primitive | None:
        """The primitive that runs `task`, or None for tasks that need no movement."""
        kind = task.primitive
        if kind in ("attention", "segmentation", "hold"):
            if kind == "attention":
                self._look("attention")
            return None
        if kind == "look_at":
            return Gazing(task.target, self._look)
        if kind == "await_rest":
            return AwaitRest(self.roles[task.target])
        if kind == "watch":
            return WatchingTheTutor(self.session.attention, self._look, self.has_skill)
        if kind == "sequence":
            self._prepare(task)
            return None
        return self._step(task.step)

    def _look(self, target: str | None) -> None:
        """Turn the head: "tutor" and "attention" follow the attention's gaze point, L1/L2 the object."""
        attention = self.session.attention
        attention.waiting_for_tutor = target == "tutor"
        if target in ("tutor", "attention"):
            if not self.session.pom.tree.has(GAZE_NODE):
                self.session.follow_attention()
            LookAt(GAZE_NODE).start(self.ctx)
        elif target in self.roles:
            LookAt(self.roles[target]).start(self.ctx)

    def _prepare(self, task: Task) -> None:
        """Entering a sequence: fix the linked objects' roles and slot the learned skill."""
        linked = {r: o for r, o in self.session.pom.linked.items() if o is not None}
        sequence = task.sequence
        assert sequence is not None and self.learner.skill is not None
        try:
            missing = [role for role in sequence.slot.relates if role not in linked]
            if missing:
                raise SkillDoesNotFit(f"no object is linked as {', '.join(missing)}")
            self.filled = self.procedural.fill(sequence.name, self.learner.skill)
        except SkillDoesNotFit as error:
            self.chart.dispatch(PrimitiveFailed(self.session.world.time, task.state, "sequence", reason=str(error)))
            return
        self.roles = {role: linked[role] for role in sequence.slot.relates}
        self.homes = {obj: self.session.pom.pose(obj)[:3, 3].copy() for obj in self.roles.values()}
        self.log(f"the {sequence.name.replace('_', '-')} sequence with {self.learner.skill.task_space}: "
                 + ", ".join(f"{role} = {obj}" for role, obj in self.roles.items()))
        if self.planner is not None:
            self.planned = self.planner.submit(plan_request(
                self.session.pom, self.ctx.controller.q, self.roles, self.filled.sequence.steps, self.homes,
                self.session.world.scene.table.height, self.filled.skill, MovementOptimisation(),
                self.ctx.controller.ik.dt))

    def close(self) -> None:
        """Stop the planner's worker process, if there is one."""
        if self.planner is not None:
            self.planner.close()

    def _step(self, step: Step | None) -> Primitive:
        assert step is not None
        if step.kind == "skill":
            assert self.filled is not None
            assert step.slot is not None
            self.movement = LearnedMovement(self.filled.skill, optimisation=self.planned, touch=step.slot.touch,
                                            roles=self.roles)
            return self.movement
        return scripted_primitive(step, self.roles, self.homes, self.session.world.scene.table.height)

    # -- the result ----------------------------------------------------------------------

    def summary(self) -> dict[str, Any]:
        """What was learned and how: the JSON-ready part of a run's result."""
        skill = self.learner.skill
        return {
            "mode": "learned",
            "selected_space": None if skill is None else skill.task_space,
            "pool_scores": {} if not self.reports else {k: round(v, 3) for k, v in self.reports[-1].ranking.items()},
            "demonstrations": [d.as_dict() for d in self.demonstrations],
            "metric_after_each": [None if r.metric is None else round(r.metric, 4) for r in self.reports],
            "requests": self.requests,
            "chart": self.recorder.entries,
            "outcome": self.chart.outcome,
            "roles": self.roles,
            "configuration": active_configuration(self.chart),
            "optimised": self.planner is not None,
            "planning": None if self.planned is None else self.planned.report,
            "optimisation": None if self.movement is None or self.movement.optimised is None
            else self.movement.optimised.as_dict(),
            "learning": learning_record(self.learner),
            "incidents": self.incidents,
        }


def learning_record(learner: SkillLearner) -> dict[str, Any] | None:
    """The remembered demonstrations on their common time base in the selected space and the
    centre-to-centre one, with eq. (8)'s per-step terms (Fig. 12 / 13); None before two.

    JSON-ready: "time_s" (T,), and per space "aligned" (n, T, 3) [m] and "terms" (T,).
    """
    selection, skill = learner.selection, learner.skill
    if selection is None or skill is None:
        return None
    terms = {s.name: s.terms for s in selection.positions}
    return {
        "time_s": np.round(skill.times(), 4).tolist(),
        "spaces": {name: {"aligned": np.round(selection.alignments[name].trajectories, 5).tolist(),
                          "terms": np.round(terms[name], 5).tolist()}
                   for name in dict.fromkeys([skill.task_space, CENTRES])},
    }


class Gazing(Primitive):
    """Look at a target ("tutor", "L1", "L2") and keep looking; converged once it has looked for `dwell` s."""

    def __init__(self, target: str | None, look: Callable[[str | None], None], dwell: float = 1.0) -> None:
        self.target, self.look, self.dwell = target, look, dwell
        self.name = f"look at {target}"
        self._since = 0.0

    def start(self, ctx) -> None:
        self.look(self.target)
        self._since = ctx.time

    def tick(self, ctx) -> Status:
        return Status.DONE if ctx.time - self._since >= self.dwell else Status.RUNNING


class WatchingTheTutor(Primitive):
    """Follow the attention, with the tutor kept in view (`Attention.expecting_tutor`) while an
    instruction may come (`expecting`: a skill has been learned), and look at the tutor
    (`Attention.waiting_for_tutor`) while a hand goes up away from the objects.

    The robot must then see a new demonstration or objects set out and made salient on the
    table, and the tutor's postures, which a head camera sees only with the tutor in view:
    the table's objects and a raised hand do not fit in its view together. Never done: it
    runs until its state is left.
    """

    name = "watch the tutor and the table"

    def __init__(self, attention: Attention, look: Callable[[str | None], None], expecting: Callable[[], bool]) -> None:
        self.attention, self.look, self.expecting = attention, look, expecting

    def start(self, ctx: RobotContext) -> None:
        self.look("attention")

    def tick(self, ctx: RobotContext) -> Status:
        expecting = self.expecting()
        self.attention.expecting_tutor = expecting
        self.attention.waiting_for_tutor = expecting and self._hand_going_up(ctx.pom)
        return Status.RUNNING

    @staticmethod
    def _hand_going_up(pom: PersistentObjectMemory) -> bool:
        """Whether a tutor's hand a sensor sees is up near its shoulder, away from every object: a
        posture is coming, which the camera sees only with the tutor in view (no object and the
        raised hand fit in its view together). A lost hand is not known to be going up: the
        attention looks for it instead."""
        tutor = pom.tutor
        if tutor is None:
            return False
        for side in ("left", "right"):
            if f"{side}_hand" not in tutor.seen:
                continue
            hand = tutor.parts[f"{side}_hand"]
            up = hand[2] > tutor.parts[f"{side}_shoulder"][2] - RAISING_BELOW_SHOULDER
            if up and all(np.linalg.norm(hand - pom.pose(name)[:3, 3]) > HAND_AT_OBJECT for name in pom.objects):
                return True
        return False

    def stop(self, ctx: RobotContext) -> None:
        self.attention.expecting_tutor = self.attention.waiting_for_tutor = False
