r"""Data-frame tables with metadata: CSV or Parquet files that read back as they were written.

:func:`write_frame` writes the columns of a pandas DataFrame (not its index or ``attrs``) and a mapping of
metadata (JSON data: numbers, text, lists and mappings; NumPy scalars and arrays are fine);
:func:`read_frame` gives both back, column types included. A column holds numbers (integers or
floats), booleans or text; a missing value is NaN, ``None`` or ``pd.NA``.

============= ===================================================================================
``.parquet``  the metadata is JSON under the schema-metadata key ``graspopt.mesh``
              (:data:`PARQUET_METADATA_KEY`); Parquet keeps the column types (needs
              ``graspopt[parquet]``)
``.csv``      the first line is ``# graspopt: {"metadata": {...}, "dtypes": {...}}``, one line of
              JSON (:data:`~graspopt.io._text.METADATA_PREFIX`) with the metadata and each
              column's pandas dtype; then the header and one line per row. Floats are written as
              the shortest text that reads back bit for bit, a missing value is an empty cell
============= ===================================================================================

Another program reads such a CSV file by skipping its first line (``pd.read_csv(path,
skiprows=1)``). A CSV file without the metadata line (written by hand or by another program) is
read too, its column types inferred: a column of integers is ``int64``, of numbers (or empty
cells) ``float64``, anything else text. Numbers are plain ASCII notation
(:func:`~graspopt.io._text.number_value`: ``0_5`` or ``５`` is text). In CSV an empty text cell
reads back as a missing value.

Anything that cannot be read or written raises :class:`~graspopt.InvalidGraspError` naming the
file and, where there is one, the column, the row (counted from 0) or the metadata key: an empty,
binary, non-UTF-8 or broken file, a header that names a column twice, a row with more or fewer
cells than the header, a cell that is not of its column's type, metadata that is not a JSON
object; on writing, a column of another kind (lists, dates, complex numbers), text that UTF-8
cannot hold (a lone surrogate), metadata that is not JSON data, a file the operating system
refuses.

Examples
--------
>>> import tempfile, pathlib
>>> import pandas as pd
>>> path = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
>>> frame = pd.DataFrame({"object": ["box", "can"], "q1": [0.25, float("nan")], "n": [1, 2]})
>>> _ = write_frame(frame, path, {"scale": 0.001})
>>> back, metadata = read_frame(path)
>>> back.equals(frame), metadata
(True, {'scale': 0.001})
"""

from __future__ import annotations

import csv
import math
import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import FloatArray, bounded_repr
from ..errors import InvalidGraspError
from ._paths import file_path, input_file, read_bytes
from ._rows import (
    check_output_path,
    check_unique,
    csv_reader,
    parquet_table,
    table_format,
    text_cell,
    write_parquet,
    write_text,
)
from ._text import (
    decode_text,
    json_text,
    metadata_line,
    number_value,
    parse_json,
    plain_json,
    split_metadata,
)

if TYPE_CHECKING:
    import pandas as pd

PARQUET_METADATA_KEY = b"graspopt.mesh"
"""The Parquet schema-metadata key of the metadata (the one the mesh grasp tables of
:func:`graspopt.mesh.write_table` have always used, so their older files read too)."""

PARQUET_DTYPES_KEY = b"graspopt:dtypes"
"""The Parquet schema-metadata key of the columns' pandas dtypes (Parquet has no object dtype:
pandas reads text back as its default string dtype, and this gives the original one back)."""

INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1

TRUE, FALSE = "True", "False"
"""How a boolean cell is written (and, in any case, read) in CSV."""


def _frame_format(path: str | Path) -> str:
    kind = table_format(path)
    if kind == "json":
        raise InvalidGraspError(f"{path}: a data-frame table is .csv or .parquet, not .json")
    return kind


# -- writing ------------------------------------------------------------------------------------


def _kind(dtype: Any) -> str:
    """``"bool"``, ``"int"``, ``"float"`` or ``"text"``: how a column of ``dtype`` is written."""
    from pandas.api import types

    if types.is_bool_dtype(dtype):
        return "bool"
    if types.is_integer_dtype(dtype):
        return "int"
    if types.is_float_dtype(dtype):
        return "float"
    if types.is_string_dtype(dtype) or types.is_object_dtype(dtype):
        return "text"
    return ""


def _missing(value: Any) -> bool:
    import pandas as pd

    return value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value))


def _column_kinds(frame: pd.DataFrame, where: str) -> dict[str, str]:
    """Each column's kind, after checking its name and (for text) its cells."""
    kinds: dict[str, str] = {}
    names = list(frame.columns)
    for name in names:
        if not isinstance(name, str):
            raise InvalidGraspError(
                f"{where}: a column name is text, got {type(name).__name__} {bounded_repr(name)}"
            )
        text_cell(name, f"{where} column name {bounded_repr(name)}")
    check_unique(names, where)
    for name in names:
        column = frame[name]
        kind = _kind(column.dtype)
        if not kind:
            raise InvalidGraspError(
                f"{where} column {name!r}: a {column.dtype} column cannot be written "
                "(a column holds numbers, booleans or text)"
            )
        if kind == "text":
            for row, value in enumerate(column.tolist()):
                if _missing(value):
                    continue
                if not isinstance(value, str):
                    raise InvalidGraspError(
                        f"{where} column {name!r} row {row}: a text column holds text, got "
                        f"{type(value).__name__} {bounded_repr(value)}"
                    )
                text_cell(value, f"{where} column {name!r} row {row}")
        kinds[name] = kind
    return kinds


def _csv_cell(value: Any, kind: str) -> str:
    if _missing(value):
        return ""
    if kind == "bool":
        return TRUE if value else FALSE
    if kind == "int":
        return str(int(value))
    if kind == "float":
        return repr(float(value))
    return str(value)


def _csv_text(frame: pd.DataFrame, kinds: dict[str, str], header: str) -> str:
    import io

    buffer = io.StringIO(newline="")
    buffer.write(header)
    writer = csv.writer(buffer)
    writer.writerow(list(kinds))
    columns = [[_csv_cell(v, kind) for v in frame[name].tolist()] for name, kind in kinds.items()]
    writer.writerows(zip(*columns, strict=True))
    return buffer.getvalue()


def _write_parquet(frame: pd.DataFrame, path: Path, metadata: dict[str, Any]) -> None:
    pa = optional_import("pyarrow", "writing Parquet")
    frame = frame.copy(deep=False)
    frame.attrs = {}  # (not written in CSV either; pyarrow would warn about what JSON cannot hold)
    try:
        arrow = pa.Table.from_pandas(frame, preserve_index=False)
    except (pa.ArrowException, TypeError, ValueError, OverflowError) as exc:
        raise InvalidGraspError(f"{path}: the table does not fit Parquet columns ({exc})") from exc
    schema = dict(arrow.schema.metadata or {})
    schema[PARQUET_METADATA_KEY] = json_text(metadata, f"{path} metadata").encode()
    schema[PARQUET_DTYPES_KEY] = json_text(_dtype_names(frame), f"{path} dtypes").encode()
    write_parquet(arrow.replace_schema_metadata(schema), path)


def _dtype_names(frame: pd.DataFrame) -> dict[str, str]:
    return {name: str(frame[name].dtype) for name in frame.columns}


def write_frame(
    frame: pd.DataFrame, path: str | Path, metadata: Mapping[str, Any] | None = None
) -> Path:
    """Write ``frame`` and ``metadata`` as ``.csv`` or ``.parquet`` (see the module notes).

    Parameters
    ----------
    frame : pandas.DataFrame
        Columns of numbers, booleans or text, with unique text names (its index and its
        ``attrs`` are not written).
    path : str or pathlib.Path
        The file; its suffix gives the format.
    metadata : mapping, optional
        JSON data keyed by text (NumPy scalars and arrays are fine; NaN and infinities are not).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InvalidGraspError
        Before anything is written, for a path that cannot be written, a column or a metadata
        value that cannot be (naming it); for a failure while writing, naming the file.
    """
    import pandas as pd

    p = file_path(path)
    kind = _frame_format(p)
    check_output_path(p)
    if not isinstance(frame, pd.DataFrame):
        raise InvalidGraspError(f"{p}: a table is a pandas DataFrame, got {type(frame).__name__}")
    if metadata is not None and not isinstance(metadata, Mapping):
        raise InvalidGraspError(
            f"{p}: metadata is a mapping of names to values, got {type(metadata).__name__}"
        )
    meta = plain_json(dict(metadata or {}), f"{p} metadata", finite=True)
    kinds = _column_kinds(frame, str(p))
    if kind == "csv":
        header = metadata_line({"metadata": meta, "dtypes": _dtype_names(frame)}, str(p))
        write_text(p, _csv_text(frame, kinds, header))
    else:
        _write_parquet(frame, p, meta)
    return p


# -- reading ------------------------------------------------------------------------------------


def _parse_cells(cells: list[str], kind: str, where: str) -> list[Any]:
    """The values of a column's cells (``None`` for an empty cell), each checked against ``kind``."""
    values: list[Any] = []
    need = {"int": "an integer", "float": "a number", "bool": f"{TRUE} or {FALSE}"}[kind]
    for row, cell in enumerate(cells):
        if cell == "":
            values.append(None)
            continue
        if kind == "bool":
            value: Any = {TRUE.lower(): True, FALSE.lower(): False}.get(cell.strip().lower())
        else:
            value = number_value(cell, f"{where} row {row}")
            if kind == "float" and isinstance(value, int):
                value = float(cell)  # (text saturates to inf where int -> float would raise)
            value = None if kind == "int" and not isinstance(value, int) else value
        if value is None:
            raise InvalidGraspError(f"{where} row {row}: {bounded_repr(cell)} is not {need}")
        values.append(value)
    return values


def _declared_column(cells: list[str], dtype: Any, where: str) -> pd.Series:
    import pandas as pd

    kind = _kind(dtype)
    if not kind:
        raise InvalidGraspError(f"{where}: the metadata line gives it dtype {dtype}, not a column")
    if kind == "text":
        values: list[Any] = [None if c == "" else c for c in cells]
    else:
        values = _parse_cells(cells, kind, where)
        if kind == "float":
            values = [math.nan if v is None else v for v in values]
    missing = [row for row, v in enumerate(values) if v is None]
    if missing and isinstance(dtype, np.dtype) and dtype.kind in "biu":
        raise InvalidGraspError(f"{where} row {missing[0]}: a {dtype} column has no empty cells")
    try:
        return pd.Series(values, dtype=dtype)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidGraspError(f"{where}: the cells do not fit dtype {dtype} ({exc})") from None


def _inferred_column(cells: list[str], where: str) -> pd.Series:
    import pandas as pd

    numbers = [
        None if c == "" else number_value(c, f"{where} row {row}") for row, c in enumerate(cells)
    ]
    if numbers and all(isinstance(v, int) and INT64_MIN <= v <= INT64_MAX for v in numbers):
        return pd.Series(numbers, dtype="int64")
    if all(v is not None or c == "" for v, c in zip(numbers, cells, strict=True)):
        return pd.Series([math.nan if c == "" else float(c) for c in cells], dtype="float64")
    return pd.Series([None if c == "" else c for c in cells])


def _dtypes(header: dict[str, Any] | None, where: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """The metadata and the column dtypes of a CSV table's metadata line."""
    from pandas.api.types import pandas_dtype

    if header is None:
        return {}, {}
    where = f"{where} line 1 (metadata)"
    metadata, dtypes = header.get("metadata", {}), header.get("dtypes", {})
    if not isinstance(metadata, dict) or not isinstance(dtypes, dict):
        raise InvalidGraspError(f"{where}: 'metadata' and 'dtypes' are JSON objects")
    out = {}
    for name, text in dtypes.items():
        try:
            out[name] = pandas_dtype(text)
        except (TypeError, ValueError):
            raise InvalidGraspError(
                f"{where}: column {bounded_repr(name)} has dtype {bounded_repr(text)}, "
                "which pandas does not know"
            ) from None
    return metadata, out


def _csv_frame(text: str, where: str) -> tuple[pd.DataFrame, dict[str, Any]]:
    import pandas as pd

    header, body = split_metadata(text, where)
    metadata, dtypes = _dtypes(header, where)
    try:
        lines = [cells for cells in csv_reader(body) if cells]
    except csv.Error as exc:
        raise InvalidGraspError(f"{where}: not a readable CSV table ({exc})") from exc
    if not lines:
        raise InvalidGraspError(f"{where}: the file is empty (no header row of column names)")
    names, rows = lines[0], lines[1:]
    check_unique(names, where)
    for row, cells in enumerate(rows):
        if len(cells) != len(names):
            raise InvalidGraspError(
                f"{where} row {row}: {len(cells)} cells for the header's {len(names)} columns"
            )
    columns = {}
    for j, name in enumerate(names):
        cells = [cells[j] for cells in rows]
        place = f"{where} column {bounded_repr(name)}"
        columns[name] = (
            _declared_column(cells, dtypes[name], place)
            if name in dtypes
            else _inferred_column(cells, place)
        )
    return pd.DataFrame(columns), metadata


def _parquet_frame(path: Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    table = parquet_table(path)
    raw = (table.schema.metadata or {}).get(PARQUET_METADATA_KEY)
    where = f"{path} metadata {PARQUET_METADATA_KEY.decode()!r}"
    metadata: Any = {}
    if raw is not None:
        metadata = parse_json(decode_text(raw, where), where)
        if not isinstance(metadata, dict):
            raise InvalidGraspError(f"{where}: a JSON object, got {type(metadata).__name__}")
    try:
        frame = table.to_pandas()
    except Exception as exc:  # (pyarrow's own errors: a column pandas cannot hold)
        raise InvalidGraspError(f"{path}: not a readable table ({exc})") from exc
    raw = (table.schema.metadata or {}).get(PARQUET_DTYPES_KEY)
    if raw is not None:
        where = f"{path} metadata {PARQUET_DTYPES_KEY.decode()!r}"
        _, dtypes = _dtypes({"dtypes": parse_json(decode_text(raw, where), where)}, str(path))
        for name, dtype in dtypes.items():
            if name in frame.columns and frame[name].dtype != dtype:
                try:
                    frame[name] = frame[name].astype(dtype)
                except (TypeError, ValueError, OverflowError) as exc:
                    raise InvalidGraspError(
                        f"{where}: column {bounded_repr(name)} is not of dtype {dtype} ({exc})"
                    ) from None
    return frame, metadata


def read_frame(path: str | Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """The table and the metadata of a ``.csv`` or ``.parquet`` file (see the module notes).

    Parameters
    ----------
    path : str or pathlib.Path
        A file written by :func:`write_frame`, or any CSV or Parquet table.

    Returns
    -------
    (pandas.DataFrame, dict)
        The columns (with a fresh ``RangeIndex``) and the metadata (``{}`` if the file has none).

    Raises
    ------
    InvalidGraspError
        For a file that cannot be read, naming it and the column, row or metadata key.
    """
    kind = _frame_format(path)
    p = input_file(path)
    if kind == "parquet":
        return _parquet_frame(p)
    return _csv_frame(decode_text(read_bytes(p), str(p)), str(p))


def numeric_columns(frame: pd.DataFrame, names: Sequence[str], where: str) -> FloatArray:
    """The columns ``names`` of ``frame`` as a float array, each checked to hold finite numbers.

    Raises
    ------
    InvalidGraspError
        Naming ``where`` and the missing columns, or the column and row of a cell that is not a
        finite number (text, a boolean, an empty cell, NaN or an infinity).
    """
    missing = [name for name in names if name not in frame.columns]
    if missing:
        raise InvalidGraspError(f"{where}: the table lacks the column(s) {', '.join(missing)}")
    out = np.empty((len(frame), len(names)))
    for j, name in enumerate(names):
        out[:, j] = _finite_column(frame[name], f"{where} column {name!r}")
    return out


def _cell_number(value: Any, where: str) -> float:
    """The number a cell holds (a number, or text spelling one), NaN for a missing value."""
    if _missing(value):
        return math.nan
    if isinstance(value, str):
        number = number_value(value, where)
        if number is not None:
            return float(value)
    elif isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    raise InvalidGraspError(f"{where}: {bounded_repr(value)} is not a number")


def _finite_column(column: pd.Series, where: str) -> FloatArray:
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    if is_numeric_dtype(column.dtype) and not is_bool_dtype(column.dtype):
        values: FloatArray = column.to_numpy(dtype=float, na_value=math.nan)
    else:
        values = np.array(
            [_cell_number(v, f"{where} row {row}") for row, v in enumerate(column.tolist())],
            dtype=float,
        )
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        value = "an empty cell" if math.isnan(values[bad[0]]) else str(values[bad[0]])
        raise InvalidGraspError(f"{where} row {bad[0]}: {value}, not a finite number")
    return values


__all__ = ["PARQUET_METADATA_KEY", "numeric_columns", "read_frame", "write_frame"]
