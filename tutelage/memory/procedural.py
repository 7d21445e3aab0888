"""Procedural memory: the named movement sequences a learned skill is slotted into (Sect. 5.1).

The sequences are data shipped with the package (`tutelage/memory/sequences/*.toml`,
documented in the file itself): pre-programmed steps (reach, grasp, lift, release,
place, return) around exactly one step of kind "skill", the slot a learned skill
fills. A step names linked objects (L1, L2), never object identities, so the same
skill serves every sequence whose slot relates the same linked objects: the tutor's
instruction decides which sequence it is put into (one-handed or bimanual stacking).

Loading checks every field and raises `SequenceFileError` naming the file and the
field (e.g. `stacking.toml: sequences.bimanual.steps[2].heights.L1`). Slotting a skill
that does not fit raises `SkillDoesNotFit` naming the skill and the sequence.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

from tutelage.learning.demonstration import LINKED_OBJECTS
from tutelage.learning.skill import LearnedSkill
from tutelage.learning.task_space_pool import TaskSpace

FORMAT = "tutelage.sequences"
VERSION = 1
SIDES = ("left", "right")
GAZE_TARGETS = (*LINKED_OBJECTS, "tutor")
#: Step kind -> the fields it takes besides name, kind and gaze (all required).
STEP_FIELDS: dict[str, tuple[str, ...]] = {
    "reach": ("hands",),
    "grasp": ("hands",),
    "lift": ("heights",),
    "skill": ("relates", "attached", "constraints", "needs_orientation", "touch"),
    "release": ("hands",),
    "place": ("objects",),
    "return": ("sides",),
}


class SequenceFileError(ValueError):
    """A sequence file that cannot be read; the message names the file and the field."""


class SkillDoesNotFit(ValueError):
    """A learned skill that does not fit the slot of the sequence it was asked for."""


@dataclass(frozen=True)
class SkillSlot:
    """Where a learned skill goes in a sequence, and what it must relate.

    relates: the two linked objects the skill's task space must relate.
    attached: linked object -> hand holding it while the skill runs (the body schema,
    Fig. 8); a related object not listed stays fixed to the world.
    constraints: extra tasks run beside the skill, e.g. "L2_upright".
    needs_orientation: the skill must carry an orientation model.
    touch: whether the two objects may touch (a stacking puts one on the other); if not
        (a pour keeps the bottle off the glass), collision avoidance keeps them apart.
    """

    relates: tuple[str, str]
    attached: Mapping[str, str]
    constraints: tuple[str, ...]
    needs_orientation: bool
    touch: bool


@dataclass(frozen=True)
class Step:
    """One step of a sequence. Only the fields of its kind (STEP_FIELDS) are set.

    hands: hand side -> linked object (reach, grasp) or what the released object then
    stands on, a linked object or "world" (release).
    heights: linked object -> how far to raise it [m] (lift).
    objects: the linked objects put back where they stood (place).
    sides: the arms brought back to rest (return).
    gaze: the linked object the robot looks at during the step, or "tutor".
    """

    name: str
    kind: str
    gaze: str
    hands: Mapping[str, str]
    heights: Mapping[str, float]
    objects: tuple[str, ...]
    sides: tuple[str, ...]
    slot: SkillSlot | None

    @property
    def sensed(self) -> tuple[str, ...]:
        """The linked objects the step needs to know where they are from the sensors.

        A reach or a grasp needs the object its hand goes to; a skill the related objects no
        hand holds (the body schema carries a held one); the other steps need none.
        """
        if self.kind in ("reach", "grasp"):
            return tuple(dict.fromkeys(self.hands.values()))
        if self.slot is not None:
            return tuple(role for role in self.slot.relates if role not in self.slot.attached)
        return ()


@dataclass(frozen=True)
class MovementSequence:
    """A named sequence of steps with one skill slot; instruction: the posture that asks for it."""

    name: str
    description: str
    instruction: str
    steps: tuple[Step, ...]
    source: Path

    @property
    def slot(self) -> SkillSlot:
        """The slot of its one step of kind "skill"."""
        return next(step.slot for step in self.steps if step.slot is not None)

    def regrasp(self, role: str) -> tuple[Step, ...]:
        """The steps that take `role` up again after it dropped: the reach, grasp and lift before
        the skill, for `role`'s hand and height only, named "regrasp_<role>_<step name>"."""
        steps = []
        for step in self.steps[: next(i for i, s in enumerate(self.steps) if s.slot is not None)]:
            hands = {side: r for side, r in step.hands.items() if r == role}
            heights = {r: h for r, h in step.heights.items() if r == role}
            if step.kind in ("reach", "grasp") and hands or step.kind == "lift" and heights:
                steps.append(replace(step, name=f"regrasp_{role}_{step.name}", hands=hands, heights=heights, gaze=role))
        return tuple(steps)

    def check_fits(self, skill: LearnedSkill) -> None:
        """Raise SkillDoesNotFit unless `skill` relates the linked objects the slot asks for."""
        slot = self.slot
        space = TaskSpace.parse(skill.task_space)
        related = {space.point_object, space.frame_object}
        where = f"skill {skill.name!r} (task space {skill.task_space}) does not fit sequence {self.name!r} of {self.source}"
        if related != set(slot.relates):
            raise SkillDoesNotFit(f"{where}: its slot relates {slot.relates[0]} and {slot.relates[1]}")
        if slot.needs_orientation and skill.orientation is None:
            raise SkillDoesNotFit(f"{where}: its slot needs an orientation model and the skill has none")


@dataclass(frozen=True)
class FilledSequence:
    """A sequence with a learned skill in its slot, ready for the chart to reproduce."""

    sequence: MovementSequence
    skill: LearnedSkill


class _Fields:
    """Reads one TOML table, naming the file and the field in every error."""

    def __init__(self, source: Path, where: str, table: Any) -> None:
        self.source, self.where = source, where
        if not isinstance(table, dict):
            self.fail("", f"must be a table, got {type(table).__name__}")
        self.table: dict[str, Any] = table

    def fail(self, key: str, problem: str) -> None:
        field = f"{self.where}.{key}" if self.where and key else self.where or key
        raise SequenceFileError(f"{self.source}: {field}: {problem}")

    def only(self, allowed: tuple[str, ...]) -> None:
        extra = sorted(set(self.table) - set(allowed))
        if extra:
            self.fail(extra[0], f"unknown field; expected only {', '.join(allowed)}")

    def get(self, key: str, kind: type | tuple[type, ...], expected: str) -> Any:
        if key not in self.table:
            self.fail(key, f"missing; expected {expected}")
        value = self.table[key]
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            self.fail(key, f"expected {expected}, got {value!r}")
        return value

    def choice(self, key: str, choices: tuple[str, ...]) -> str:
        value = self.get(key, str, f"one of {', '.join(choices)}")
        if value not in choices:
            self.fail(key, f"expected one of {', '.join(choices)}, got {value!r}")
        return value

    def names(self, key: str, choices: tuple[str, ...]) -> tuple[str, ...]:
        values = self.get(key, list, f"a list of {', '.join(choices)}")
        for index, value in enumerate(values):
            if value not in choices or values.index(value) != index:
                self.fail(f"{key}[{index}]", f"expected one of {', '.join(choices)}, each once, got {value!r}")
        return tuple(values)

    def mapping(self, key: str, keys: tuple[str, ...], values: tuple[str, ...]) -> dict[str, str]:
        table = _Fields(self.source, f"{self.where}.{key}", self.get(key, dict, f"a table of {'/'.join(keys)}"))
        if not table.table:
            self.fail(key, "must not be empty")
        for name in table.table:
            if name not in keys:
                table.fail(name, f"expected a key among {', '.join(keys)}")
        return {name: table.choice(name, values) for name in table.table}


def _slot(fields: _Fields) -> SkillSlot:
    relates = fields.names("relates", LINKED_OBJECTS)
    if len(relates) != 2:
        fields.fail("relates", f"a skill relates two linked objects, got {list(relates)}")
    attached = fields.mapping("attached", relates, SIDES)
    if len(set(attached.values())) != len(attached):
        fields.fail("attached", f"one hand cannot hold two objects, got {attached}")
    constraints = fields.names("constraints", tuple(f"{role}_upright" for role in relates))
    return SkillSlot((relates[0], relates[1]), attached, constraints, fields.get("needs_orientation", bool, "true or false"),
                     fields.get("touch", bool, "true or false"))


def _step(fields: _Fields) -> Step:
    kind = fields.choice("kind", tuple(STEP_FIELDS))
    fields.only(("name", "kind", "gaze", *STEP_FIELDS[kind]))
    name = fields.get("name", str, "a step name")
    if not name.isidentifier():
        fields.fail("name", f"expected letters, digits and underscores, got {name!r}")
    hands: dict[str, str] = {}
    if "hands" in STEP_FIELDS[kind]:
        onto = (*LINKED_OBJECTS, "world") if kind == "release" else LINKED_OBJECTS
        hands = fields.mapping("hands", SIDES, onto)
    heights: dict[str, float] = {}
    if kind == "lift":
        table = _Fields(fields.source, f"{fields.where}.heights", fields.get("heights", dict, "a table of heights"))
        for role in table.table:
            if role not in LINKED_OBJECTS:
                table.fail(role, f"expected a key among {', '.join(LINKED_OBJECTS)}")
            heights[role] = float(table.get(role, (int, float), "a height in metres"))
            if not 0.0 < heights[role] < 1.0:
                table.fail(role, f"expected a height between 0 and 1 m, got {heights[role]}")
        if not heights:
            fields.fail("heights", "must not be empty")
    return Step(
        name=name,
        kind=kind,
        gaze=fields.choice("gaze", GAZE_TARGETS),
        hands=hands,
        heights=heights,
        objects=fields.names("objects", LINKED_OBJECTS) if kind == "place" else (),
        sides=fields.names("sides", SIDES) if kind == "return" else (),
        slot=_slot(fields) if kind == "skill" else None,
    )


def _sequence(source: Path, name: str, table: Any) -> MovementSequence:
    fields = _Fields(source, f"sequences.{name}", table)
    fields.only(("description", "instruction", "steps"))
    raw_steps = fields.get("steps", list, "a list of steps ([[sequences.NAME.steps]])")
    steps = tuple(_step(_Fields(source, f"{fields.where}.steps[{i}]", raw)) for i, raw in enumerate(raw_steps))
    names = [step.name for step in steps]
    for index, step in enumerate(steps):
        if names.index(step.name) != index:
            fields.fail(f"steps[{index}].name", f"{step.name!r} is used by an earlier step")
    if [step.kind for step in steps].count("skill") != 1:
        fields.fail("steps", "expected exactly one step of kind 'skill' (the slot of the learned skill)")
    return MovementSequence(
        name=name,
        description=fields.get("description", str, "a sentence"),
        instruction=fields.get("instruction", str, "the tutor's posture that asks for the sequence"),
        steps=steps,
        source=source,
    )


def load_sequences(path: str | Path) -> dict[str, MovementSequence]:
    """The sequences of one file, by name, in file order."""
    source = Path(path)
    try:
        document = tomllib.loads(source.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as error:
        raise SequenceFileError(f"{source}: cannot read: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise SequenceFileError(f"{source}: not valid TOML: {error}") from None
    fields = _Fields(source, "", document)
    fields.only(("format", "version", "sequences"))
    if fields.get("format", str, repr(FORMAT)) != FORMAT:
        fields.fail("format", f"expected {FORMAT!r}, got {document['format']!r}")
    if fields.get("version", int, str(VERSION)) != VERSION:
        fields.fail("version", f"expected {VERSION}, got {document['version']!r}")
    sequences = fields.get("sequences", dict, "a table of sequences ([sequences.NAME])")
    if not sequences:
        fields.fail("sequences", "must hold at least one sequence")
    loaded = {name: _sequence(source, name, table) for name, table in sequences.items()}
    asking: dict[str, str] = {}
    for sequence in loaded.values():
        if sequence.instruction in asking:
            fields.fail(f"sequences.{sequence.name}.instruction",
                        f"{sequence.instruction!r} asks for sequence {asking[sequence.instruction]!r} already")
        asking[sequence.instruction] = sequence.name
    return loaded


def shipped_sequence_file(task: str) -> Path:
    """The sequence file shipped with the package for `task` (e.g. "stacking")."""
    directory = Path(str(resources.files("tutelage.memory") / "sequences"))
    path = directory / f"{task}.toml"
    if not path.is_file():
        known = sorted(p.stem for p in directory.glob("*.toml"))
        raise SequenceFileError(f"{path}: no shipped sequences for task {task!r}; shipped: {', '.join(known)}")
    return path


class ProceduralMemory:
    """The named sequences of one task, and the slotting of a learned skill into one of them."""

    def __init__(self, sequences: Mapping[str, MovementSequence]) -> None:
        self.sequences = dict(sequences)

    @classmethod
    def load(cls, path: str | Path) -> ProceduralMemory:
        return cls(load_sequences(path))

    @classmethod
    def shipped(cls, task: str) -> ProceduralMemory:
        return cls.load(shipped_sequence_file(task))

    def __getitem__(self, name: str) -> MovementSequence:
        if name not in self.sequences:
            raise KeyError(f"no sequence {name!r} in procedural memory; known: {', '.join(self.sequences)}")
        return self.sequences[name]

    def fill(self, name: str, skill: LearnedSkill) -> FilledSequence:
        """Sequence `name` with `skill` in its slot; SkillDoesNotFit if it does not fit."""
        sequence = self[name]
        sequence.check_fits(skill)
        return FilledSequence(sequence, skill)
