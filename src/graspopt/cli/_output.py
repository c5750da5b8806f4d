"""Plain-text output shared by the commands."""

from __future__ import annotations

from collections.abc import Sequence


def print_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    """A plain left-aligned text table on standard output."""
    widths = [max(len(str(r[k])) for r in [header, *rows]) for k in range(len(header))]
    for row in [header, tuple("-" * w for w in widths), *rows]:
        print("  ".join(str(c).ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())


PROGRESS_FROM = 40
"""A progress bar is drawn by default when there are at least this many items to work through
and stderr is a terminal."""


def progress_wanted(flag: bool | None, items: int) -> bool:
    """``--progress``/``--no-progress`` if given, else on for long runs on a terminal."""
    if flag is not None:
        return bool(flag)
    import sys

    return items >= PROGRESS_FROM and sys.stderr.isatty()
