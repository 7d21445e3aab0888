"""Tutor scripts: a scene and the gestures a tutor performs in it, from a file or from Python.

The file format is TOML::

    [scene]
    builtin = "attention"        # a built-in scene (see SCENES) ...
    # or a scene of your own, with the fields of `scene_from_dict`:
    # [scene.table]
    # height = 0.72
    # [[scene.objects]]
    # kind = "cylinder"
    # name = "red"
    # ...

    [scene.contents]             # optional, with either: grains in containers
    bottle = 10                  # (for a built-in scene, in place of its own)

    [[steps]]
    do = "tap"                   # a gesture (see tutelage.scenarios.gestures.GESTURES)
    object = "red"

    [[steps]]
    do = "pick_and_place"
    object = "red"
    onto = "green"               # or: to = [0.45, 0.1]

    [[steps]]
    do = "raise_hand"
    hand = "left"                # left, right or both

Every field of a step is the same-named field of its gesture class. The whole script
is checked before anything runs; an error names the file, the step and the field.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Callable
from dataclasses import MISSING, dataclass, fields, replace
from pathlib import Path
from typing import Any

import tomllib

from tutelage.scenarios.gestures import GESTURES, Gesture, Hide, PickAndPlace, Pour, RaiseHand, Show
from tutelage.scenarios.scene import (
    SceneDescription,
    attention_scene,
    check_table,
    is_number,
    pouring_scene,
    scene_from_dict,
    stacking_scene,
)

SCENES: dict[str, Callable[[int], SceneDescription]] = {
    "stacking": stacking_scene,
    "attention": attention_scene,
    "pouring": pouring_scene,
}

SHIPPED_SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
"""The tutor scripts shipped with tutelage (package data), e.g. pour_demo.toml."""


class ScriptError(ValueError):
    """A tutor script that cannot run, with where and why."""


@dataclass
class TutorScript:
    """A scene and the gestures to perform in it, checked.

    Args:
        scene: the scene (its objects are what the gestures may name).
        steps: the gestures, in order.
        where: a name for error messages (the file, or "script").
    """

    scene: SceneDescription
    steps: list[Gesture]
    where: str = "script"

    def __post_init__(self) -> None:
        check_steps(self.scene, self.steps, self.where)


def script_path(name: str | Path) -> Path:
    """The file a script's name means: the path itself, or, for a bare file name that
    names no file here, the shipped script of that name (`SHIPPED_SCRIPTS`) if there is one.
    """
    path = Path(name)
    shipped = SHIPPED_SCRIPTS / path.name
    if not path.exists() and path.name == str(name) and shipped.is_file():
        return shipped
    return path


def load_script(path: str | Path, seed: int) -> TutorScript:
    """Read and check a tutor script file; the scene's random placements use `seed`.

    Raises:
        ScriptError: naming the file (and line, for TOML syntax), the step and the field.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScriptError(f"{path}: no such script file") from None
    except IsADirectoryError:
        raise ScriptError(f"{path}: is a folder, not a script file") from None
    except OSError as error:
        raise ScriptError(f"{path}: cannot read the script file: {error.strerror or error}") from None
    except UnicodeDecodeError:
        raise ScriptError(f"{path}: not a text file (UTF-8 TOML expected)") from None
    except tomllib.TOMLDecodeError as error:
        raise ScriptError(f"{path}: not valid TOML: {error}") from None
    return script_from_dict(data, seed, str(path))


def script_from_dict(data: dict[str, Any], seed: int, where: str) -> TutorScript:
    """Build and check a script from the tables of a script file (see the module docstring)."""
    unknown = set(data) - {"scene", "steps"}
    if unknown:
        raise ScriptError(f"{where}: unknown top-level table(s) {sorted(unknown)}; expected [scene] and [[steps]]")
    scene = _scene(data.get("scene"), seed, where)
    raw_steps = data.get("steps")
    if not isinstance(raw_steps, list) or not raw_steps:
        raise ScriptError(f"{where}: expected at least one [[steps]] entry")
    steps = [_gesture(entry, i + 1, where) for i, entry in enumerate(raw_steps)]
    return TutorScript(scene, steps, where)


def check_steps(scene: SceneDescription, steps: list[Gesture], where: str) -> None:
    """Check that a list of gestures can be performed in `scene`, in this order.

    Raises:
        ScriptError: naming the step and the field: an object the scene lacks, a hand
            that is not left/right (or both, to raise), a show of an object not hidden,
            a pick-and-place with neither or both of onto/to, a pour from or into
            something that is not a container.
    """
    hidden: set[str] = set()
    for number, step in enumerate(steps, start=1):
        at = f"{where}: step {number} ({step.kind})"
        for field_name, name in step.objects().items():
            if name not in scene.objects:
                raise ScriptError(f"{at}: field {field_name!r}: unknown object {name!r}; the scene has {sorted(scene.objects)}")
        hand = getattr(step, "hand", None)
        allowed = ("left", "right", "both") if isinstance(step, RaiseHand) else ("left", "right")
        if hand is not None and hand not in allowed:
            raise ScriptError(f"{at}: field 'hand' must be one of {list(allowed)}, got {hand!r}")
        if isinstance(step, PickAndPlace) and (step.onto is None) == (step.to is None):
            raise ScriptError(f"{at}: give exactly one of 'onto' (an object) or 'to' ([x, y] on the table)")
        if isinstance(step, PickAndPlace) and step.onto == step.object:
            raise ScriptError(f"{at}: field 'onto': an object cannot be put onto itself")
        if isinstance(step, Pour):
            if step.into == step.object:
                raise ScriptError(f"{at}: field 'into': a container cannot pour into itself")
            for field_name in ("object", "into"):
                obj = scene.object(getattr(step, field_name))
                if not obj.container:
                    raise ScriptError(f"{at}: field {field_name!r}: {obj.name!r} is a {obj.kind}, not a container")
        if isinstance(step, Hide):
            hidden.add(step.object)
        elif isinstance(step, Show):
            if step.object not in hidden:
                raise ScriptError(f"{at}: field 'object': {step.object!r} is not hidden (hide it in an earlier step)")
            hidden.discard(step.object)
        elif getattr(step, "object", None) in hidden:
            raise ScriptError(f"{at}: field 'object': {step.object!r} is hidden (show it first)")


def _scene(data: Any, seed: int, where: str) -> SceneDescription:
    if not isinstance(data, dict):
        raise ScriptError(f"{where}: expected a [scene] table")
    data = dict(data)
    contents = data.pop("contents", None)
    if "builtin" in data:
        name = data["builtin"]
        if set(data) != {"builtin"}:
            raise ScriptError(
                f"{where}: [scene] with 'builtin' takes only 'contents' besides, got {sorted(set(data) - {'builtin'})}"
            )
        if not isinstance(name, str) or name not in SCENES:
            raise ScriptError(f"{where}: [scene] field 'builtin' must be one of {sorted(SCENES)}, got {name!r}")
        scene = SCENES[name](seed)
    else:
        _check_table(data.get("table", {}), f"{where}: [scene.table]")
        try:
            scene = scene_from_dict(data, seed, f"{where} [scene]")
        except ValueError as error:
            raise ScriptError(str(error)) from None
    return scene if contents is None else _filled(scene, contents, f"{where}: [scene.contents]")


def _check_table(table: Any, at: str) -> None:
    """The table's fields, if given, have the types `Table` takes (see `scene.check_table`)."""
    try:
        check_table(table, at)
    except ValueError as error:
        raise ScriptError(str(error)) from None


def _filled(scene: SceneDescription, contents: Any, at: str) -> SceneDescription:
    """`scene` with the containers named in `contents` ({container: grains}) holding that many grains."""
    if not isinstance(contents, dict):
        raise ScriptError(f"{at} must be a table of container = number of grains, got {contents!r}")
    for name, count in contents.items():
        if name not in scene.objects:
            raise ScriptError(f"{at}: unknown object {name!r}; the scene has {sorted(scene.objects)}")
        if not scene.objects[name].container:
            raise ScriptError(f"{at}: {name!r} is a {scene.objects[name].kind}, not a container")
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise ScriptError(f"{at}: {name!r} must hold a whole number of grains >= 0, got {count!r}")
    return replace(scene, contents={**scene.contents, **contents})


def _gesture(entry: Any, number: int, where: str) -> Gesture:
    at = f"{where}: step {number}"
    if not isinstance(entry, dict):
        raise ScriptError(f"{at}: expected a table of fields")
    values = dict(entry)
    kind = values.pop("do", None)
    if not isinstance(kind, str) or kind not in GESTURES:
        raise ScriptError(f"{at}: field 'do' must be one of {sorted(GESTURES)}, got {kind!r}")
    cls = GESTURES[kind]
    at = f"{at} ({kind})"
    known = {f.name: f for f in fields(cls)}
    for name in values:
        if name not in known:
            raise ScriptError(f"{at}: unknown field {name!r}; {kind} takes {sorted(known)}")
    missing = [n for n, f in known.items() if f.default is MISSING and n not in values]
    if missing:
        raise ScriptError(f"{at}: missing field(s) {missing}")
    hints = typing.get_type_hints(cls)
    return cls(**{name: _value(value, hints[name], f"{at}: field {name!r}") for name, value in values.items()})


def _value(value: Any, hint: Any, at: str) -> Any:
    """Check and convert one field value against its type hint (str, int, float, (x, y) or optional)."""
    union = typing.get_origin(hint) in (typing.Union, types.UnionType)
    options = [h for h in typing.get_args(hint) if h is not type(None)] if union else [hint]
    expected = options[0] if len(options) == 1 else hint
    if expected is str:
        if not isinstance(value, str) or not value:
            raise ScriptError(f"{at} must be a non-empty string, got {value!r}")
        return value
    if expected in (int, float):
        if not is_number(value) or value <= 0:
            raise ScriptError(f"{at} must be a positive number, got {value!r}")
        if expected is int and not float(value).is_integer():
            raise ScriptError(f"{at} must be a whole number, got {value!r}")
        return expected(value)
    if typing.get_origin(expected) is tuple:
        if not (isinstance(value, list) and len(value) == 2 and all(is_number(c) for c in value)):
            raise ScriptError(f"{at} must be [x, y] in metres, got {value!r}")
        return (float(value[0]), float(value[1]))
    raise ScriptError(f"{at}: cannot read a value of type {expected}")
