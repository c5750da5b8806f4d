"""Plain-text output shared by the commands, safe on any standard output.

Whatever a command prints goes through :class:`GuardedStream` (installed by
:func:`graspopt.cli.main`): a character the stream's encoding cannot hold (an accent under
``PYTHONIOENCODING=ascii``, a lone surrogate from a file's id) is written backslash-escaped
instead of failing, and a failure of the stream itself (a full disk, ``> /dev/full``) becomes a
:class:`StandardOutputError` that ``main`` reports in one line. Ids and other cells of a printed
table have their control characters escaped (:func:`one_line`), so a newline in an id cannot
break the table.
"""

from __future__ import annotations

import codecs
import sys
from collections.abc import Sequence
from typing import Any, TextIO


class StandardOutputError(Exception):
    """Standard output could not be written (the operating system's error is the cause)."""


class GuardedStream:
    """A text stream that escapes what its encoding cannot hold and names its own failures.

    A :class:`BrokenPipeError` passes through unchanged (the reader went away: ``main`` stays
    silent); any other :class:`OSError` of the stream becomes a :class:`StandardOutputError`.
    Everything else is the wrapped stream's.
    """

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        encoding = getattr(stream, "encoding", None) or "utf-8"
        try:
            self._encoding = codecs.lookup(encoding).name
        except LookupError:
            self._encoding = "utf-8"

    def write(self, text: str) -> int:
        """Write ``text``, backslash-escaping what the stream's encoding cannot hold."""
        safe = text.encode(self._encoding, "backslashreplace").decode(self._encoding, "replace")
        try:
            return self._stream.write(safe)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StandardOutputError(exc.strerror or str(exc)) from exc

    def flush(self) -> None:
        """Flush the wrapped stream."""
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StandardOutputError(exc.strerror or str(exc)) from exc

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def one_line(message: str) -> str:
    r"""``message`` on one line: line breaks and other control characters are escaped.

    Examples
    --------
    >>> one_line("a\nb\tc")
    'a\\nb\\tc'
    """
    return "".join(c if c.isprintable() or c == " " else repr(c)[1:-1] for c in str(message))


def printable(text: str) -> str:
    r"""``text`` as standard output shows it: on one line, escaped where its encoding cannot hold it.

    Examples
    --------
    >>> printable("café") in ("café", "caf\xe9")
    True
    """
    encoding = getattr(sys.stdout, "encoding", None) or "utf-8"
    try:
        return one_line(text).encode(encoding, "backslashreplace").decode(encoding)
    except LookupError:
        return one_line(text)


def print_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    """A plain left-aligned text table on standard output (cells as :func:`printable` shows them)."""
    lines = [[printable(c) for c in row] for row in [header, *rows]]
    widths = [max(len(r[k]) for r in lines) for k in range(len(header))]
    for row in [lines[0], ["-" * w for w in widths], *lines[1:]]:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())


def print_json(data: Any, indent: int = 1) -> None:
    """``data`` as standard JSON on standard output (NaN and infinities as ``null``)."""
    from ..io import json_text

    print(json_text(data, "the output", indent=indent))


PROGRESS_FROM = 40
"""A progress bar is drawn by default when there are at least this many items to work through
and stderr is a terminal."""


def progress_wanted(flag: bool | None, items: int) -> bool:
    """``--progress``/``--no-progress`` if given, else on for long runs on a terminal."""
    if flag is not None:
        return bool(flag)
    return items >= PROGRESS_FROM and sys.stderr.isatty()
