r"""The text inside table files: decoding, JSON and numbers, read strictly and written portably.

A number in a file is plain ASCII: decimal or scientific notation (``0.5``, ``-3``, ``.5``,
``1e-9``) or one of the spellings Python writes for the others (``nan``, ``inf``, ``-inf``,
``infinity``, any case). Everything else that Python's ``float()`` would accept is text, not a
number: ``0_5`` (digit separators), ``５`` (full-width digits), ``٣`` (Arabic-Indic digits),
``0x10``. An integer of more than :data:`MAX_INT_DIGITS` digits is refused with an error naming
where it is (Python refuses to convert such text, and it could be no float anyway).

JSON is read with the same rules for integers, and an object that names one key twice is
refused instead of letting the last value win. JSON is written as standard JSON: NumPy arrays
and scalars as lists and numbers, NaN and the infinities as ``null`` (JSON has no such numbers),
nothing nested deeper than the reader accepts.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..core._arrays import bounded_repr
from ..errors import InvalidGraspError

MAX_JSON_DEPTH = 64
"""Deepest nesting of JSON arrays and objects accepted (a grasp needs 3 levels)."""

MAX_INT_DIGITS = 4300
"""The longest integer read or written, in digits (Python's own limit for converting text)."""

_DECIMAL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_INTEGER = re.compile(r"[+-]?[0-9]+")
_NON_FINITE = {
    f"{sign}{word}"
    for sign in ("", "+", "-")
    for word in ("nan", "inf", "infinity")
    if not (sign == "-" and word == "nan")
}


def number_value(text: str, where: str) -> int | float | None:
    """The number ``text`` spells (an ``int`` or a ``float``), or ``None`` if it spells none.

    Only plain ASCII decimal or scientific notation counts, and ``nan``/``inf``/``infinity``
    (see the module notes); surrounding spaces are ignored.

    Raises
    ------
    InvalidGraspError
        For an integer of more than :data:`MAX_INT_DIGITS` digits, naming ``where``.

    Examples
    --------
    >>> number_value("1e-3", "mu"), number_value("8", "edges"), number_value("0_5", "mu")
    (0.001, 8, None)
    """
    text = text.strip()
    if _INTEGER.fullmatch(text):
        digits = len(text.lstrip("+-"))
        if digits > MAX_INT_DIGITS:
            raise InvalidGraspError(
                f"{where}: an integer of {digits:,} digits (at most {MAX_INT_DIGITS:,})"
            )
        return int(text)
    if _DECIMAL.fullmatch(text) or text.lower() in _NON_FINITE:
        return float(text)
    return None


def decode_text(data: bytes, where: str) -> str:
    """UTF-8 (byte-order mark optional) or BOM-marked UTF-16 text; anything else is refused."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            return data.decode("utf-16")
        except UnicodeDecodeError as exc:
            raise InvalidGraspError(f"{where}: broken UTF-16 text ({exc.reason})") from exc
    if b"\x00" in data[:4096]:
        raise InvalidGraspError(f"{where}: binary data, not a JSON or CSV text table")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InvalidGraspError(
            f"{where}: not UTF-8 text (byte {data[exc.start]:#04x} at offset {exc.start}); "
            "save the table as UTF-8"
        ) from exc


def _depth(value: Any) -> int:
    """Nesting depth of JSON data, iteratively (no recursion limit to hit)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (list, dict)):
            deepest = max(deepest, depth)
            if depth > MAX_JSON_DEPTH:
                return depth
            stack.extend(
                (v, depth + 1) for v in (item.values() if isinstance(item, dict) else item)
            )
    return deepest


def _integer_reader(where: str) -> Callable[[str], int]:
    def read(text: str) -> int:
        number = number_value(text, where)
        assert isinstance(number, int)  # (json hands over integer literals only)
        return number

    return read


def _unique_keys(where: str) -> Callable[[list[tuple[str, Any]]], dict[str, Any]]:
    def build(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        data: dict[str, Any] = {}
        for key, value in pairs:
            if key in data:
                raise InvalidGraspError(
                    f"{where}: the key {bounded_repr(key)} appears twice in one JSON object "
                    "(which value is meant?)"
                )
            data[key] = value
        return data

    return build


def parse_json(text: str, where: str) -> Any:
    """JSON data, with errors (syntax, nesting, repeated keys, huge integers) that name ``where``."""
    try:
        data = json.loads(
            text, parse_int=_integer_reader(where), object_pairs_hook=_unique_keys(where)
        )
    except RecursionError as exc:
        raise InvalidGraspError(f"{where}: JSON nested too deeply") from exc
    except json.JSONDecodeError as exc:
        raise InvalidGraspError(f"{where}: not valid JSON ({exc.msg}, line {exc.lineno})") from exc
    if _depth(data) > MAX_JSON_DEPTH:
        raise InvalidGraspError(f"{where}: JSON nested deeper than {MAX_JSON_DEPTH} levels")
    return data


def plain_json(value: Any, where: str, *, finite: bool = False, depth: int = 0) -> Any:
    """``value`` as the data standard JSON holds, or an error naming ``where`` and the value.

    NumPy arrays and scalars become lists and numbers, tuples lists, NaN and the infinities
    ``None`` (or, with ``finite=True``, an error); mapping keys must be text (JSON would turn other
    keys into text, and they would not read back the same).
    """
    if depth > MAX_JSON_DEPTH:
        raise InvalidGraspError(f"{where}: nested deeper than {MAX_JSON_DEPTH} levels")
    if isinstance(value, np.ndarray):
        return plain_json(value.tolist(), where, finite=finite, depth=depth)
    if isinstance(value, np.generic):
        return plain_json(value.item(), where, finite=finite, depth=depth)
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        if value.bit_length() > MAX_INT_DIGITS * math.log2(10):
            raise InvalidGraspError(f"{where}: an integer of more than {MAX_INT_DIGITS:,} digits")
        return value
    if isinstance(value, float):
        if finite and not math.isfinite(value):
            raise InvalidGraspError(f"{where}: {value} is not a number JSON can hold")
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise InvalidGraspError(
                    f"{where}: a key is text, got {type(key).__name__} {bounded_repr(key)}"
                )
            out[key] = plain_json(
                item, f"{where}[{bounded_repr(key)}]", finite=finite, depth=depth + 1
            )
        return out
    if isinstance(value, (list, tuple)):
        return [plain_json(item, where, finite=finite, depth=depth + 1) for item in value]
    raise InvalidGraspError(
        f"{where}: a value of type {type(value).__name__} cannot be written as JSON"
    )


def json_text(value: Any, where: str, indent: int | None = None) -> str:
    """``value`` as standard JSON text (see :func:`plain_json`), ASCII only.

    Examples
    --------
    >>> json_text({"q": float("nan"), "n": np.int64(3)}, "row")
    '{"q": null, "n": 3}'
    """
    return json.dumps(plain_json(value, where), indent=indent, allow_nan=False)


METADATA_PREFIX = "# graspopt: "
"""How the metadata line of a CSV table starts (a JSON object follows, on the same line)."""


def metadata_line(metadata: Mapping[str, Any], where: str) -> str:
    r"""The first line of a CSV table that carries ``metadata`` (ASCII, one line).

    Examples
    --------
    >>> metadata_line({"scale": 0.001}, "t.csv")
    '# graspopt: {"scale": 0.001}\n'
    """
    return METADATA_PREFIX + json_text(metadata, where) + "\n"


def split_metadata(text: str, where: str) -> tuple[dict[str, Any] | None, str]:
    """The metadata of a CSV table's first line (``None`` if it has none), and the rest of it."""
    if not text.startswith(METADATA_PREFIX):
        return None, text
    line, _, rest = text.partition("\n")
    data = parse_json(line[len(METADATA_PREFIX) :].strip(), f"{where} line 1 (metadata)")
    if not isinstance(data, dict):
        raise InvalidGraspError(
            f"{where} line 1 (metadata): a JSON object of names and values, "
            f"got {type(data).__name__}"
        )
    return data, rest


__all__ = [
    "MAX_INT_DIGITS",
    "MAX_JSON_DEPTH",
    "METADATA_PREFIX",
    "decode_text",
    "json_text",
    "metadata_line",
    "number_value",
    "parse_json",
    "plain_json",
    "split_metadata",
]
