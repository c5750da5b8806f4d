"""File paths of the tables and figures graspopt reads and writes, checked before any work.

:func:`check_writable` makes sure an output can be written at all (its folder exists, it is not a
folder, the operating system lets it be created or opened for writing) so that a bad ``--out``
fails while the command line is read, not after the work; :func:`input_file` makes sure an input
exists, is a file and is not too large to read.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import InvalidGraspError

MAX_TABLE_BYTES = 512 * 2**20
"""Largest table file read (512 MiB)."""


def file_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as a :class:`~pathlib.Path`: text or a path object without NUL characters."""
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidGraspError(f"a file path is text or a pathlib.Path, got {type(path).__name__}")
    p = Path(path)
    if "\x00" in str(p) or not str(p).strip():
        raise InvalidGraspError(f"{str(p)!r} is not a usable file path")
    return p


def check_writable(path: str | os.PathLike[str]) -> Path:
    """``path``, after checking that a file can be written there.

    The folder must exist, the path must not be a folder, and the operating system must let the
    file be opened for writing: an existing file is opened for appending (its contents are not
    touched), a new one is created and removed again.

    Raises
    ------
    InvalidGraspError
        Naming the path and which of these fails (with the operating system's reason).
    """
    p = file_path(path)
    if not p.parent.is_dir():
        raise InvalidGraspError(f"{p}: the folder {str(p.parent)!r} does not exist")
    if p.is_dir():
        raise InvalidGraspError(f"{p}: is a folder, not a file")
    existed = os.path.lexists(p)  # (a dangling link is kept: only a file made here is removed)
    try:
        with open(p, "ab"):
            pass
        if not existed:
            p.unlink()
    except OSError as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc.strerror or exc})") from None
    return p


def input_file(path: str | os.PathLike[str], what: str = "table") -> Path:
    """``path`` if it names an existing file of at most :data:`MAX_TABLE_BYTES` bytes."""
    p = file_path(path)
    if not p.is_file():
        raise InvalidGraspError(
            f"{what} {str(p)!r} " + ("is a folder" if p.is_dir() else "does not exist")
        )
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise InvalidGraspError(f"{p}: cannot be read ({exc.strerror or exc})") from None
    if size > MAX_TABLE_BYTES:
        raise InvalidGraspError(f"{p}: {size:,} bytes, more than {MAX_TABLE_BYTES:,}")
    return p


def read_bytes(path: Path) -> bytes:
    """The bytes of ``path`` (an unreadable file is an error naming it)."""
    try:
        return path.read_bytes()
    except OSError as exc:
        raise InvalidGraspError(f"{path}: cannot be read ({exc.strerror or exc})") from None


__all__ = ["MAX_TABLE_BYTES", "check_writable", "file_path", "input_file", "read_bytes"]
