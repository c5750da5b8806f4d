"""Argument types of the ``graspopt`` commands.

Every value is checked while the command line is parsed, before any work starts, and a bad one is
a usage error (exit status 2, one line).

Each type takes the text of one argument and returns its value, or raises
:class:`argparse.ArgumentTypeError` with the reason (argparse prints it and exits with 2). A
number is plain ASCII notation (:func:`graspopt.io.number_value`: ``0_5`` and ``５`` are not
numbers) and every numeric type is a :class:`Number` with a stated range, which the help of the
option shows.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from ..core._arrays import bounded_repr
from ..errors import GraspOptError
from ..io import check_output_path
from ..io._text import number_value, parse_json
from ..parallel import MAX_PROCESSES, check_scheduler_address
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


def _quantity(value: float) -> str:
    if isinstance(value, int):
        if value > 10**12 and (value + 1).bit_count() == 1:
            return f"2**{(value + 1).bit_length() - 1} - 1"
        return f"{value:,}"
    return f"{value:g}"


@dataclass(frozen=True)
class Number:
    """An argparse type: a finite number (or a whole number) in a stated range.

    ``minimum`` and ``maximum`` bound it (``above``/``below``: the bound itself excluded);
    ``also`` lists values accepted outside the range (``-1`` for all CPUs).

    Examples
    --------
    >>> Number(minimum=1, maximum=100, whole=True).range_text("N")
    'a whole number, 1 <= N <= 100'
    >>> Number(minimum=0.0, above=True)("1e-3")
    0.001
    """

    minimum: float | None = None
    maximum: float | None = None
    whole: bool = False
    above: bool = False
    below: bool = False
    also: tuple[int, ...] = ()

    def range_text(self, symbol: str = "the value") -> str:
        """The range in words and symbols, as the help states it (``a number, 0 < M <= 10``)."""
        low, high = self.minimum, self.maximum
        left = f"{_quantity(low)} {'<' if self.above else '<='} " if low is not None else ""
        right = f" {'<' if self.below else '<='} {_quantity(high)}" if high is not None else ""
        if low is not None and high is None:
            text = f"{symbol} {'>' if self.above else '>='} {_quantity(low)}"
        elif low is None and high is None:
            text = f"{symbol} finite"
        else:
            text = f"{left}{symbol}{right}"
        if self.also:
            text = f"{symbol} = {' or '.join(map(str, self.also))} or {text}"
        return f"{'a whole number' if self.whole else 'a number'}, {text}"

    def _value(self, text: str) -> float:
        try:
            value = number_value(text, "the value")
        except GraspOptError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        if value is None or (self.whole and not isinstance(value, int)):
            raise argparse.ArgumentTypeError(
                f"expected {'a whole number' if self.whole else 'a number'} "
                f"(plain digits), got {bounded_repr(text)}"
            )
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {bounded_repr(text)}")
        return value

    def __call__(self, text: str) -> Any:
        """The value of ``text``, or :class:`argparse.ArgumentTypeError` saying what is wrong."""
        value = self._value(text)
        if value in self.also:
            return value
        low, high = self.minimum, self.maximum
        if (low is not None and (value < low or (self.above and value == low))) or (
            high is not None and (value > high or (self.below and value == high))
        ):
            raise argparse.ArgumentTypeError(f"must be {self.range_text()}; got {_quantity(value)}")
        return value


@dataclass(frozen=True)
class Numbers:
    """An argparse type: comma-separated numbers, each a :class:`Number` (``1e-9,1e-6``)."""

    each: Number

    def range_text(self, symbol: str = "each") -> str:
        """The range in words and symbols."""
        return f"comma-separated, each {self.each.range_text(symbol)}"

    def __call__(self, text: str) -> list[Any]:
        """The values of ``text``."""
        values = [self.each(t.strip()) for t in text.split(",") if t.strip()]
        if not values:
            raise argparse.ArgumentTypeError(
                f"expected comma-separated numbers, got {bounded_repr(text)}"
            )
        return values


nonnegative_number = Number(minimum=0.0)
"""A finite number >= 0 (a tolerance)."""

positive_number = Number(minimum=0.0, above=True)
"""A finite number > 0 (a length, a scale)."""

positive_integer = Number(minimum=1, whole=True)
"""A whole number >= 1 (a count)."""

seed_value = Number(minimum=0, maximum=2**63 - 1, whole=True)
"""A random seed: a whole number in [0, 2**63 - 1]."""

worker_count = Number(minimum=1, maximum=MAX_PROCESSES, whole=True, also=(-1,))
"""A number of worker processes: 1 to :data:`~graspopt.parallel.MAX_PROCESSES`, or -1 for all
CPUs."""

relative_gap = Number(minimum=0.0, maximum=1.0, below=True)
"""The exact method's relative gap: in [0, 1)."""


def count_up_to(maximum: int, minimum: int = 1) -> Number:
    """A whole number in ``[minimum, maximum]``."""
    return Number(minimum=minimum, maximum=maximum, whole=True)


def json_value(text: str) -> Any:
    """A JSON value (``[[1, 0], [-1, 0]]``, ``0.5``), or the text itself if it is not JSON.

    JSON is read as grasp files are (:func:`graspopt.io._text.parse_json`): a repeated key, an
    integer of thousands of digits or deep nesting is a usage error.
    """
    try:
        json.loads(text)
    except json.JSONDecodeError:
        return text  # (a word: --contact soft)
    except (ValueError, RecursionError):
        pass  # (parse_json says what is wrong)
    try:
        return parse_json(text, "the value")
    except GraspOptError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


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


def _solver(text: str) -> str:
    from ..solvers import get_backend

    get_backend(text)
    return text


def _norms(text: str) -> list[str]:
    from ..core._forcesets import as_force_set

    names = [n.strip() for n in text.split(",")]
    for name in names:
        as_force_set(name)
    return names


output_table = _checked(_table)
"""An output table (.csv, .json, .parquet) that can be written, in an existing folder."""

mesh_table = _checked(_mesh_table)
"""An output mesh grasp table (.parquet, .csv) that can be written, in an existing folder."""

study_table = _checked(_study_table)
"""An output study table (.csv, .parquet) that can be written, in an existing folder."""

figure_path = _checked(_figure)
"""An output figure with a suffix matplotlib saves, that can be written, in an existing folder."""

scheduler_address = _checked(check_scheduler_address)
"""A Dask scheduler address (``tcp://HOST:8786``), checked without contacting it."""

norm_names = _checked(_norms)
"""Comma-separated force bounds (``l1``, ``linf``, ``l1,linf``), each checked."""

solver_name = _checked(_solver)
"""An installed solver backend (``clarabel``, ``cvxpy:ECOS``: see ``available_solvers()``)."""


def optional_figure_path(text: str) -> str:
    """A figure path as :data:`figure_path`, or ``""`` for none."""
    return text if text == "" else figure_path(text)


__all__ = [
    "Number",
    "Numbers",
    "count_up_to",
    "figure_path",
    "json_value",
    "mesh_table",
    "nonnegative_number",
    "norm_names",
    "optional_figure_path",
    "output_table",
    "positive_integer",
    "positive_number",
    "relative_gap",
    "scheduler_address",
    "seed_value",
    "solver_name",
    "study_table",
    "worker_count",
]
