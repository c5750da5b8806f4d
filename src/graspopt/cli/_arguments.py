"""Argument types of the ``graspopt`` commands.

Every value is checked while the command line is parsed, before any work starts, and a bad one is
a usage error (exit status 2, one line).

Each function takes the text of one argument and returns its value, or raises
:class:`argparse.ArgumentTypeError` with the reason (argparse prints it and exits with 2).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

from ..errors import GraspOptError
from ..io import check_output_path
from ..parallel import check_scheduler_address
from ..plot._figure_files import check_figure_path
from ..research.study import check_export_path

T = TypeVar("T")


def _checked(check: Callable[[str], T]) -> Callable[[str], T]:
    """An argparse type from a check that raises a graspopt error."""

    def parse(text: str) -> T:
        try:
            return check(text)
        except GraspOptError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = check.__name__
    return parse


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def nonnegative_number(text: str) -> float:
    """A finite number >= 0 (a tolerance)."""
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value:g}")
    return value


def positive_number(text: str) -> float:
    """A finite number > 0 (a length, a relative gap)."""
    value = _number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {value:g}")
    return value


def positive_numbers(text: str) -> list[float]:
    """Comma-separated finite numbers > 0 (``1e-9,1e-6``)."""
    values = [positive_number(t.strip()) for t in text.split(",") if t.strip()]
    if not values:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
    return values


def whole_number_at_least(text: str, minimum: int, *, below: int | None = None) -> int:
    """A whole number ``>= minimum`` (and ``< below`` when given), or a usage error saying so."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < minimum or (below is not None and value >= below):
        bound = f">= {minimum}" if below is None else f"in [{minimum}, {below})"
        raise argparse.ArgumentTypeError(f"must be {bound}, got {value}")
    return value


def positive_integer(text: str) -> int:
    """A whole number >= 1 (a count)."""
    return whole_number_at_least(text, 1)


def nonnegative_integer(text: str) -> int:
    """A whole number >= 0 (a size where 0 means none)."""
    return whole_number_at_least(text, 0)


def seed_value(text: str) -> int:
    """A random seed: a whole number in [0, 2**63)."""
    return whole_number_at_least(text, 0, below=2**63)


def worker_count(text: str) -> int:
    """A number of worker processes: >= 1, or -1 for all CPUs."""
    if text.strip() == "-1":
        return -1
    return positive_integer(text)


def _table(text: str) -> str:
    check_output_path(text)
    return text


def _study_table(text: str) -> str:
    check_export_path(text)
    check_output_path(text)
    return text


def _mesh_table(text: str) -> str:
    if check_output_path(text) not in ("csv", "parquet"):
        raise argparse.ArgumentTypeError(f"{text}: a mesh grasp table is .parquet or .csv")
    return text


def _figure(text: str) -> str:
    check_figure_path(text)
    return text


output_table = _checked(_table)
"""An output table (.csv, .json, .parquet) in an existing folder."""

mesh_table = _checked(_mesh_table)
"""An output mesh grasp table (.parquet, .csv) in an existing folder."""

study_table = _checked(_study_table)
"""An output study table (.csv, .parquet) in an existing folder."""

figure_path = _checked(_figure)
"""An output figure with a suffix matplotlib saves, in an existing folder."""

scheduler_address = _checked(check_scheduler_address)
"""A Dask scheduler address (``tcp://HOST:8786``), checked without contacting it."""


def optional_figure_path(text: str) -> str:
    """A figure path as :data:`figure_path`, or ``""`` for none."""
    return text if text == "" else figure_path(text)


__all__ = [
    "figure_path",
    "mesh_table",
    "nonnegative_integer",
    "nonnegative_number",
    "optional_figure_path",
    "output_table",
    "positive_integer",
    "positive_number",
    "positive_numbers",
    "scheduler_address",
    "seed_value",
    "study_table",
    "worker_count",
]
