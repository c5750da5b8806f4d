"""Array types and the small argument checks every layer shares."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidGraspError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def check_option(name: str, value: object, valid: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``valid``; otherwise raise a message listing the valid ones."""
    if not isinstance(value, str) or value not in valid:
        raise InvalidGraspError(
            f"{name}={value!r} is not a valid option; choose one of {', '.join(map(repr, valid))}"
        )
    return value


UNIT_RTOL = 4 * float(np.finfo(float).eps)
"""Rows whose length is within this of 1 are kept as they are (normalising is idempotent)."""


def unit_rows(vectors: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The rows of ``vectors`` scaled to unit length, and each row's length divided by its
    largest absolute entry (in [1, sqrt(d)], or 0 for a zero row, which stays zero).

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
