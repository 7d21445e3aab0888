"""Files written atomically: a reader (or a crash) never sees half a file.

The content goes to a temporary file in the same directory, is flushed to disk, and
replaces the target in one rename; the directory is synced so the rename lasts too.
If writing fails, the temporary file is removed and an existing target is untouched.
Shared by run results, skill files and run records (it imports nothing of ours).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO


def write_atomic(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> Path:
    """Create or replace `path` with what `write` writes into the binary stream it is given."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(descriptor, 0o644)
        with os.fdopen(descriptor, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)
    return path


def write_json_atomic(path: str | os.PathLike, data: Any, indent: int = 2) -> Path:
    """Write `data` as UTF-8 JSON (no NaN) to `path`, atomically."""
    text = json.dumps(data, indent=indent, sort_keys=True, allow_nan=False) + "\n"
    return write_atomic(path, lambda stream: stream.write(text.encode("utf-8")))
