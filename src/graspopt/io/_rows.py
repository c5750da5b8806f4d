r"""Tables of records on disk: JSON, CSV and Parquet, read and written the same way.

A table is a list of records (mappings of field names to values). Array-valued fields are nested
lists; on disk:

=========== =========================================================================================
``.json``   a list of objects, or ``{"grasps": [...]}``
``.csv``    one row per record; an array cell is written as JSON (``"[[1, 0], [-1, 0]]"``), an
            empty cell is a missing value
``.parquet`` one row per record; arrays as (nested) list columns (needs ``graspopt[parquet]``)
=========== =========================================================================================

Text files are read as UTF-8, with or without a byte-order mark, with any line ending; UTF-16
with a byte-order mark is decoded too. Anything else (binary data, latin-1 bytes, JSON nested
deeper than :data:`MAX_JSON_DEPTH`, a file over :data:`MAX_TABLE_BYTES`) is refused with an
:class:`~graspopt.InvalidGraspError` that names the file and what is wrong, before any work starts.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import bounded_repr
from ..errors import InvalidGraspError

FORMATS = {".json": "json", ".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}
"""File suffixes and the formats they mean."""

MAX_TABLE_BYTES = 512 * 2**20
"""Largest table file read (512 MiB)."""

MAX_CELL_BYTES = 64 * 2**20
"""Largest CSV cell (an object's vertices may be long); Python's csv default is 128 KiB."""

MAX_JSON_DEPTH = 64
"""Deepest nesting of JSON arrays and objects accepted (a grasp needs 3 levels)."""

Record = dict[str, Any]

EXTRA_CELLS = "__extra__"
"""The key under which a CSV row keeps the cells it has beyond the header's columns."""


def file_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as a :class:`~pathlib.Path`: text or a path object without NUL characters."""
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidGraspError(f"a file path is text or a pathlib.Path, got {type(path).__name__}")
    p = Path(path)
    if "\x00" in str(p) or not str(p).strip():
        raise InvalidGraspError(f"{str(p)!r} is not a usable file path")
    return p


def table_format(path: str | Path) -> str:
    """``"json"``, ``"csv"`` or ``"parquet"`` from the suffix; an error names the supported ones."""
    suffix = file_path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InvalidGraspError(
            f"{path}: a table is {', '.join(FORMATS)}; got {suffix or 'no suffix'!r}"
        )
    return FORMATS[suffix]


def check_output_path(path: str | Path) -> str:
    """The format of an output table path, after checking that it can be written.

    Call it before long work, so a bad ``--out`` fails at once (the folder must exist, the file
    must not be a folder, Parquet needs pyarrow).
    """
    p = file_path(path)
    kind = table_format(p)
    if not p.parent.is_dir():
        raise InvalidGraspError(f"{p}: the folder {str(p.parent)!r} does not exist")
    if p.is_dir():
        raise InvalidGraspError(f"{p}: is a folder, not a file")
    if kind == "parquet":
        optional_import("pyarrow", "writing Parquet")
    return kind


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


def parse_json(text: str, where: str) -> Any:
    """JSON data, with errors (syntax, excessive nesting) that name ``where``."""
    try:
        data = json.loads(text)
    except RecursionError as exc:
        raise InvalidGraspError(f"{where}: JSON nested too deeply") from exc
    except json.JSONDecodeError as exc:
        raise InvalidGraspError(f"{where}: not valid JSON ({exc.msg}, line {exc.lineno})") from exc
    if _depth(data) > MAX_JSON_DEPTH:
        raise InvalidGraspError(f"{where}: JSON nested deeper than {MAX_JSON_DEPTH} levels")
    return data


def _json_records(text: str, where: str) -> list[Record]:
    data = parse_json(text, where)
    rows = data.get("grasps") if isinstance(data, dict) else data
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise InvalidGraspError(f"{where}: expected a list of objects or {{'grasps': [...]}}")
    return rows


def _csv_records(text: str, where: str) -> list[Record]:
    csv.field_size_limit(MAX_CELL_BYTES)
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""), restkey=EXTRA_CELLS)
        rows = list(reader)
    except csv.Error as exc:
        raise InvalidGraspError(f"{where}: not a readable CSV table ({exc})") from exc
    names = reader.fieldnames or []
    if not any(name.strip() for name in names):
        raise InvalidGraspError(f"{where}: the CSV table has no header row of field names")
    return [
        {k: v for k, v in row.items() if v not in ("", None) or k == EXTRA_CELLS} for row in rows
    ]


def _parquet_records(path: Path) -> list[Record]:
    pq = optional_import("pyarrow.parquet", "reading Parquet")
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own error types for broken files
        raise InvalidGraspError(f"{path}: not a readable Parquet file ({exc})") from exc
    rows: list[Record] = table.to_pylist()
    return [{k: v for k, v in row.items() if v is not None} for row in rows]


def read_records(path: str | Path) -> list[Record]:
    """The records of a ``.json``, ``.csv`` or ``.parquet`` table, in file order.

    CSV cells come back as text (array cells still JSON text: see :func:`cell_value`); a CSV row
    with more cells than the header has them under the key ``"__extra__"``. Missing values are
    left out of a record.
    """
    p = file_path(path)
    kind = table_format(p)
    if not p.is_file():
        raise InvalidGraspError(f"table {str(p)!r} does not exist")
    size = p.stat().st_size
    if size > MAX_TABLE_BYTES:
        raise InvalidGraspError(f"{p}: {size:,} bytes, more than {MAX_TABLE_BYTES:,}")
    if kind == "parquet":
        rows = _parquet_records(p)
    else:
        text = decode_text(p.read_bytes(), str(p))
        rows = _json_records(text, str(p)) if kind == "json" else _csv_records(text, str(p))
    if not rows:
        raise InvalidGraspError(f"{p}: the table has no records")
    return rows


def cell_value(value: Any, where: str) -> Any:
    """A field's value as data: CSV text cells holding JSON arrays or numbers are parsed.

    ``"8"`` gives the integer 8, ``"0.5"`` the float, ``"[[1, 0]]"`` the list.
    """
    where = where if isinstance(where, str) else bounded_repr(where)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if not isinstance(value, str):
        return value
    text = value.strip()
    if text[:1] in ("[", "{"):
        return parse_json(text, where)
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def _plain(value: Any) -> Any:
    """NumPy arrays and scalars as the lists and numbers JSON has."""
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON data")


def _json_text(value: Any, where: Path, indent: int | None = 1) -> str:
    try:
        return json.dumps(value, indent=indent, default=_plain)
    except (TypeError, ValueError, RecursionError) as exc:
        raise InvalidGraspError(f"{where}: a value cannot be written as JSON ({exc})") from None


def _csv_cell(value: Any, where: Path) -> Any:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, (list, tuple, dict, bool, np.ndarray)):
        return _json_text(value, where, indent=None)
    return value


def write_records(records: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """Write records as ``.json``, ``.csv`` or ``.parquet`` (the format from the suffix)."""
    p = file_path(path)
    kind = check_output_path(p)
    if isinstance(records, (str, bytes, Mapping)) or not isinstance(records, Sequence):
        raise InvalidGraspError(f"records must be a list of mappings, got {type(records).__name__}")
    if not all(isinstance(r, Mapping) for r in records):
        raise InvalidGraspError("records must be a list of mappings (one per row)")
    rows = [dict(r) for r in records]
    fields = list(dict.fromkeys(k for r in rows for k in r))
    if kind == "json":
        p.write_text(_json_text(rows, p) + "\n", encoding="utf-8")
    elif kind == "csv":
        cells = [{k: _csv_cell(v, p) for k, v in row.items()} for row in rows]
        with p.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=fields)
            writer.writeheader()
            writer.writerows(cells)
    else:
        pa = optional_import("pyarrow", "writing Parquet")
        pq = optional_import("pyarrow.parquet", "writing Parquet")
        columns = {k: [r.get(k) for r in rows] for k in fields}
        try:
            table = pa.table(columns)
        except (pa.ArrowInvalid, pa.ArrowTypeError) as exc:
            raise InvalidGraspError(
                f"{p}: these records do not fit Parquet columns ({exc})"
            ) from exc
        pq.write_table(table, p)
    return p


__all__ = [
    "EXTRA_CELLS",
    "FORMATS",
    "MAX_CELL_BYTES",
    "MAX_JSON_DEPTH",
    "MAX_TABLE_BYTES",
    "cell_value",
    "check_output_path",
    "decode_text",
    "file_path",
    "parse_json",
    "read_records",
    "table_format",
    "write_records",
]
