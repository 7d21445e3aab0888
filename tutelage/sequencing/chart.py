"""The interactive session's hierarchical state chart (paper Sect. 2.3, 5.1; Fig. 9).

Built on python-statemachine's `StateChart` (SCXML semantics: compound and parallel
states, history, guards, eventless transitions). The chart is declared, printed and
tested apart from the robot: it acts only through a `ChartHost`, which the session
provides. Every state that runs something declares its `Task`s; entering the state
starts them (`host.start_primitive`), leaving it stops them (`host.stop_primitive`),
so a preempted or finished state never leaves a primitive running.

The shape (ids as in `describe_chart`):

    observing                 attention and segmentation run
      watching                a raised hand is an instruction (guarded: a skill exists);
                              with a skill, the tutor is kept in view, looked at as a hand goes up
      segmenting              the tutor is demonstrating; postures mean nothing here
    confirm                   the robot looks at the tutor: left hand = remember, right = ignore
    learn                     host.learn(); then, eventless:
    request_demonstration       if the learner needs more (it looks at the tutor, asks), or
    await_instruction           as in watching;
                                left hand = one-handed, both hands = bimanual
    reproduce (parallel)
      movement                one compound per sequence of procedural memory:
        one_handed              one_handed_steps (history one_handed_resume)
                                  one_handed_reach -> ..._grasp -> ..._lift -> ..._skill
                                  -> ..._release -> ..._return, on their own "converged"
                                  one_handed_regrasp_L1   L1 dropped (touch): wait until it rests,
                                                          reach, grasp, lift it where it lies, then
                                                          the skill again
                                one_handed_stopped   the tutor's stop signal holds it here
                                one_handed_unsure    a linked object the step needs is unsure
                                                     (eq. 1, or in the tutor's hand): it holds
                                                     here, and goes on (history) once it is sure
                                one_handed_done      final: back to observing
        bimanual                the same, with the bimanual steps
      gaze                    beside the movement: gaze_L1 / gaze_L2 / gaze_tutor, following
                              the gaze of the active step (the tutor while stopped)
    failure                   one state per thing that can fail: reach_failed, grasp_failed,
                              ..., sequence_failed, linked_object_lost

The same posture means different things by state: the left hand is "remember" in
`confirm`, "one-handed" in `watching`/`await_instruction`/`failure`, and "go on" in a
`*_stopped` state (resuming the step that was stopped, through the history state); the
right hand is "ignore" in `confirm` and "stop" while a movement runs.
"""

from __future__ import annotations

import types
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from statemachine import HistoryState, State, StateChart

from tutelage.memory.procedural import GAZE_TARGETS, STEP_FIELDS, MovementSequence, ProceduralMemory, Step
from tutelage.sequencing.events import (
    ChartEvent,
    ObjectDropped,
    ObjectLost,
    ObjectSure,
    ObjectUnsure,
    Posture,
    PrimitiveEvent,
    PrimitiveFailed,
    SegmentEnded,
)

# -- what the chart asks of the session -----------------------------------------------


@dataclass(frozen=True)
class Task:
    """Something a state runs while it is active.

    state: id of the chart state that runs it; the primitive's events must carry it.
    primitive: "attention", "segmentation", "look_at", "watch" (the attention,
        keeping the tutor in view once a skill is learned), "hold", "await_rest" (wait
        until the linked object `target` is at rest: a dropped one), "sequence" (prepare the
    learned skill for a sequence: slot it, optimise ahead) or a step kind of procedural
    memory ("reach", "grasp", "lift", "skill", "release", "place", "return").
    target: what a "look_at" looks at ("tutor", "L1", "L2"), or what an "await_rest" waits for.
    sequence, step: the procedural-memory sequence and step it belongs to, if any.
    """

    state: str
    primitive: str
    target: str | None = None
    sequence: MovementSequence | None = None
    step: Step | None = None


class ChartHost(Protocol):
    """What the chart calls into; the session implements it."""

    def start_primitive(self, task: Task) -> None:
        """A state that runs `task` was entered: start it (it reports through events)."""

    def stop_primitive(self, task: Task) -> None:
        """The state was left: stop `task` now (a late event of it is ignored)."""

    def learn(self) -> None:
        """Remember the demonstration under confirmation and update the skill with it."""

    def discard(self) -> None:
        """Forget the demonstration under confirmation; it leaves no trace in the skill."""

    def has_skill(self) -> bool:
        """Whether a learned skill exists to reproduce."""

    def learning_request(self) -> str | None:
        """Why the learner needs another demonstration, or None if it has learned enough."""

    def unsure(self) -> dict[str, str]:
        """The linked objects the robot is not sure enough of now: role -> why."""

    def log(self, message: str) -> None:
        """A spoken-style progress line."""


# -- the chart's behaviour: guards and actions, shared by every built chart ------------


class SessionChart(StateChart):
    """Base of the built chart: the guards and actions its transitions name.

    Build one with `session_chart(memory, host)`. Feed it with `dispatch(event)`.
    """

    catch_errors_as_events = False  # a host that raises is a bug: let it propagate
    tasks: Mapping[str, tuple[Task, ...]] = types.MappingProxyType({})
    gaze_of: Mapping[str, str] = types.MappingProxyType({})

    def __init__(self, host: ChartHost, **kwargs: Any) -> None:
        self.host = host
        self.outcome: str | None = None
        self.looking_for: str = "tutor"
        """Where the robot looks while it holds for an unsure object: that object's role."""
        self._said_sure: ObjectSure | None = None
        super().__init__(**kwargs)

    def dispatch(self, event: ChartEvent) -> None:
        """Send a typed event; guards and actions receive it as `signal`."""
        self.send(event.trigger, signal=event)

    def take_outcome(self) -> str | None:
        """The outcome reached (None if none), cleared: a session that goes on runs to its next one."""
        outcome, self.outcome = self.outcome, None
        return outcome

    # entering a state starts its tasks, leaving it stops them
    def on_enter_state(self, state: State) -> None:
        for task in self.tasks.get(state.id, ()):
            self.host.start_primitive(task)

    def on_exit_state(self, state: State) -> None:
        for task in self.tasks.get(state.id, ()):
            self.host.stop_primitive(task)

    # guards
    def is_own(self, source: State, signal: ChartEvent | None = None) -> bool:
        """The event comes from the primitive of the transition's source state."""
        return isinstance(signal, PrimitiveEvent) and signal.state == source.id

    def is_demonstration(self, signal: ChartEvent | None = None) -> bool:
        return isinstance(signal, SegmentEnded) and signal.is_demonstration

    def has_skill(self) -> bool:
        return self.host.has_skill()

    def needs_more_demonstrations(self) -> bool:
        return self.host.learning_request() is not None

    def lost_linked_object(self, signal: ChartEvent | None = None) -> bool:
        return isinstance(signal, ObjectLost) and signal.role is not None

    def all_sure(self) -> bool:
        return not self.host.unsure()

    def wanted_gaze(self) -> str:
        """Where the active movement state wants the robot to look (at what it is unsure of, while it holds)."""
        for state in self.configuration:
            if state.id.endswith("_unsure"):
                return self.looking_for
            if state.id in self.gaze_of:
                return self.gaze_of[state.id]
        return "tutor"

    # actions
    def say_not_a_demonstration(self, signal: SegmentEnded) -> None:
        if signal.why is not None:
            self.host.log(f"That was not a demonstration: {signal.why}.")
            return
        involved = ", ".join(signal.linked) or "no linked object"
        self.host.log(f"That was not a demonstration: it involved {involved}, not both L1 and L2.")

    def ask_to_confirm(self, signal: SegmentEnded) -> None:
        self.host.log(
            f"I saw a demonstration from {signal.start:.2f} s to {signal.time:.2f} s. "
            "Raise your left hand to remember it, your right hand to ignore it."
        )

    def remember(self) -> None:
        self.host.log("I will remember that demonstration.")

    def ignore(self) -> None:
        self.host.discard()
        self.host.log("I will ignore that demonstration.")

    def on_enter_reproduce(self) -> None:
        self.outcome = None

    def on_enter_learn(self) -> None:
        self.host.learn()

    def on_enter_request_demonstration(self) -> None:
        self.host.log(f"Please show me once more: {self.host.learning_request()}.")

    def say_nothing_learned(self) -> None:
        self.host.log("I have not learned anything yet, so I cannot do it. Please show me first.")

    def say_stopped(self) -> None:
        self.host.log("Stopped. Raise your left hand and I will go on.")

    def say_failure(self, target: State, signal: ChartEvent) -> None:
        if isinstance(signal, ObjectLost):
            why = f"I lost sight of {signal.name} ({signal.role})"
        elif isinstance(signal, PrimitiveFailed):
            why = f"{signal.primitive} in {signal.state} failed: {signal.reason}"
        else:
            assert isinstance(signal, PrimitiveEvent)
            why = f"{signal.primitive} in {signal.state} timed out"
        self.outcome = target.id
        self.host.log(f"{why}; stopping ({target.id}).")

    def say_dropped(self, signal: ObjectDropped) -> None:
        self.host.log(f"{signal.name} ({signal.role}) is not in my {signal.side} hand any more: it dropped. "
                      "I take it again where it lies.")

    def say_unsure(self, signal: ObjectUnsure) -> None:
        self.looking_for = signal.role
        self.host.log(f"I am not sure where {signal.name} ({signal.role}) is: {signal.why}. I hold still.")

    def say_sure(self, signal: ObjectSure) -> None:
        if signal is self._said_sure:  # python-statemachine 3.2 runs a transition to a history state's actions twice
            return
        self._said_sure = signal
        self.host.log(f"I am sure of {signal.name} ({signal.role}) again: I go on.")

    def say_gaze_failed(self, signal: PrimitiveFailed) -> None:
        self.host.log(f"I cannot look there ({signal.state}: {signal.reason}); I go on without.")

    def say_done(self, sequence: str) -> None:
        self.outcome = f"{sequence}_done"
        self.host.log(f"Done with {sequence}.")


# -- building the chart from procedural memory -----------------------------------------


def _guard(name: str, test: Callable[[SessionChart], bool]) -> Callable[..., bool]:
    """A named guard (the name is what `describe_chart` prints)."""

    def guard(machine: SessionChart) -> bool:
        return test(machine)

    guard.__name__ = guard.__qualname__ = name
    return guard


def _action(name: str, act: Callable[[SessionChart], None]) -> Callable[..., None]:
    """A named transition action."""

    def action(machine: SessionChart) -> None:
        act(machine)

    action.__name__ = action.__qualname__ = name
    return action


def _signal_guard(name: str, test: Callable[[ChartEvent | None], bool]) -> Callable[..., bool]:
    """A named guard on the event's signal."""

    def guard(signal: ChartEvent | None = None) -> bool:
        return test(signal)

    guard.__name__ = guard.__qualname__ = name
    return guard


def _compound(name: str, body: Mapping[str, Any], **options: Any) -> State:
    """A compound (or, with parallel=True, parallel) state holding the states of `body`."""
    base = State.Parallel if options.pop("parallel", False) else State.Compound
    return types.new_class(name, (base,), kwds=options, exec_body=lambda namespace: namespace.update(body))


class _Declaration:
    """What a chart is built from: transitions by event (one class attribute each), tasks, gaze."""

    def __init__(self) -> None:
        self.by_event: dict[str, Any] = {}
        self.tasks: dict[str, tuple[Task, ...]] = {}
        self.gaze_of: dict[str, str] = {}

    def on(self, event: str, source: State, target: State | None = None, **options: Any) -> None:
        """A transition on `event`; without a target, an internal one that only runs its actions."""
        transition = source.to(target, **options) if target is not None else source.to.itself(internal=True, **options)
        self.by_event[event] = self.by_event[event] | transition if event in self.by_event else transition


def _sequence_state(sequence: MovementSequence, chart: _Declaration, failures: Mapping[str, State]) -> State:
    """One sequence: its steps chained on their own "converged", a stop with history, done.

    A step's failure or time-out goes to the failure state of its kind ("grasp_failed").
    A held object that drops goes to its regrasp steps (`MovementSequence.regrasp`),
    which lead to the skill again. A step whose sensed objects (`Step.sensed`) become
    unsure holds in `<name>_unsure` and goes on (through the history) once all are sure.
    """
    name = sequence.name
    ids = [f"{name}_{step.name}" for step in sequence.steps]
    steps = {state_id: State(initial=index == 0) for index, state_id in enumerate(ids)}
    skill = steps[ids[next(i for i, step in enumerate(sequence.steps) if step.slot is not None)]]
    regrasps = {role: sequence.regrasp(role) for role in sequence.slot.attached}
    regrasp_states = {role: {f"{name}_{step.name}": State() for step in chain} for role, chain in regrasps.items() if chain}
    settle = {role: State(initial=True) for role in regrasp_states}
    history = HistoryState()
    holder = _compound(f"{name}_steps", {
        **steps,
        **{f"{name}_regrasp_{role}": _compound(f"{name}_regrasp_{role}", {f"{name}_regrasp_{role}_settle": settle[role],
                                                                          **states})
           for role, states in regrasp_states.items()},
        f"{name}_resume": history,
    })
    stopped, unsure, done = State(), State(), State(final=True)
    state = _compound(name, {f"{name}_steps": holder, f"{name}_stopped": stopped, f"{name}_unsure": unsure,
                             f"{name}_done": done})

    chart.tasks[name] = (Task(name, "sequence", sequence=sequence),)
    for holding in (f"{name}_stopped", f"{name}_unsure"):
        chart.tasks[holding] = (Task(holding, "hold"),)
    chart.gaze_of[f"{name}_stopped"] = "tutor"
    chained = [(sequence.steps, ids, [*(steps[i] for i in ids[1:]), done])]
    chained += [(regrasps[role], list(states), [*list(states.values())[1:], skill]) for role, states in regrasp_states.items()]
    every = {**steps, **{i: s for states in regrasp_states.values() for i, s in states.items()}}
    for chain, chain_ids, followers in chained:
        for step, state_id, following in zip(chain, chain_ids, followers):
            source = every[state_id]
            chart.tasks[state_id] = (Task(state_id, step.kind, sequence=sequence, step=step),)
            chart.gaze_of[state_id] = step.gaze
            chart.on("converged", source, following, cond="is_own")
            for trigger in ("failed", "timed_out"):
                chart.on(trigger, source, failures[f"{step.kind}_failed"], cond="is_own", on="say_failure")
            if step.sensed:
                needs = _signal_guard(f"needs_{'_'.join(step.sensed)}",
                                      lambda signal, roles=step.sensed: isinstance(signal, ObjectUnsure) and signal.role in roles)
                chart.on("object_unsure", source, unsure, cond=needs, on="say_unsure")
    for trigger in ("failed", "timed_out"):
        chart.on(trigger, state, failures["sequence_failed"], cond="is_own", on="say_failure")
    for stop in (Posture.STOP.value, Posture.RIGHT.value):  # while moving, the right hand means "stop"
        chart.on(stop, holder, stopped, on="say_stopped")
    chart.on(Posture.LEFT.value, stopped, history)
    chart.on("object_sure", unsure, history, cond="all_sure", on="say_sure")
    for role, states in regrasp_states.items():
        settle_id = f"{name}_regrasp_{role}_settle"
        chart.tasks[settle_id] = (Task(settle_id, "await_rest", target=role),)
        chart.gaze_of[settle_id] = role
        chart.on("converged", settle[role], next(iter(states.values())), cond="is_own")
        for trigger in ("failed", "timed_out"):
            chart.on(trigger, settle[role], failures["sequence_failed"], cond="is_own", on="say_failure")
        dropped = _signal_guard(f"dropped_{role}", lambda signal, role=role: isinstance(signal, ObjectDropped)
                                and signal.role == role)
        for source in (holder, stopped, unsure):
            chart.on("object_dropped", source, settle[role], cond=dropped, on="say_dropped")
    return state


def _gaze_region(chart: _Declaration) -> State:
    """Gaze beside the movement: one state per target, each reached when the movement wants it."""
    gaze = {target: State(initial=target == "tutor") for target in GAZE_TARGETS}
    for target, state in gaze.items():
        chart.tasks[f"gaze_{target}"] = (Task(f"gaze_{target}", "look_at", target=target),)
        wants = _guard(f"gaze_wants_{target}", lambda machine, target=target: machine.wanted_gaze() == target)
        for other, other_state in gaze.items():
            if other != target:
                other_state.to(state, cond=wants)
        chart.on("failed", state, cond="is_own", on="say_gaze_failed")
    return _compound("gaze", {f"gaze_{target}": state for target, state in gaze.items()})


def session_chart_class(memory: ProceduralMemory) -> type[SessionChart]:
    """The chart class for the sequences of `memory` (Sect. 5.1): declared, not yet running."""
    chart = _Declaration()
    watching, segmenting = State(initial=True), State()
    observing = _compound("observing", {"watching": watching, "segmenting": segmenting}, initial=True)
    chart.tasks["observing"] = (Task("observing", "attention"), Task("observing", "segmentation"))
    confirm, learn, request_demonstration, await_instruction = State(), State(), State(), State()
    for state_id in ("confirm", "request_demonstration"):
        chart.tasks[state_id] = (Task(state_id, "look_at", target="tutor"),)
    for state_id in ("watching", "await_instruction"):  # where an instruction may come
        chart.tasks[state_id] = (Task(state_id, "watch"),)
    failures = {**{f"{kind}_failed": State() for kind in (*STEP_FIELDS, "sequence")}, "linked_object_lost": State()}
    failure = _compound("failure", failures)
    sequences = {name: _sequence_state(sequence, chart, failures) for name, sequence in memory.sequences.items()}
    movement = _compound("movement", sequences)
    reproduce = _compound("reproduce", {"movement": movement, "gaze": _gaze_region(chart)}, parallel=True)

    # observing -> confirm -> learn -> (request_demonstration -> observing | await_instruction)
    chart.on("segment_started", watching, segmenting)
    chart.on("segment_ended", segmenting, confirm, cond="is_demonstration", on="ask_to_confirm")
    chart.on("segment_ended", segmenting, watching, on="say_not_a_demonstration")
    chart.on(Posture.LEFT.value, confirm, learn, on="remember")
    chart.on(Posture.RIGHT.value, confirm, observing, on="ignore")
    learn.to(request_demonstration, cond="needs_more_demonstrations")
    learn.to(await_instruction)
    chart.on("converged", request_demonstration, observing, cond="is_own")
    chart.on("timed_out", request_demonstration, observing, cond="is_own")
    chart.on("segment_started", await_instruction, segmenting)

    # instructions: each sequence's posture, where the robot takes instructions
    for name, sequence in memory.sequences.items():
        chart.on(sequence.instruction, watching, sequences[name], cond="has_skill")
        chart.on(sequence.instruction, watching, on="say_nothing_learned")
        chart.on(sequence.instruction, await_instruction, sequences[name], cond="has_skill")
        chart.on(sequence.instruction, await_instruction, observing, on="say_nothing_learned")
        chart.on(sequence.instruction, failure, sequences[name], cond="has_skill")
        done = _action(f"say_done_{name}", lambda machine, name=name: machine.say_done(name))
        chart.on(f"done_state_{name}", reproduce, observing, on=done)
    chart.on(Posture.RIGHT.value, failure, observing)
    chart.on("object_lost", reproduce, failures["linked_object_lost"], cond="lost_linked_object", on="say_failure")

    states = {
        "observing": observing,
        "confirm": confirm,
        "learn": learn,
        "request_demonstration": request_demonstration,
        "await_instruction": await_instruction,
        "reproduce": reproduce,
        "failure": failure,
    }
    clashes = sorted({state.id for state in _walk(states.values())} & set(chart.by_event))
    if clashes:
        raise ValueError(f"state ids must differ from event names; both: {', '.join(clashes)} (rename the sequence or step)")
    attrs: dict[str, Any] = {
        **states,
        **chart.by_event,
        "tasks": types.MappingProxyType(chart.tasks),
        "gaze_of": types.MappingProxyType(chart.gaze_of),
    }
    return types.new_class("SessionChart", (SessionChart,), exec_body=lambda namespace: namespace.update(attrs))


def session_chart(memory: ProceduralMemory, host: ChartHost) -> SessionChart:
    """A running chart for the sequences of `memory`, acting through `host`."""
    return session_chart_class(memory)(host)


# -- printing and recording -------------------------------------------------------------


def _walk(states: Iterable[State]) -> Iterator[State]:
    """`states` and their descendants, parents first, in document order."""
    for state in states:
        yield state
        yield from _walk(state.states)


def _callback_names(specs: Iterable[Any]) -> list[str]:
    names = []
    for spec in specs:
        if spec.is_convention:
            continue
        name = spec.func if isinstance(spec.func, str) else getattr(spec.func, "__name__", repr(spec.func))
        names.append(name if getattr(spec, "expected_value", True) is not False else f"not {name}")
    return names


def _describe_task(task: Task) -> str:
    step = task.step
    if task.target is not None:
        return f"{task.primitive} {task.target}"
    if step is None:
        return task.primitive if task.sequence is None else f"{task.primitive} {task.sequence.name}"
    if step.slot is not None:
        slot = step.slot
        held = ", ".join(f"{role}={side}" for role, side in slot.attached.items())
        extra = f", constraints {', '.join(slot.constraints)}" if slot.constraints else ""
        return f"learned skill slot relating {slot.relates[0]} and {slot.relates[1]} (held: {held}{extra})"
    params = [f"{side}={what}" for side, what in step.hands.items()]
    params += [f"{role} by {height:g} m" for role, height in step.heights.items()]
    params += [*step.objects, *step.sides]
    return f"{step.kind} {' '.join(params)}"


def _describe_transition(transition: Any) -> str:
    events = str(transition.events) or "(eventless)"
    guards = _callback_names(transition.cond)
    actions = _callback_names(transition.on)
    target = "(internal)" if transition.internal else transition.target.id
    guard = f" [{' and '.join(guards)}]" if guards else ""
    text = f"{events}{guard} -> {target}"
    return f"{text} / {', '.join(actions)}" if actions else text


def describe_chart(chart: SessionChart | type[SessionChart]) -> str:
    """The chart's states (with their tasks) and transitions as indented text."""
    lines = [type(chart).__name__ if isinstance(chart, SessionChart) else chart.__name__]

    def add(state: State, depth: int) -> None:
        kinds = [word for word, flag in (("parallel", state.parallel), ("initial", state.initial and not
                 (state.parent is not None and state.parent.parallel)), ("final", state.final)) if flag]
        tasks = [_describe_task(task) for task in chart.tasks.get(state.id, ())]
        head = "  " * depth + state.id + (f" ({', '.join(kinds)})" if kinds else "")
        lines.append(head + (f"  runs: {'; '.join(tasks)}" if tasks else ""))
        for history in state.history:
            lines.append(f"{'  ' * (depth + 1)}{history.id} (history, {history.type.value})")
        for transition in state.transitions:
            if not transition.initial:
                lines.append(f"{'  ' * (depth + 1)}{_describe_transition(transition)}")
        for child in state.states:
            add(child, depth + 1)

    for state in chart.states:
        add(state, 1)
    return "\n".join(lines)


def chart_document(chart: SessionChart | type[SessionChart]) -> dict[str, Any]:
    """The chart's shape as JSON, for drawing it: its states nested as declared and its transitions.

    Returns {"name", "states": [STATE], "transitions": [TRANSITION]}, where
    STATE = {"id", "kind": "atomic" | "compound" | "parallel" | "final", "initial": bool,
    "history": [history state ids], "children": [STATE]} in document order (the children of a
    parallel state are its regions) and TRANSITION = {"source", "target", "events": [names],
    "guards": [names], "internal": bool}; eventless transitions have no events, the initial
    ones are left out.
    """
    machine = chart if isinstance(chart, type) else type(chart)

    def state_document(state: State) -> dict[str, Any]:
        kind = "parallel" if state.parallel else "final" if state.final else "compound" if state.states else "atomic"
        initial = bool(state.initial and not (state.parent is not None and state.parent.parallel))
        return {"id": state.id, "kind": kind, "initial": initial, "history": [h.id for h in state.history],
                "children": [state_document(child) for child in state.states]}

    transitions = [
        {"source": transition.source.id, "target": transition.target.id,
         "events": [str(event) for event in transition.events], "guards": _callback_names(transition.cond),
         "internal": bool(transition.internal)}
        for state in _walk(machine.states) for transition in state.transitions if not transition.initial
    ]
    return {"name": machine.__name__, "states": [state_document(state) for state in machine.states],
            "transitions": transitions}


def active_configuration(chart: SessionChart) -> list[str]:
    """Ids of the active states, each parent before its children (root to leaf), in document order."""
    active = set(chart.configuration)
    return [state.id for state in _walk(chart.states) if state in active]


class ConfigurationRecorder:
    """Records the chart's configuration on every change, and every transition taken, with the time.

    `entries`: `{"t": seconds, "active": [ids root to leaf]}` per configuration;
    `transitions`: `{"t": seconds, "event": name or None (eventless), "source": id,
    "target": id}` per transition taken, in order. It listens to the chart, so transient
    configurations within one event (such as `learn`, left at once by an eventless
    transition) are recorded too. clock: the session time [s]; on_change, if given, is
    called with each new configuration.
    """

    def __init__(
        self, chart: SessionChart, clock: Callable[[], float], on_change: Callable[[list[str]], None] | None = None
    ) -> None:
        self.entries: list[dict[str, Any]] = []
        self.transitions: list[dict[str, Any]] = []
        self._chart, self._clock, self._on_change = chart, clock, on_change
        self._record(float(clock()))
        chart.add_listener(self)

    def after_transition(self, event: Any, source: State, target: State) -> None:
        now = float(self._clock())
        name = None if event is None else str(event)
        self.transitions.append({"t": now, "event": name, "source": source.id, "target": target.id})
        self._record(now)

    def _record(self, now: float) -> None:
        active = active_configuration(self._chart)
        if not self.entries or self.entries[-1]["active"] != active:
            self.entries.append({"t": now, "active": active})
            if self._on_change is not None:
                self._on_change(active)
