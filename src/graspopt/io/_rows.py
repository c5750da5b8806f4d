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
deeper than :data:`~graspopt.io._text.MAX_JSON_DEPTH`, a file over
:data:`~graspopt.io._paths.MAX_TABLE_BYTES`, a CSV header or a JSON object that names a field
twice) is refused with an :class:`~graspopt.InvalidGraspError` that names the file and what is
wrong, before any work starts. Numbers are plain ASCII (:func:`~graspopt.io._text.number_value`):
a CSV cell ``0_5`` or ``５`` is text, not 5. A CSV file may start with the metadata line of
:mod:`graspopt.io._frames` (``# graspopt: {...}``), which is skipped.

Writing, JSON is standard JSON (NaN and the infinities as ``null``); a value that cannot be
written (a lone surrogate in CSV or Parquet text, an integer of more than
:data:`~graspopt.io._text.MAX_INT_DIGITS` digits, an object of no JSON type) and a file the
operating system refuses are errors naming the file, and the record and field where they can.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import bounded_repr
from ..errors import InvalidGraspError
from ._paths import check_writable, file_path, input_file, read_bytes
from ._text import decode_text, json_text, number_value, parse_json, plain_json, split_metadata

FORMATS = {".json": "json", ".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}
"""File suffixes and the formats they mean."""

MAX_CELL_BYTES = 64 * 2**20
"""Largest CSV cell (an object's vertices may be long); Python's csv default is 128 KiB."""

Record = dict[str, Any]

EXTRA_CELLS = "__extra__"
"""The key under which a CSV row keeps the cells it has beyond the header's columns."""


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

    Call it before long work, so a bad ``--out`` fails at once: the suffix must be a table's,
    Parquet needs pyarrow, and the file must be writable (:func:`~._paths.check_writable`).
    """
    p = file_path(path)
    kind = table_format(p)
    if kind == "parquet":
        optional_import("pyarrow", "writing Parquet")
    check_writable(p)
    return kind


def check_unique(names: Sequence[str], where: str) -> None:
    """Refuse a header that names a column twice (the last one would silently win)."""
    seen: set[str] = set()
    for name in names:
        if name in seen and str(name).strip():
            raise InvalidGraspError(
                f"{where}: the column {bounded_repr(name)} appears twice in the header "
                "(which one is meant?)"
            )
        seen.add(name)


def _json_records(text: str, where: str) -> list[Record]:
    data = parse_json(text, where)
    rows = data.get("grasps") if isinstance(data, dict) else data
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise InvalidGraspError(f"{where}: expected a list of objects or {{'grasps': [...]}}")
    return rows


def csv_reader(text: str) -> Any:
    """A :func:`csv.reader` over ``text``, with cells of up to :data:`MAX_CELL_BYTES`."""
    csv.field_size_limit(MAX_CELL_BYTES)
    return csv.reader(io.StringIO(text, newline=""))


def _csv_records(text: str, where: str) -> list[Record]:
    _, body = split_metadata(text, where)
    try:
        lines = list(csv_reader(body))
    except csv.Error as exc:
        raise InvalidGraspError(f"{where}: not a readable CSV table ({exc})") from exc
    names = lines[0] if lines else []
    if not any(name.strip() for name in names):
        raise InvalidGraspError(f"{where}: the CSV table has no header row of field names")
    check_unique(names, where)
    records = []
    for cells in lines[1:]:
        if not cells:  # (a blank line)
            continue
        record: Record = {k: v for k, v in zip(names, cells, strict=False) if v != ""}
        if len(cells) > len(names):
            record[EXTRA_CELLS] = cells[len(names) :]
        records.append(record)
    return records


def parquet_table(path: Path) -> Any:
    """The pyarrow table of a Parquet file (a broken file is an error naming it)."""
    pq = optional_import("pyarrow.parquet", "reading Parquet")
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own error types for broken files
        raise InvalidGraspError(f"{path}: not a readable Parquet file ({exc})") from exc
    check_unique(table.column_names, str(path))
    return table


def _parquet_records(path: Path) -> list[Record]:
    try:
        rows: list[Record] = parquet_table(path).to_pylist()
    except InvalidGraspError:
        raise
    except Exception as exc:  # (a column type that has no Python value)
        raise InvalidGraspError(f"{path}: not a readable Parquet file ({exc})") from exc
    return [{k: v for k, v in row.items() if v is not None} for row in rows]


def read_records(path: str | Path) -> list[Record]:
    """The records of a ``.json``, ``.csv`` or ``.parquet`` table, in file order.

    CSV cells come back as text (array cells still JSON text: see :func:`cell_value`); a CSV row
    with more cells than the header has them under the key ``"__extra__"``. Missing values are
    left out of a CSV or Parquet record.
    """
    kind = table_format(path)
    p = input_file(path)
    if kind == "parquet":
        rows = _parquet_records(p)
    else:
        text = decode_text(read_bytes(p), str(p))
        rows = _json_records(text, str(p)) if kind == "json" else _csv_records(text, str(p))
    if not rows:
        raise InvalidGraspError(f"{p}: the table has no records")
    return rows


def cell_value(value: Any, where: str) -> Any:
    """A field's value as data: CSV text cells holding JSON arrays or numbers are parsed.

    ``"8"`` gives the integer 8, ``"0.5"`` the float, ``"[[1, 0]]"`` the list; a number is plain
    ASCII notation (:func:`~._text.number_value`), so ``"0_5"`` stays text.
    """
    where = where if isinstance(where, str) else bounded_repr(where)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if not isinstance(value, str):
        return value
    text = value.strip()
    if text[:1] in ("[", "{"):
        return parse_json(text, where)
    number = number_value(text, where)
    return text if number is None else number


def text_cell(value: str, where: str) -> str:
    """``value`` if it can be written to a UTF-8 text table (no lone surrogate, no NUL)."""
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise InvalidGraspError(
            f"{where}: text that cannot be written as UTF-8 ({exc.reason}: "
            f"{value[exc.start : exc.end]!a} at {exc.start})"
        ) from None
    if "\x00" in value:
        raise InvalidGraspError(f"{where}: a NUL character cannot be written to a text table")
    return value


def _csv_cell(value: Any, where: str) -> Any:
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, (list, tuple, dict, bool, np.ndarray)):
        return json_text(value, where)
    if isinstance(value, str):
        return text_cell(value, where)
    if isinstance(value, (int, float)):
        return plain_json(value, where) if isinstance(value, int) else value
    raise InvalidGraspError(
        f"{where}: a value of type {type(value).__name__} cannot be written to a table"
    )


def write_text(path: Path, text: str) -> None:
    """Write ``text`` as UTF-8 (a failure of the operating system is an error naming the file)."""
    try:
        data = text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise InvalidGraspError(f"{path}: cannot be written ({exc.reason})") from None
    write_bytes(path, data)


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` (a failure of the operating system, a full disk, is an error naming it)."""
    try:
        with path.open("wb") as handle:
            handle.write(data)
    except OSError as exc:
        raise InvalidGraspError(f"{path}: cannot be written ({exc.strerror or exc})") from None


def write_parquet(table: Any, path: Path) -> None:
    """Write a pyarrow table as Parquet, through :func:`write_bytes`.

    (pyarrow writing to a path may report no error when the disk is full; a Python file does.)
    """
    pa = optional_import("pyarrow", "writing Parquet")
    pq = optional_import("pyarrow.parquet", "writing Parquet")
    sink = pa.BufferOutputStream()
    try:
        pq.write_table(table, sink)
    except (pa.ArrowException, TypeError, ValueError) as exc:
        raise InvalidGraspError(f"{path}: the table does not fit Parquet ({exc})") from exc
    write_bytes(path, sink.getvalue().to_pybytes())


def _csv_text(fields: list[str], rows: list[list[Any]]) -> str:
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer)
    writer.writerow(fields)
    writer.writerows(rows)
    return buffer.getvalue()


def _checked_rows(records: Sequence[Mapping[str, Any]]) -> list[Record]:
    if isinstance(records, (str, bytes, Mapping)) or not isinstance(records, Sequence):
        raise InvalidGraspError(f"records must be a list of mappings, got {type(records).__name__}")
    if not all(isinstance(r, Mapping) for r in records):
        raise InvalidGraspError("records must be a list of mappings (one per row)")
    rows = [dict(r) for r in records]
    for k, row in enumerate(rows):
        for key in row:
            if not isinstance(key, str):
                raise InvalidGraspError(
                    f"record {k}: a field name is text, got {type(key).__name__} "
                    f"{bounded_repr(key)}"
                )
    return rows


def write_records(records: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """Write records as ``.json``, ``.csv`` or ``.parquet`` (the format from the suffix).

    Raises
    ------
    InvalidGraspError
        Before anything is written, for a path that cannot be written or a value that cannot be
        (naming the record and field); for a failure while writing, naming the file.
    """
    p = file_path(path)
    kind = check_output_path(p)
    rows = _checked_rows(records)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    if kind == "json":
        write_text(p, json_text(rows, str(p), indent=1) + "\n")
    elif kind == "csv":
        for name in fields:
            text_cell(name, f"{p} field name")
        cells = [
            [_csv_cell(row[k], f"{p} record {i} field {k!r}") if k in row else "" for k in fields]
            for i, row in enumerate(rows)
        ]
        write_text(p, _csv_text(fields, cells))
    else:
        _write_parquet_records(rows, fields, p)
    return p


def _write_parquet_records(rows: list[Record], fields: list[str], p: Path) -> None:
    pa = optional_import("pyarrow", "writing Parquet")
    for i, row in enumerate(rows):
        for k, v in row.items():
            if isinstance(v, str):
                text_cell(v, f"{p} record {i} field {k!r}")
    columns = {text_cell(k, f"{p} field name"): [r.get(k) for r in rows] for k in fields}
    try:
        table = pa.table(columns)
    except (pa.ArrowInvalid, pa.ArrowTypeError, OverflowError) as exc:
        raise InvalidGraspError(f"{p}: these records do not fit Parquet columns ({exc})") from exc
    write_parquet(table, p)


__all__ = [
    "EXTRA_CELLS",
    "FORMATS",
    "MAX_CELL_BYTES",
    "cell_value",
    "check_output_path",
    "check_unique",
    "csv_reader",
    "parquet_table",
    "read_records",
    "table_format",
    "text_cell",
    "write_bytes",
    "write_parquet",
    "write_records",
    "write_text",
]
