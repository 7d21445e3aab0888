"""The movement-primitive memory: learned skills saved to and loaded from disk.

One skill is one UTF-8 JSON file, human-readable, named `<skill name>.skill.json`:

    {
      "format": "tutelage.skill",          # identifies the file; anything else is refused
      "version": 1,                        # of this layout; other versions are refused
      "name": "stacking",
      "task_space": "L1.bottom@L2.top",    # the relation the skill is expressed in
      "roles": {"L1": "point", "L2": "frame"},  # linked objects, never identities: L1's
                                           # bottom, expressed in the frame at L2's top
      "time_steps": 100,                   # T of the common time base
      "duration_s": 2.1,                   # the time base spans 0..duration_s seconds
      "demonstrations": ["stacking-1", ...],          # labels of what it learned from
      "pool_scores": {"L1.bottom@L2.top": 15.6, ...}, # eq. (8) of every space, best first
      "position": MODEL,
      "orientation": MODEL or null         # optional angle space ("L1.angle@L2")
    }

    MODEL = {"task_space": ..., "weights": [K], "means": [K][D], "covariances": [K][D][D],
             "responsibility_sums": [K]}  # axis 0 of the mixture is time in seconds

Floats are written with Python's shortest round-trip repr, so a loaded skill equals
the saved one exactly. A save writes a temporary file in the target directory,
flushes and fsyncs it, then renames it over the target (os.replace, atomic on POSIX):
a crash or error mid-save leaves any existing skill file untouched. Loading a file
that is not valid JSON, not a tutelage skill, of another version, or inconsistent
raises `SkillFileError` naming the file and the problem.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np

from tutelage.files import write_atomic
from tutelage.learning.gmm import GaussianMixture
from tutelage.learning.skill import LearnedSkill, SpaceModel
from tutelage.learning.task_space_pool import TaskSpace

FORMAT = "tutelage.skill"
VERSION = 1
SUFFIX = ".skill.json"
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


class SkillFileError(ValueError):
    """A skill file that cannot be read as a skill; the message names the file."""


def _model_document(model: SpaceModel) -> dict:
    return {
        "task_space": model.task_space,
        "weights": model.gmm.weights.tolist(),
        "means": model.gmm.means.tolist(),
        "covariances": model.gmm.covariances.tolist(),
        "responsibility_sums": model.responsibility_sums.tolist(),
    }


def skill_document(skill: LearnedSkill) -> dict:
    """The JSON-ready dictionary of a skill, in the layout of this module's docstring."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": skill.name,
        "task_space": skill.task_space,
        "roles": skill.roles,
        "time_steps": skill.time_steps,
        "duration_s": skill.duration,
        "demonstrations": list(skill.demonstrations),
        "pool_scores": dict(skill.pool_scores),
        "position": _model_document(skill.position),
        "orientation": None if skill.orientation is None else _model_document(skill.orientation),
    }


def _field(document: dict, key: str, kind: type | tuple[type, ...], where: str) -> object:
    if key not in document:
        raise ValueError(f"{where} lacks the field {key!r}")
    value = document[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise ValueError(f"{where}.{key} must be {names}, got {type(value).__name__}")
    return value


def _numbers(document: dict, key: str, where: str) -> list:
    """The array `key` of a model (nested lists); ValueError if it holds an integer too large for a float."""
    value = _field(document, key, list, where)
    try:
        np.asarray(value, dtype=float)
    except OverflowError:
        raise ValueError(f"{where}.{key} holds a number too large for a float") from None
    except (TypeError, ValueError):
        pass  # not numbers, or ragged: the mixture's check says how
    return value


def _model(document: object, where: str) -> SpaceModel:
    if not isinstance(document, dict):
        raise ValueError(f"{where} must be an object, got {type(document).__name__}")
    weights, means, covariances = (_numbers(document, key, where) for key in ("weights", "means", "covariances"))
    task_space = _field(document, "task_space", str, where)
    sums = _numbers(document, "responsibility_sums", where)
    try:
        return SpaceModel(task_space, GaussianMixture(weights, means, covariances), sums)
    except ValueError as error:  # the mixture's or the model's check, naming the array but not the model
        raise ValueError(f"{where}: {error}") from None


def _duration(document: dict) -> float:
    """The time base's length [s]: a finite number > 0."""
    duration = _field(document, "duration_s", (int, float), "skill")
    if not (_finite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive number of seconds (skill.duration_s), got {duration!r}")
    return duration


def _finite(number: int | float) -> bool:
    """Not NaN nor infinite, nor an integer too large for a float."""
    try:
        return math.isfinite(number)
    except OverflowError:
        return False


def _scores(document: dict) -> dict:
    """The pool scores: task space name -> a number (LearnedSkill checks that they are finite)."""
    scores = _field(document, "pool_scores", dict, "skill")
    for name, score in scores.items():
        try:
            TaskSpace.parse(name)
        except ValueError as error:
            raise ValueError(f"skill.pool_scores: {error}") from None
        if not isinstance(score, (int, float)) or isinstance(score, bool) or not _finite(score):
            raise ValueError(f"skill.pool_scores[{name!r}] must be a finite number, got {score!r}")
    return scores


def skill_from_document(document: object) -> LearnedSkill:
    """The skill described by a parsed skill file; ValueError says what is wrong."""
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        found = document.get("format") if isinstance(document, dict) else type(document).__name__
        raise ValueError(f"not a tutelage skill: expected format {FORMAT!r}, found {found!r}")
    if document.get("version") != VERSION:
        raise ValueError(f"unsupported version {document.get('version')!r}; this reader knows version {VERSION}")
    orientation = document.get("orientation")
    skill = LearnedSkill(
        name=_field(document, "name", str, "skill"),
        position=_model(document.get("position"), "position"),
        time_steps=_field(document, "time_steps", int, "skill"),
        duration=_duration(document),
        demonstrations=tuple(_field(document, "demonstrations", list, "skill")),
        pool_scores=_scores(document),
        orientation=None if orientation is None else _model(orientation, "orientation"),
    )
    for key, expected in (("task_space", skill.task_space), ("roles", skill.roles)):
        if document.get(key) != expected:
            raise ValueError(f"{key} {document.get(key)!r} disagrees with the position model ({expected!r})")
    return skill


def save_skill(skill: LearnedSkill, path: str | os.PathLike) -> Path:
    """Write `skill` to `path` atomically (temporary file, fsync, rename); returns the path."""
    text = json.dumps(skill_document(skill), indent=1, allow_nan=False) + "\n"
    return write_atomic(path, lambda stream: stream.write(text.encode("utf-8")))


def load_skill(path: str | os.PathLike) -> LearnedSkill:
    """Read the skill saved at `path`; SkillFileError names the file on any problem."""
    path = Path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
        return skill_from_document(document)
    except OSError as error:
        raise SkillFileError(f"cannot read skill file {path}: {error.strerror or error}") from error
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SkillFileError(f"skill file {path} is not valid UTF-8 JSON: {error}") from error
    except ValueError as error:
        raise SkillFileError(f"skill file {path} is invalid: {error}") from error


class SkillMemory:
    """A directory of skills, one file per skill name."""

    def __init__(self, directory: str | os.PathLike) -> None:
        self.directory = Path(directory)

    def path(self, name: str) -> Path:
        """The file of the skill called `name` (letters, digits, '_', '.', '-')."""
        if not _NAME.match(name):
            raise ValueError(f"skill name must match {_NAME.pattern} to be a file name, got {name!r}")
        return self.directory / f"{name}{SUFFIX}"

    def store(self, skill: LearnedSkill) -> Path:
        """Save `skill` under its name, replacing an older skill of that name atomically."""
        self.directory.mkdir(parents=True, exist_ok=True)
        return save_skill(skill, self.path(skill.name))

    def recall(self, name: str) -> LearnedSkill:
        """Load the skill called `name`."""
        return load_skill(self.path(name))

    def names(self) -> list[str]:
        """Names of the stored skills, sorted."""
        if not self.directory.is_dir():
            return []
        return sorted(p.name[: -len(SUFFIX)] for p in self.directory.glob(f"*{SUFFIX}") if p.is_file())
