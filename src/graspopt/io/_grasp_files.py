"""Grasps on disk: :func:`read_grasps` and :func:`write_grasps` in graspopt's own schema.

One record per grasp, with the fields of :meth:`graspopt.Grasp.to_dict` (``points`` and
``normals`` required; ``mu``, ``contact``, ``cone``, ``edges``, ``lam``, ``center``, ``torsion``,
``tangent`` optional) and an optional ``id``. ``normals_point: "out"`` flips outward normals. The
schema is a subset of the validation-table schema of :mod:`graspopt.research.validation`, so a
file written here can also be validated, studied and scored from the shell (``graspopt quality``).

Examples
--------
>>> import tempfile, pathlib
>>> from graspopt import Grasp
>>> g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
>>> path = pathlib.Path(tempfile.mkdtemp()) / "grasps.json"
>>> _ = write_grasps([g], path, ids=["pinch"])
>>> table = read_grasps(path)
>>> table.ids, table.grasps[0].mu.tolist()
(['pinch'], [0.5, 0.5])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..core._arrays import bounded_repr, id_strings
from ..core._grasp import GRASP_FIELDS, Grasp, as_grasp
from ..errors import GraspOptError, InvalidGraspError
from ._rows import EXTRA_CELLS, cell_value, read_records, write_records

ROW_FIELDS = ("id", "normals_point", *GRASP_FIELDS)
"""The fields a grasp record may have."""


@dataclass(frozen=True)
class GraspTable:
    """The grasps of a file, and what could not be read.

    ``grasps[k]`` is the grasp of record ``rows[k]`` with id ``ids[k]``; ``errors`` maps the index
    of a record that could not be read to the reason (and ``error_ids`` to its id: its ``id``
    field, else its index), and ``ignored`` lists fields not in the schema (kept in ``extra``,
    per readable record).
    """

    ids: list[str]
    grasps: list[Grasp]
    rows: list[int]
    extra: list[dict[str, Any]] = field(default_factory=list)
    errors: dict[int, str] = field(default_factory=dict)
    ignored: tuple[str, ...] = ()
    error_ids: dict[int, str] = field(default_factory=dict)


def grasp_from_record(record: Mapping[str, Any], where: str = "record") -> Grasp:
    """The grasp of one record (schema fields only; a bad value raises, naming ``where``)."""
    where = where if isinstance(where, str) else bounded_repr(where)
    if not isinstance(record, Mapping):
        raise InvalidGraspError(
            f"{where}: a record is a mapping of fields, got {type(record).__name__}"
        )
    if EXTRA_CELLS in record:
        extra = record[EXTRA_CELLS]
        count = len(extra) if isinstance(extra, list) else 1
        raise InvalidGraspError(
            f"{where}: {count} more cell(s) than the header has columns (a stray comma?)"
        )
    data = {k: cell_value(v, f"{where} {k}") for k, v in record.items() if k in GRASP_FIELDS}
    direction = cell_value(record.get("normals_point", "in"), where)
    if not isinstance(direction, str) or direction.lower() not in ("in", "out"):
        raise InvalidGraspError(
            f"{where} normals_point: 'in' or 'out', got {bounded_repr(direction)}"
        )
    direction = direction.lower()
    try:
        grasp = Grasp.from_dict(data)
    except InvalidGraspError as exc:
        raise InvalidGraspError(f"{where}: {exc}") from exc
    return grasp.replace(normals=-grasp.normals) if direction == "out" else grasp


def read_grasps(path: str | Path) -> GraspTable:
    """Every grasp of a ``.json``, ``.csv`` or ``.parquet`` file.

    A bad record is reported in :attr:`GraspTable.errors` and the others are still read.
    """
    records = read_records(path)
    table = GraspTable([], [], [])
    ignored: set[str] = set()
    for k, record in enumerate(records):
        name = str(record.get("id", k))
        try:
            grasp = grasp_from_record(record, f"{path} record {k} (id {name!r})")
        except GraspOptError as exc:
            table.errors[k] = str(exc)
            table.error_ids[k] = name
            continue
        extra = {key: v for key, v in record.items() if key not in ROW_FIELDS}
        ignored.update(extra)
        table.ids.append(name)
        table.grasps.append(grasp)
        table.rows.append(k)
        table.extra.append(extra)
    return replace(table, ignored=tuple(sorted(ignored)))


def write_grasps(
    grasps: Sequence[Grasp], path: str | Path, *, ids: Sequence[str] | None = None
) -> Path:
    """Write grasps (with ``ids``, default their index) as ``.json``, ``.csv`` or ``.parquet``."""
    if isinstance(grasps, Grasp) or not isinstance(grasps, Sequence):
        raise InvalidGraspError(
            f"grasps must be a list of graspopt.Grasp, got {type(grasps).__name__}"
        )
    grasps = [as_grasp(g) for g in grasps]
    names = [str(k) for k in range(len(grasps))] if ids is None else id_strings(ids, len(grasps))
    records = [{"id": name, **g.to_dict()} for name, g in zip(names, grasps, strict=True)]
    return write_records(records, path)


__all__ = ["ROW_FIELDS", "GraspTable", "grasp_from_record", "read_grasps", "write_grasps"]
