"""Files written atomically: a reader (or a crash) never sees half a file.

The content goes to a temporary file in the same directory, is flushed to disk, and
replaces the target in one rename; the directory is synced so the rename lasts too.
If writing fails, the temporary file is removed and an existing target is untouched.
Shared by run results, skill files and run records (it imports nothing of ours).

A writer killed outright (SIGKILL, power loss) cannot remove its temporary file, so
it stays, named `.NAME.PID.XXXXXXXX.tmp` (NAME the target's name, PID the writer's
process id, for whoever reads the folder). The next write to the same target removes
such leftovers. A writer holds an exclusive `flock` on its temporary file from creating
it until it has renamed it, and the kernel drops that lock when the writer dies, however
it dies: a leftover whose lock can be taken has no writer, and one whose lock is held is
left alone, whoever holds it (another thread, another process, another pid namespace;
a reused pid does not matter either). Other files, temporaries of other targets, and
temporaries of the older form `.NAME.XXXXXXXX.tmp` (no pid, no lock) are never touched.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO


def write_atomic(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> Path:
    """Create or replace `path` with what `write` writes into the binary stream it is given.

    Leftover temporaries of `path` from writers that died mid-write are removed first
    (see the module doc); those of live writers are kept.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    descriptor, temporary = _locked_temporary(path)
    try:
        os.fchmod(descriptor, 0o644)
        with os.fdopen(descriptor, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
            os.replace(temporary, path)  # before closing: the lock lasts until the name is gone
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


def temporary_pattern(path: str | os.PathLike) -> re.Pattern[str]:
    """The names `write_atomic` gives the temporary files of `path`; group "pid" is the writer's process id."""
    name = re.escape(Path(path).name)
    return re.compile(rf"^\.{name}\.(?P<pid>[0-9]+)\.[a-z0-9_]{{8}}\.tmp$")


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Remove the temporary files of `path` that no live writer holds (see the module doc); returns them.

    One that cannot be opened, locked or removed (another user's, say) is skipped.
    """
    path = Path(path)
    pattern = temporary_pattern(path)
    try:
        names = [entry.name for entry in os.scandir(path.parent)
                 if pattern.match(entry.name) and entry.is_file(follow_symlinks=False)]
    except OSError:
        return []
    removed = []
    for name in names:
        candidate = path.parent / name
        try:
            descriptor = os.open(candidate, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:  # gone already (renamed by its writer, removed by another cleaner), or not ours to read
            continue
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
            opened, current = os.fstat(descriptor), os.stat(candidate, follow_symlinks=False)
            if (opened.st_dev, opened.st_ino) == (current.st_dev, current.st_ino):
                os.unlink(candidate)
                removed.append(candidate)
        except OSError:  # held by a live writer (BlockingIOError), or renamed meanwhile, or not ours to remove
            pass
        finally:
            os.close(descriptor)
    return removed


def _locked_temporary(path: Path) -> tuple[int, str]:
    """A new temporary file for `path`, locked: (descriptor, its path).

    A cleaner may take the lock in the instant between the file's creation and ours, and
    remove it as a dead writer's; then the file has no name left, and we make another.
    """
    while True:
        descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
        try:
            try:
                fcntl.flock(descriptor, fcntl.LOCK_EX)
            except OSError:  # a file system without locks: no cleaner can lock, so none removes it
                return descriptor, temporary
            if os.fstat(descriptor).st_nlink > 0:
                return descriptor, temporary
        except BaseException:
            os.close(descriptor)
            Path(temporary).unlink(missing_ok=True)
            raise
        os.close(descriptor)
