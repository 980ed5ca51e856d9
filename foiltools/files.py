"""Atomic result files: write to a temporary file beside the target, then rename.

An interrupted run therefore leaves either the previous file or the complete new one, never half a
file.
"""

from __future__ import annotations

import dataclasses
import datetime
import enum
import fcntl
import json
import os
import sys
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from foiltools.errors import InputError

__all__ = [
    "LOCK_FILE",
    "atomic_path",
    "check_writable_file",
    "claimed_directory",
    "ensure_writable_directory",
    "remove_partial_files",
    "to_jsonable",
    "write_json_atomically",
    "write_text_atomically",
]

#: The lock file of an output directory in use (`claimed_directory`).
LOCK_FILE = ".foilfsi.lock"
# What `atomic_path` and `ensure_writable_directory` name their temporary files.
_PARTIAL_PATTERNS = (".*.part*", ".write-test-*")


def ensure_writable_directory(path: str | Path, field: str = "--out") -> Path:
    """Create ``path`` if needed and check that files can be written in it.

    Raises
    ------
    InputError
        When the directory cannot be created or written.
    """
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise InputError(field, f"cannot write to directory {str(folder)!r}: a file of that name is in the way")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(dir=folder, prefix=".write-test-")
        os.close(handle)
        Path(name).unlink(missing_ok=True)  # missing_ok: a run claiming the folder may clear it first
    except OSError as error:
        raise InputError(field, f"cannot write to directory {str(folder)!r} ({error.strerror or error})") from None
    return folder


def check_writable_file(path: str | Path, field: str) -> Path:
    """Check, before the work that produces it, that a result file can be written at ``path``.

    The file will be written atomically (`atomic_path`: a temporary file beside it, then a rename), so
    what must hold is that ``path`` is not a directory and that its folder exists (it is created here,
    as `atomic_path` would) and takes new files.

    Raises
    ------
    InputError
        Naming ``field`` when ``path`` is a directory or its folder cannot be created or written.
    """
    target = Path(path)
    if not target.name or target.is_dir():
        raise InputError(field, f"{str(path)!r} is a directory; expected the name of a file to write")
    ensure_writable_directory(target.parent, field)
    return target


@contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` when the block succeeds.

    The temporary file is removed when the block raises (including KeyboardInterrupt).
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".part" + target.suffix)
    os.close(handle)
    temporary = Path(name)
    # mkstemp creates the file 0600; give results the permissions an ordinary file would get (umask).
    umask = os.umask(0)
    os.umask(umask)
    temporary.chmod(0o666 & ~umask)
    try:
        yield temporary
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_text_atomically(target: str | Path, text: str) -> Path:
    """Write a text file atomically."""
    with atomic_path(target) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(target)


def _json_key(key: Any) -> str:
    return str(key.value) if isinstance(key, enum.Enum) else str(key)


def to_jsonable(value: Any) -> Any:
    """A JSON-ready copy of a value: numpy scalars and arrays as numbers and lists, enums as their values
    (as keys too), paths as strings, non-finite floats as None (JSON has no NaN), and a dataclass as its
    ``as_record()`` when it has one, else as the mapping of its fields.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "as_record"):
            return to_jsonable(value.as_record())
        return {field.name: to_jsonable(getattr(value, field.name)) for field in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {_json_key(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_json_atomically(target: str | Path, data: Any, default: Callable[[Any], Any] | None = None) -> Path:
    """Write ``data`` as indented JSON, atomically."""
    return write_text_atomically(target, json.dumps(to_jsonable(data), indent=2, default=default) + "\n")


def remove_partial_files(folder: str | Path) -> int:
    """Delete the temporary files that writers killed mid-write left in ``folder`` and below; returns how many.

    Only the names `atomic_path` and `ensure_writable_directory` give their temporary files are
    removed (``.NAME.XXXX.part.SUFFIX``, ``.write-test-XXXX``); call it only on a folder no other run is
    writing into (`claimed_directory` does).
    """
    removed = 0
    for pattern in _PARTIAL_PATTERNS:
        for path in Path(folder).rglob(pattern):
            if path.is_file():
                path.unlink(missing_ok=True)
                removed += 1
    return removed


def _holder(lock: Path) -> str:
    try:
        text = lock.read_text(encoding="utf-8").strip()
    except OSError:
        return "another foilfsi run"
    return text or "another foilfsi run"


@contextmanager
def claimed_directory(path: str | Path, field: str = "--out") -> Iterator[Path]:
    """Create ``path`` if needed and hold it for this run: one run at a time writes into a directory.

    The claim is an exclusive `fcntl.flock` on ``LOCK_FILE`` inside the directory (the operating
    system drops it when the process ends in any way, a kill included); the file is removed when the
    block ends. Once claimed, the temporary files of an earlier run that was killed are removed
    (`remove_partial_files`).

    Raises
    ------
    InputError
        When the directory cannot be written, or another run holds it (naming that run).
    """
    folder = ensure_writable_directory(path, field)
    lock = folder / LOCK_FILE
    while True:
        handle = open(lock, "a+", encoding="utf-8")  # held for the whole block
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise InputError(
                field,
                f"directory {str(folder)!r} is in use by {_holder(lock)}; wait for it to finish or choose another "
                "directory",
            ) from None
        try:
            same_file = os.fstat(handle.fileno()).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same_file = False
        if same_file:
            break
        handle.close()  # the holder removed the file between our open and our lock: take the new one
    try:
        started = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
        handle.truncate(0)
        handle.write(f"foilfsi run pid {os.getpid()} ({' '.join(sys.argv[1:3]) or 'python'}, since {started})\n")
        handle.flush()
        remove_partial_files(folder)
        yield folder
    finally:
        lock.unlink(missing_ok=True)
        handle.close()
