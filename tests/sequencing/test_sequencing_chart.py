"""The session's state chart without physics: transitions, guards, history, failures, printing."""

import time
from dataclasses import replace

import pytest

from tutelage.memory.procedural import ProceduralMemory
from tutelage.sequencing.chart import (
    ConfigurationRecorder,
    Task,
    active_configuration,
    chart_document,
    describe_chart,
    session_chart,
    session_chart_class,
)
from tutelage.sequencing.events import (
    LinkedObjectsChanged,
    ObjectDropped,
    ObjectLost,
    ObjectSure,
    ObjectUnsure,
    Posture,
    PostureRecognised,
    PrimitiveConverged,
    PrimitiveFailed,
    PrimitiveTimedOut,
    SegmentEnded,
    SegmentStarted,
)

ONE_HANDED = ["one_handed_reach", "one_handed_grasp", "one_handed_lift", "one_handed_skill", "one_handed_release",
              "one_handed_return"]


class Host:
    """Records what the chart asks; the learner's answers are set by the test."""

    def __init__(self, requests: list[str | None] | None = None) -> None:
        self.running: list[Task] = []
        self.started: list[Task] = []
        self.lines: list[str] = []
        self.learned = self.discarded = 0
        self.requests = list(requests or [])
        self.unsure_roles: dict[str, str] = {}

    def start_primitive(self, task: Task) -> None:
        self.started.append(task)
        self.running.append(task)

    def stop_primitive(self, task: Task) -> None:
        self.running.remove(task)

    def learn(self) -> None:
        self.learned += 1
        self.request = self.requests.pop(0) if self.requests else None

    def discard(self) -> None:
        self.discarded += 1

    def has_skill(self) -> bool:
        return self.learned > 0

    def learning_request(self) -> str | None:
        return getattr(self, "request", None)

    def unsure(self) -> dict[str, str]:
        return dict(self.unsure_roles)

    def log(self, message: str) -> None:
        self.lines.append(message)

    def running_states(self) -> set[str]:
        return {task.state for task in self.running}


@pytest.fixture(scope="module")
def memory() -> ProceduralMemory:
    return ProceduralMemory.shipped("stacking")


@pytest.fixture
def host() -> Host:
    return Host()


@pytest.fixture
def chart(memory, host):
    return session_chart(memory, host)


def leaf(chart) -> list[str]:
    """The active atomic states in document order (the movement's before the gaze's)."""
    atomic = {state.id for state in chart.configuration if state.is_atomic}
    return [state_id for state_id in active_configuration(chart) if state_id in atomic]


def posture(chart, which: Posture, t: float = 0.0) -> None:
    chart.dispatch(PostureRecognised(t, which))


def demonstrate(chart, t: float = 0.0, linked=("L1", "L2")) -> None:
    chart.dispatch(SegmentStarted(t))
    chart.dispatch(SegmentEnded(t + 2.0, t, linked))


def converge(chart, state: str, t: float = 0.0) -> None:
    chart.dispatch(PrimitiveConverged(t, state, "primitive"))


def learned(chart) -> None:
    """One remembered demonstration; the chart then awaits an instruction."""
    demonstrate(chart)
    posture(chart, Posture.LEFT)


def test_a_posture_fires_the_event_of_its_name():
    assert PostureRecognised(0.0, "both_hands_raised").trigger == "both_hands_raised"


def test_a_failure_without_a_reason_is_refused():
    with pytest.raises(ValueError, match="grasp in one_handed_grasp needs a reason"):
        PrimitiveFailed(0.0, "one_handed_grasp", "grasp")


def test_a_segment_cannot_end_before_it_starts():
    with pytest.raises(ValueError, match="before it starts"):
        SegmentEnded(1.0, 2.0, ("L1", "L2"))


def test_the_session_starts_observing_with_attention_and_segmentation(chart, host):
    """Watching, it also watches for the tutor (kept in view once a skill exists: an instruction may come)."""
    assert active_configuration(chart) == ["observing", "watching"]
    assert [task.primitive for task in host.running] == ["attention", "segmentation", "watch"]


def test_reproduction_asked_before_learning_stays_observing_and_says_so(chart, host):
    posture(chart, Posture.LEFT)
    assert active_configuration(chart) == ["observing", "watching"]
    assert "not learned anything yet" in host.lines[-1]


def test_a_demonstration_asks_for_confirmation(chart):
    demonstrate(chart)
    assert active_configuration(chart) == ["confirm"]


def test_a_segment_without_both_linked_objects_is_not_a_demonstration(chart, host):
    demonstrate(chart, linked=("L1",))
    assert active_configuration(chart) == ["observing", "watching"]
    assert "not a demonstration" in host.lines[-1] and "L1" in host.lines[-1]


def test_a_segment_the_segmentation_found_wanting_is_not_a_demonstration_and_says_why(chart, host):
    chart.dispatch(SegmentStarted(0.0))
    chart.dispatch(SegmentEnded(2.0, 0.0, ("L1", "L2"), why="red ended 0.4 cm from where it began relative to green"))
    assert active_configuration(chart) == ["observing", "watching"]
    assert host.lines[-1] == "That was not a demonstration: red ended 0.4 cm from where it began relative to green."


def test_the_left_hand_while_confirming_remembers_and_learns(chart, host):
    learned(chart)
    assert host.learned == 1 and active_configuration(chart) == ["await_instruction"]


def test_awaiting_an_instruction_it_watches_the_tutor_and_the_table(chart, host):
    """A camera aimed at the tutor's face all the time would miss a new demonstration on the table."""
    learned(chart)
    assert [(t.primitive, t.target) for t in host.running] == [("watch", None)]


def test_the_right_hand_while_confirming_ignores_without_learning(chart, host):
    demonstrate(chart)
    posture(chart, Posture.RIGHT)
    assert (host.learned, host.discarded) == (0, 1)
    assert active_configuration(chart) == ["observing", "watching"]


def test_the_left_hand_while_awaiting_means_one_handed(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    assert leaf(chart)[0] == "one_handed_reach"


def test_both_hands_while_awaiting_mean_bimanual(chart):
    learned(chart)
    posture(chart, Posture.BOTH)
    assert leaf(chart)[0] == "bimanual_reach"


def test_a_learner_that_needs_more_asks_for_a_demonstration(memory):
    host = Host(requests=["only 1 demonstration, I need 3"])
    chart = session_chart(memory, host)
    learned(chart)
    assert active_configuration(chart) == ["request_demonstration"]
    assert "only 1 demonstration" in host.lines[-1]
    assert [(t.primitive, t.target) for t in host.running] == [("look_at", "tutor")]


def test_after_asking_it_looks_at_the_tutor_then_observes_again(memory):
    chart = session_chart(memory, Host(requests=["too few"]))
    learned(chart)
    converge(chart, "request_demonstration")
    assert active_configuration(chart) == ["observing", "watching"]


def test_with_a_skill_an_instruction_while_observing_starts_reproducing(memory):
    chart = session_chart(memory, Host(requests=["too few"]))
    learned(chart)
    converge(chart, "request_demonstration")
    posture(chart, Posture.BOTH)
    assert leaf(chart)[0] == "bimanual_reach"


def test_postures_during_a_demonstration_mean_nothing(chart):
    learned(chart)
    chart.dispatch(SegmentStarted(1.0))
    posture(chart, Posture.LEFT)
    assert active_configuration(chart) == ["observing", "segmenting"]


def test_each_step_follows_on_its_own_convergence(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    seen = []
    for state in ONE_HANDED:
        seen.append(leaf(chart)[0])
        converge(chart, state)
    assert seen == ONE_HANDED


def test_the_finished_sequence_returns_to_observing_with_its_outcome(chart, host):
    learned(chart)
    posture(chart, Posture.LEFT)
    for state in ONE_HANDED:
        converge(chart, state)
    assert active_configuration(chart) == ["observing", "watching"] and chart.outcome == "one_handed_done"
    assert host.running_states() == {"observing", "watching"}


def test_taking_the_outcome_clears_it_and_the_chart_runs_on_to_the_next(chart):
    learned(chart)
    for _ in range(2):
        posture(chart, Posture.LEFT)
        for state in ONE_HANDED:
            converge(chart, state)
        assert chart.take_outcome() == "one_handed_done" and chart.outcome is None
    assert chart.take_outcome() is None and active_configuration(chart) == ["observing", "watching"]


def test_a_convergence_of_another_state_moves_nothing(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    converge(chart, "one_handed_lift")
    converge(chart, "gaze_L1")
    assert leaf(chart)[0] == "one_handed_reach"


def test_a_step_task_carries_its_procedural_step(chart, host):
    learned(chart)
    posture(chart, Posture.LEFT)
    (reach,) = [task for task in host.running if task.state == "one_handed_reach"]
    assert (reach.primitive, dict(reach.step.hands), reach.sequence.name) == ("reach", {"left": "L1"}, "one_handed")


def test_gaze_runs_beside_the_movement_and_follows_the_step(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    for state in ONE_HANDED[:3]:
        converge(chart, state)
    assert leaf(chart) == ["one_handed_skill", "gaze_L2"]


def _stopped_at_lift(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    converge(chart, "one_handed_reach")
    converge(chart, "one_handed_grasp")
    posture(chart, Posture.STOP)


def test_the_stop_signal_preempts_the_movement_and_stops_its_primitive(chart, host):
    _stopped_at_lift(chart)
    assert leaf(chart) == ["one_handed_stopped", "gaze_tutor"]
    assert "one_handed_lift" not in host.running_states() and "one_handed_stopped" in host.running_states()


def test_the_sequence_task_survives_a_stop(chart, host):
    _stopped_at_lift(chart)
    assert "one_handed" in host.running_states()


def test_after_a_stop_the_left_hand_resumes_the_same_step(chart, host):
    _stopped_at_lift(chart)
    posture(chart, Posture.LEFT)
    assert leaf(chart) == ["one_handed_lift", "gaze_L1"]
    assert [task.state for task in host.started].count("one_handed_lift") == 2


def test_a_failure_goes_to_the_state_that_says_what_failed(chart, host):
    learned(chart)
    posture(chart, Posture.LEFT)
    converge(chart, "one_handed_reach")
    chart.dispatch(PrimitiveFailed(3.0, "one_handed_grasp", "grasp", "no contact after closing"))
    assert active_configuration(chart) == ["failure", "grasp_failed"] and chart.outcome == "grasp_failed"
    assert "no contact after closing" in host.lines[-1]


def test_after_a_failure_no_primitive_runs(chart, host):
    learned(chart)
    posture(chart, Posture.LEFT)
    chart.dispatch(PrimitiveFailed(3.0, "one_handed_reach", "reach", "unreachable"))
    assert host.running == []


def test_a_time_out_goes_to_the_failure_state_of_its_step(chart):
    learned(chart)
    posture(chart, Posture.BOTH)
    for state in ("bimanual_reach", "bimanual_grasp", "bimanual_lift", "bimanual_skill"):
        converge(chart, state)
    chart.dispatch(PrimitiveTimedOut(9.0, "bimanual_release_L1", "release", limit=5.0))
    assert leaf(chart) == ["release_failed"]


def test_a_failure_of_the_gaze_does_not_stop_the_movement(chart, host):
    learned(chart)
    posture(chart, Posture.LEFT)
    chart.dispatch(PrimitiveFailed(1.0, "gaze_L1", "look_at", "L1 out of the head's range"))
    assert leaf(chart) == ["one_handed_reach", "gaze_L1"] and "out of the head's range" in host.lines[-1]


def test_losing_a_linked_object_while_reproducing_is_a_failure(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    chart.dispatch(ObjectLost(2.0, "red_cylinder", role="L1"))
    assert leaf(chart) == ["linked_object_lost"]


def test_losing_an_unlinked_object_while_reproducing_is_no_failure(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    chart.dispatch(ObjectLost(2.0, "blue_box"))
    chart.dispatch(LinkedObjectsChanged(2.0, {"L1": "blue_box"}))
    assert leaf(chart)[0] == "one_handed_reach"


def test_after_a_failure_an_instruction_retries(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    chart.dispatch(PrimitiveFailed(3.0, "one_handed_reach", "reach", "unreachable"))
    posture(chart, Posture.BOTH)
    assert leaf(chart)[0] == "bimanual_reach"


def test_the_configuration_lists_parents_before_children(chart):
    learned(chart)
    posture(chart, Posture.BOTH)
    assert active_configuration(chart) == ["reproduce", "movement", "bimanual", "bimanual_steps", "bimanual_reach",
                                           "gaze", "gaze_L1"]


def test_the_recorder_appends_one_entry_per_change_with_the_session_time(chart):
    clock = iter([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    recorder = ConfigurationRecorder(chart, lambda: next(clock))
    chart.dispatch(SegmentStarted(1.0))
    chart.dispatch(LinkedObjectsChanged(1.5, {"L1": "a", "L2": "b"}))  # no change of configuration
    chart.dispatch(SegmentEnded(2.0, 1.0, ("L1", "L2")))
    assert recorder.entries == [
        {"t": 0.0, "active": ["observing", "watching"]},
        {"t": 1.0, "active": ["observing", "segmenting"]},
        {"t": 2.0, "active": ["confirm"]},
    ]


def test_the_recorder_keeps_the_passing_learn_state(chart):
    recorder = ConfigurationRecorder(chart, lambda: 0.0)
    learned(chart)
    assert [entry["active"] for entry in recorder.entries[-2:]] == [["learn"], ["await_instruction"]]


def test_the_description_names_states_tasks_guards_and_history(memory):
    text = describe_chart(session_chart_class(memory))
    lines = [line.strip() for line in text.splitlines()]
    for expected in (
        "confirm  runs: look_at tutor",
        "left_hand_raised -> learn / remember",
        "left_hand_raised [has_skill] -> one_handed",
        "left_hand_raised -> (internal) / say_nothing_learned",
        "one_handed_resume (history, shallow)",
        "left_hand_raised -> one_handed_resume",
        "failed [is_own] -> grasp_failed / say_failure",
        "(eventless) [needs_more_demonstrations] -> request_demonstration",
        "reproduce (parallel)",
        "bimanual_lift  runs: lift L1 by 0.16 m L2 by 0.06 m",
    ):
        assert expected in lines, expected


def test_the_description_indents_children_under_their_parent(memory):
    lines = describe_chart(session_chart_class(memory)).splitlines()
    depth = {line.strip().split()[0]: len(line) - len(line.lstrip()) for line in lines[1:] if "->" not in line}
    assert depth["reproduce"] < depth["movement"] < depth["one_handed"] < depth["one_handed_steps"] < depth[
        "one_handed_reach"]


def test_a_state_id_that_clashes_with_an_event_is_refused(memory):
    sequence = replace(memory["one_handed"], name="converged")
    with pytest.raises(ValueError, match="converged"):
        session_chart_class(ProceduralMemory({"converged": sequence}))


def test_time_per_transition(memory, capsys):
    """Prints the mean time per event of a full one-handed session (measured, not asserted).

    Events are sparse (a few per second of a 100 Hz loop); each changes the configuration here.
    """
    chart = session_chart(memory, Host())
    events = [SegmentStarted(0.0), SegmentEnded(1.0, 0.0, ("L1", "L2")), PostureRecognised(2.0, Posture.LEFT),
              PostureRecognised(3.0, Posture.LEFT)]
    events += [PrimitiveConverged(4.0, state, "p") for state in ONE_HANDED]
    rounds = 50
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(rounds):
        for event in events:
            chart.dispatch(event)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert active_configuration(chart) == ["observing", "watching"]
    count = rounds * len(events)
    with capsys.disabled():
        print(f"\nchart: {1e6 * wall / count:.0f} us wall, {1e6 * cpu / count:.0f} us cpu per event ({count} events)")


def test_the_recorder_logs_every_transition_with_its_event(chart):
    clock = iter([0.0, 1.0, 2.0])
    recorder = ConfigurationRecorder(chart, lambda: next(clock))
    chart.dispatch(SegmentStarted(1.0))
    chart.dispatch(SegmentEnded(2.0, 1.0, ("L1", "L2")))
    assert recorder.transitions == [
        {"t": 1.0, "event": "segment_started", "source": "watching", "target": "segmenting"},
        {"t": 2.0, "event": "segment_ended", "source": "segmenting", "target": "confirm"},
    ]


def test_the_charts_document_nests_its_states_and_lists_its_transitions(memory):
    document = chart_document(session_chart_class(memory))
    top = {state["id"]: state for state in document["states"]}
    assert top["observing"]["initial"] and [c["id"] for c in top["observing"]["children"]] == ["watching", "segmenting"]
    assert top["reproduce"]["kind"] == "parallel" and [c["id"] for c in top["reproduce"]["children"]] == ["movement", "gaze"]
    steps = top["reproduce"]["children"][0]["children"][0]["children"][0]
    assert steps["id"] == "one_handed_steps" and steps["history"] == ["one_handed_resume"]
    assert {"source": "confirm", "target": "learn", "events": ["left_hand_raised"], "guards": [], "internal": False} \
        in document["transitions"]
    assert {"source": "learn", "target": "request_demonstration", "events": [], "guards": ["needs_more_demonstrations"],
            "internal": False} in document["transitions"], "an eventless transition, with its guard"


def _in_skill(chart):
    learned(chart)
    posture(chart, Posture.LEFT)
    for step in ("reach", "grasp", "lift"):
        converge(chart, f"one_handed_{step}")


def test_a_dropped_object_is_taken_again_where_it_lies_then_the_skill_goes_on(chart, host):
    _in_skill(chart)
    chart.dispatch(ObjectDropped(5.0, "cyan", "left", "L1"))
    assert leaf(chart) == ["one_handed_regrasp_L1_settle", "gaze_L1"]
    assert "one_handed_skill" not in host.running_states() and "one_handed" in host.running_states()
    assert any("dropped" in line and "again where it lies" in line for line in host.lines)
    for step in ("settle", "reach", "grasp", "lift"):
        converge(chart, f"one_handed_regrasp_L1_{step}")
    assert leaf(chart) == ["one_handed_skill", "gaze_L2"]
    assert [task.state for task in host.started].count("one_handed_skill") == 2


def test_a_regrasp_that_cannot_reach_fails_saying_why(chart):
    _in_skill(chart)
    chart.dispatch(ObjectDropped(5.0, "cyan", "left", "L1"))
    converge(chart, "one_handed_regrasp_L1_settle")
    chart.dispatch(PrimitiveFailed(6.0, "one_handed_regrasp_L1_reach", "reach", reason="cyan is out of reach"))
    assert chart.outcome == "reach_failed"


def test_a_drop_of_an_object_no_slot_holds_moves_nothing(chart):
    _in_skill(chart)
    chart.dispatch(ObjectDropped(5.0, "magenta", "right", "L2"))
    assert leaf(chart) == ["one_handed_skill", "gaze_L2"]


def _unsure_in_skill(chart, host) -> None:
    """In the learned movement, L2 (magenta) becomes unsure: unseen."""
    _in_skill(chart)
    host.unsure_roles = {"L2": "unseen"}
    chart.dispatch(ObjectUnsure(5.0, "magenta", "L2", "unseen"))


def test_an_unsure_object_the_step_needs_holds_it_until_all_are_sure(chart, host):
    _unsure_in_skill(chart, host)
    assert leaf(chart) == ["one_handed_unsure", "gaze_L2"]
    assert "one_handed_skill" not in host.running_states()
    host.unsure_roles = {}
    chart.dispatch(ObjectSure(7.0, "magenta", "L2"))
    assert leaf(chart) == ["one_handed_skill", "gaze_L2"]
    assert sum("go on" in line for line in host.lines) == 1


def test_an_unsure_object_the_step_does_not_need_moves_nothing(chart):
    """Lifting needs no sensed object (the body schema carries what it lifts)."""
    learned(chart)
    posture(chart, Posture.LEFT)
    converge(chart, "one_handed_reach")
    converge(chart, "one_handed_grasp")
    chart.dispatch(ObjectUnsure(5.0, "magenta", "L2", "unseen"))
    assert leaf(chart) == ["one_handed_lift", "gaze_L1"]


def test_a_drop_while_holding_for_an_unsure_object_goes_to_the_regrasp(chart, host):
    _unsure_in_skill(chart, host)
    chart.dispatch(ObjectDropped(5.5, "cyan", "left", "L1"))
    assert leaf(chart) == ["one_handed_regrasp_L1_settle", "gaze_L1"]
