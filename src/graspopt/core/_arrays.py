"""Array types and the small argument checks every layer shares.

The checks turn whatever a caller passed into a number or a float array, or raise
:class:`~graspopt.InvalidGraspError` naming the argument: strings, booleans, ``None``, complex
numbers, ragged or deeply nested lists and integers too large for a float are refused here, at the
boundary, instead of surfacing later as a numpy ``ValueError`` or ``TypeError``.
"""

from __future__ import annotations

import math
import numbers
import reprlib
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidGraspError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def check_option(name: str, value: object, valid: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``valid``; otherwise raise a message listing the valid ones."""
    if not isinstance(value, str) or value not in valid:
        raise InvalidGraspError(
            f"{name}={bounded_repr(value)} is not a valid option; choose one of "
            f"{', '.join(map(repr, valid))}"
        )
    return value


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxstring, _SHORT.maxother, _SHORT.maxlist = 3, 40, 40, 6


def bounded_repr(value: object) -> str:
    """A ``repr`` of bounded length and nesting, for error messages.

    It is safe for any value (a list nested 10,000 deep, a huge array).

    Examples
    --------
    >>> bounded_repr([[[[[1]]]]])
    '[[[[...]]]]'
    """
    try:
        if isinstance(value, np.ndarray):
            return f"array(shape={value.shape}, dtype={value.dtype})"
        return _SHORT.repr(value)
    except Exception:  # a broken __repr__ must not hide the real error
        return f"<{type(value).__name__}>"


def _describe(value: object) -> str:
    return f"{type(value).__name__} {bounded_repr(value)}"


def _holds_bool(value: object) -> bool:
    """Whether a (nested) list or tuple holds a boolean anywhere (iteratively)."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, (list, tuple)):
            stack.extend(item)
        elif isinstance(item, (bool, np.bool_)):
            return True
    return False


def numeric_array(value: object, name: str, *, max_size: int | None = None) -> FloatArray:
    """``value`` as a new float64 array, or an error naming ``name`` and what is wrong with it.

    Numbers and (nested) sequences or arrays of numbers are accepted; text, booleans, ``None``,
    complex numbers and ragged nesting are not. ``max_size`` bounds the number of entries, checked
    before any copy is made. NaN and inf pass (the caller decides what is finite enough).

    Examples
    --------
    >>> numeric_array([[1, 2], [3, 4]], "points").shape
    (2, 2)
    >>> numeric_array("abc", "mu")
    Traceback (most recent call last):
    graspopt.errors.InvalidGraspError: mu must be a number or an array of numbers, got str 'abc'
    """

    def bad() -> str:  # (the message only when it is needed: a repr is most of a valid call)
        return f"{name} must be a number or an array of numbers, got {_describe(value)}"

    if value is None or isinstance(value, (str, bytes, bool, np.bool_)):
        raise InvalidGraspError(bad())
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError, RecursionError, OverflowError) as exc:
        raise InvalidGraspError(f"{bad()} ({type(exc).__name__}: {exc})") from None
    if max_size is not None and arr.size > max_size:
        raise InvalidGraspError(f"{name} has {arr.size:,} entries, more than {max_size:,}")
    if arr.dtype.kind in "iuf":
        if not isinstance(value, np.ndarray) and _holds_bool(value):
            raise InvalidGraspError(bad())  # (numpy made True a 1: [True, 0.5] is float)
        return np.array(arr, dtype=float)
    if arr.dtype.kind != "O":
        raise InvalidGraspError(bad())
    items = arr.reshape(-1).tolist()
    if not all(isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) for v in items):
        raise InvalidGraspError(bad())
    try:
        return np.array(arr, dtype=float)
    except (ValueError, TypeError, OverflowError) as exc:
        raise InvalidGraspError(f"{bad()} ({type(exc).__name__}: {exc})") from None


def real_number(
    value: object,
    name: str,
    *,
    minimum: float | None = None,
    positive: bool = False,
    finite: bool = True,
) -> float:
    """``value`` as a float (a Python or numpy real, not a bool or text), checked against bounds.

    Examples
    --------
    >>> real_number(0.5, "mu", minimum=0.0)
    0.5
    >>> real_number(float("nan"), "lam", minimum=0.0)
    Traceback (most recent call last):
    graspopt.errors.InvalidGraspError: lam must be a finite number >= 0, got nan
    """
    need = "a " + ("finite " if finite else "") + "number"
    need += " > 0" if positive else (f" >= {minimum:g}" if minimum is not None else "")
    is_real = isinstance(value, numbers.Real) or (
        isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf"
    )
    if not is_real or isinstance(value, (bool, np.bool_)):
        raise InvalidGraspError(f"{name} must be {need}, got {_describe(value)}")
    try:
        number = float(value)  # type: ignore[arg-type]
    except OverflowError:
        raise InvalidGraspError(f"{name} must be {need}, got an integer too large") from None
    if (
        math.isnan(number)
        or (finite and math.isinf(number))
        or (positive and not number > 0)
        or (minimum is not None and number < minimum)
    ):
        raise InvalidGraspError(f"{name} must be {need}, got {value}")
    return number


def whole_number(value: object, name: str, *, minimum: int, maximum: int) -> int:
    """``value`` as an int in ``[minimum, maximum]``.

    ``value`` may be an integer, or a float with an integral value (``8.0``, as JSON or pandas
    may give it); booleans and fractions are refused.

    Examples
    --------
    >>> whole_number(8.0, "edges", minimum=1, maximum=100)
    8
    >>> whole_number(2.5, "edges", minimum=1, maximum=100)
    Traceback (most recent call last):
    graspopt.errors.InvalidGraspError: edges must be a whole number in [1, 100], got 2.5
    """
    need = f"{name} must be a whole number in [{minimum}, {maximum:,}]"
    if isinstance(value, (bool, np.bool_)):
        raise InvalidGraspError(f"{need}, got {_describe(value)}")
    if isinstance(value, (numbers.Integral, np.integer)):
        number = int(value)
    elif isinstance(value, (float, np.floating)) and math.isfinite(value) and value == int(value):
        number = int(value)
    else:
        got = value if isinstance(value, (float, np.floating)) else _describe(value)
        raise InvalidGraspError(f"{need}, got {got}")
    if not minimum <= number <= maximum:
        raise InvalidGraspError(f"{need}, got {number:,}")
    return number


def id_strings(ids: object, count: int, what: str = "grasps") -> list[str]:
    """``ids`` as one string per item.

    ``ids`` are ``count`` names (text or integers) in a list, tuple, array or pandas index.

    Examples
    --------
    >>> id_strings(["a", 7], 2)
    ['a', '7']
    """
    bad_kind = f"ids must be a sequence of names, got {type(ids).__name__}"
    if isinstance(ids, (str, bytes, Mapping)) or not isinstance(ids, Iterable):
        raise InvalidGraspError(bad_kind)
    try:
        items = list(ids)
    except TypeError:  # (a 0-d array)
        raise InvalidGraspError(bad_kind) from None
    if len(items) != count:
        raise InvalidGraspError(f"{len(items)} ids for {count} {what}")
    bad = [i for i in items if not isinstance(i, (str, int, np.integer)) or isinstance(i, bool)]
    if bad:
        raise InvalidGraspError(f"an id is text or an integer, got {bounded_repr(bad[0])}")
    return [str(i) for i in items]


UNIT_RTOL = 4 * float(np.finfo(float).eps)
"""Rows whose length is within this of 1 are kept as they are (normalising is idempotent)."""


def unit_rows(vectors: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The rows of ``vectors`` scaled to unit length, and a relative length for each row.

    The relative length is the row's length divided by its largest absolute entry (in
    [1, sqrt(d)], or 0 for a zero row, which stays zero).

    Each row is divided by its largest absolute entry before its norm is taken, so rows of any
    finite size (1e-300 or 1e300) normalise without overflow or underflow.

    Examples
    --------
    >>> unit_rows(np.array([[3e200, 4e200], [0.0, 0.0]]))[0].tolist()
    [[0.6, 0.8], [0.0, 0.0]]
    """
    peak = np.max(np.abs(vectors), axis=1, keepdims=True)
    scaled = vectors / np.where(peak > 0, peak, 1.0)
    length = np.sqrt(np.einsum("ij,ij->i", scaled, scaled))
    with np.errstate(over="ignore"):  # (a row near the float limit is simply not kept as is)
        keep = np.abs(peak[:, 0] * length - 1.0) <= UNIT_RTOL
    units = np.where(keep[:, None], vectors, scaled / np.where(length > 0, length, 1.0)[:, None])
    return units, length
