"""Reading and writing validation tables: one :class:`Record` per row, readable or not.

Files are read with :func:`graspopt.io.read_records` (JSON, CSV with JSON array cells, Parquet;
UTF-8 or UTF-16 text) and cells with :func:`graspopt.io.cell_value`. Field names are matched
case-insensitively, the tools' own names (:data:`~._fields.ALIASES`) are accepted, a field the
schema does not know is kept in :attr:`Record.extra`, and a row that cannot be read gets its
:attr:`Record.error` instead of stopping the table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...errors import GraspOptError, InvalidGraspError
from ...io import cell_value, read_records, write_records
from ._fields import ALIASES, CONFIG_FIELDS, FIELDS, REQUIRED


@dataclass(frozen=True, eq=False)
class Record:
    """One row of a validation table.

    Attributes
    ----------
    index : int
        The row's position in the file (0-based).
    id : str
    source : str
        The tool that computed ``reported`` (lower case; empty when not stated).
    reported : float
        The reported Q (NaN when the row has none).
    fields : dict
        The schema fields of the row under their schema names, as data (numbers and lists).
    extra : dict
        Fields the schema does not know, kept as read.
    aliases : dict
        The tools' names used in the row, and the schema field each was read as.
    error : str or None
        Why the row cannot be read (then nothing else is evaluated for it).
    """

    index: int
    id: str
    source: str = ""
    reported: float = math.nan
    fields: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)
    aliases: dict[str, str] = field(default_factory=dict)
    error: str | None = None

    @classmethod
    def from_mapping(
        cls, row: Mapping[str, Any], index: int = 0, *, reported_required: bool = True
    ) -> Record:
        """Read one row; a problem becomes :attr:`error`, never an exception."""
        name = str(row.get("id", index))
        where = f"row {index} (id {name!r})"
        try:
            fields, extra, aliases = _split(row, where)
        except GraspOptError as exc:
            return cls(index, name, error=str(exc))
        name = str(fields.pop("id", name))
        source = str(fields.get("source", "")).strip().lower()
        reported = math.nan
        problems = [f"missing required field {k!r}" for k in REQUIRED if k not in fields]
        if "reported_q" in fields:
            value = fields.pop("reported_q")
            try:
                reported = float(value)
            except (TypeError, ValueError):
                problems.append(f"reported_q is not a number: {value!r}")
            else:
                if math.isnan(reported):
                    problems.append("reported_q is NaN")
        elif reported_required:
            problems.append("missing required field 'reported_q'")
        method = str(fields.pop("quality_method", "ferrari_canny_L1"))
        if method.lower() != "ferrari_canny_l1":
            problems.append(
                f"quality_method {method!r}: only Dex-Net's ferrari_canny_L1 is modelled"
            )
        return cls(
            index,
            name,
            source,
            reported,
            fields,
            extra,
            aliases,
            f"{where}: {'; '.join(problems)}" if problems else None,
        )

    def to_mapping(self) -> dict[str, Any]:
        """The row as written: ``id``, the schema fields, ``reported_q`` and the extra fields."""
        out: dict[str, Any] = {"id": self.id, **self.fields}
        if not math.isnan(self.reported):
            out["reported_q"] = self.reported
        out.update(self.extra)
        return out


def _split(
    row: Mapping[str, Any], where: str
) -> tuple[dict[str, Any], dict[str, Any], dict[str, str]]:
    """Schema fields (aliases resolved, cells parsed), unknown fields, and the aliases used."""
    fields: dict[str, Any] = {}
    extra: dict[str, Any] = {}
    aliases: dict[str, str] = {}
    origin: dict[str, str] = {}
    for key, raw in row.items():
        if key == "__extra__":
            extra["__extra__"] = raw
            continue
        lower = str(key).strip().lower()
        name = lower if lower in FIELDS or lower in CONFIG_FIELDS else ALIASES.get(lower)
        if name is None:
            extra[str(key)] = raw
            continue
        value = cell_value(raw, f"{where} {key}")
        if name in fields and fields[name] != value:
            raise InvalidGraspError(
                f"{where}: {origin[name]!r} and {key!r} both give {name}, with different values"
            )
        fields[name] = value
        origin[name] = str(key)
        if lower != name:
            aliases[str(key)] = name
    return fields, extra, aliases


def read_table(path: str | Path, *, reported_required: bool = True) -> list[Record]:
    """The rows of a validation table (``.json``, ``.csv`` or ``.parquet``), readable or not.

    A file that cannot be read at all (missing, not JSON/CSV, not a list of rows) raises
    :class:`~graspopt.InvalidGraspError`; a bad row is returned with its :attr:`Record.error`.
    """
    return [
        Record.from_mapping(row, k, reported_required=reported_required)
        for k, row in enumerate(read_records(path))
    ]


def write_table(records: Sequence[Record], path: str | Path) -> Path:
    """Write records as a validation table (the format from the suffix)."""
    return write_records([r.to_mapping() for r in records], path)


__all__ = ["Record", "read_table", "write_table"]
