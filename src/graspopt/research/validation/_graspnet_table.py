r"""Validating GraspNet-1Billion scores: a table of GraspNet grasps with the score its evaluator gave.

A GraspNet table (``graspopt validate TABLE --convention graspnet``) is laid out as the
development table ``graspnet-dev.json``: a list of rows, each with

``id``
    the grasp's name (default: its row number);
``mesh``
    the object's file name; its **stem** names the object's files in the folder named like the
    table without its suffix: ``graspnet-dev/bunny.obj.gz`` and ``graspnet-dev/bunny.sdf.gz``
    for ``"mesh": "bunny.ply"`` in ``graspnet-dev.json`` (``.obj`` / ``.sdf`` uncompressed too);
``grasp``
    GraspNet's 17 floats in the object's frame;
``score``
    what GraspNet's ``get_grasp_score`` returned;
``contacts_found`` (optional)
    whether ``close_fingers`` found both contacts;
``sdf.np_random_seed`` (optional)
    the seed of ``np.random.seed`` set before GraspNet loaded the SDF.

Every row gets graspopt's exact-mesh score (``ours``: :mod:`._graspnet_audit`) and the model of
GraspNet's score (``tool_value``: :func:`graspopt.research.conventions.graspnet_scores`), both
computed for all the grasps of an object at once, and its verdict:

``match``
    the reported score equals graspopt's exact-mesh score, and both found contacts alike;
``explained``
    it does not, the model of GraspNet reproduces it (score and contacts found), and ``cause``
    names why the mesh differs (the causes of :mod:`._graspnet_audit`);
``unexplained``
    the model does not reproduce it (``message`` gives the model's numbers);
``unreadable``
    the row, or its object's files, cannot be read (``message`` says what).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import GraspOptError, InvalidGraspError
from ...io import read_records
from ...io._paths import file_path
from ..conventions._graspnet import (
    GRASP_FIELDS,
    GraspNetScores,
    as_dexnet_sdf,
    graspnet_grasp_array,
    graspnet_scores,
)
from ._causes import CAUSES
from ._graspnet_audit import MeshScores, audit_causes, graspnet_mesh, mesh_caster, mesh_scores
from ._report import Validation, _verdict

CONVENTION = "graspnet"
METHOD = "graspnet-sdf"
OBJECT_SUFFIXES = (".obj.gz", ".obj")
SDF_SUFFIXES = (".sdf.gz", ".sdf")


@dataclass(frozen=True)
class GraspNetRow:
    """One readable row of a GraspNet table."""

    index: int
    id: str
    stem: str
    grasp: np.ndarray
    score: float
    contacts_found: bool | None
    seed: int | None
    source: str


def read_graspnet_row(row: Mapping[str, Any], index: int) -> GraspNetRow:
    """A row of a GraspNet table, checked (an error names the row and the field)."""
    if not isinstance(row, Mapping):
        raise InvalidGraspError(
            f"row {index} must be a mapping of fields, got {type(row).__name__}"
        )
    name = str(row.get("id", index))
    where = f"row {index} (id {name!r})"
    missing = [k for k in ("mesh", "grasp", "score") if k not in row]
    if missing:
        raise InvalidGraspError(f"{where}: missing field(s) {', '.join(map(repr, missing))}")
    mesh = row["mesh"]
    if not isinstance(mesh, str) or not mesh.strip() or "/" in mesh or "\\" in mesh:
        raise InvalidGraspError(f"{where}: mesh must be a file name, got {mesh!r}")
    grasp = graspnet_grasp_array(row["grasp"], f"{where} grasp")[0]
    score = row["score"]
    if isinstance(score, bool) or not isinstance(score, (int, float)) or not math.isfinite(score):
        raise InvalidGraspError(f"{where}: score must be a finite number, got {score!r}")
    found = row.get("contacts_found")
    if found is not None and not isinstance(found, bool):
        raise InvalidGraspError(f"{where}: contacts_found must be true or false, got {found!r}")
    seed = row.get("sdf", {}).get("np_random_seed") if isinstance(row.get("sdf"), dict) else None
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise InvalidGraspError(f"{where}: sdf.np_random_seed must be a whole number >= 0")
    stem = mesh.strip().split(".")[0]
    source = str(row.get("source", "")).strip().lower()
    return GraspNetRow(index, name, stem, grasp, float(score), found, seed, source)


def object_files(folder: Path, stem: str) -> tuple[Path, Path]:
    """The OBJ and SDF files of ``stem`` in ``folder`` (an error names what is missing)."""
    found = []
    for suffixes, what in ((OBJECT_SUFFIXES, "OBJ"), (SDF_SUFFIXES, "SDF")):
        paths = [folder / f"{stem}{s}" for s in suffixes]
        present = [p for p in paths if p.is_file()]
        if not present:
            raise InvalidGraspError(
                f"object {stem!r}: no {what} file ({' or '.join(str(p) for p in paths)})"
            )
        found.append(present[0])
    return found[0], found[1]


def _unreadable(index: int, name: str, source: str, message: str) -> Validation:
    return Validation(
        id=name,
        row=index,
        source=source,
        convention=CONVENTION,
        norm="",
        reported=math.nan,
        status="unreadable",
        verdict="unreadable",
        message=message,
        method=METHOD,
    )


def _verdicts(
    rows: Sequence[GraspNetRow],
    model: GraspNetScores,
    mesh: MeshScores,
    causes: list[str],
    seconds: float,
) -> list[Validation]:
    out = []
    for k, row in enumerate(rows):
        tool, ours = float(model.scores[k]), float(mesh.scores[k])
        tool_found, mesh_found = bool(model.contacts_found[k]), bool(mesh.hit[k].all())
        wanted = row.contacts_found
        mesh_ok = ours == row.score and (wanted is None or mesh_found == wanted)
        tool_ok = tool == row.score and (wanted is None or tool_found == wanted)
        cause = verdict = explanation = message = ""
        if mesh_ok:
            status, verdict = "match", "agree"
        elif tool_ok:
            status, cause = "explained", causes[k]
            verdict = _verdict(cause)
            explanation = "; ".join(CAUSES[c].description for c in cause.split("+") if c in CAUSES)
        else:
            status = verdict = "unexplained"
            message = (
                f"the model of GraspNet gives {tool:g} (contacts found: {tool_found}), the "
                f"mesh {ours:g} (contacts found: {mesh_found})"
            )
        out.append(
            Validation(
                id=row.id,
                row=row.index,
                source=row.source,
                convention=CONVENTION,
                norm="",
                reported=row.score,
                ours=ours,
                tool_value=tool,
                explained_value=tool if status == "explained" else math.nan,
                force_closure=ours > 0,
                status=status,
                cause=cause,
                verdict=verdict,
                explanation=explanation,
                message=message,
                method=METHOD,
                seconds=seconds,
                causes=tuple(cause.split("+")) if cause else (),
            )
        )
    return out


def _object_verdicts(
    folder: Path, stem: str, seed: int | None, rows: list[GraspNetRow]
) -> list[Validation]:
    start = time.perf_counter()
    try:
        obj_path, sdf_path = object_files(folder, stem)
        sdf = as_dexnet_sdf(sdf_path, seed)
        obj = graspnet_mesh(obj_path, name=stem)
        model = graspnet_scores(sdf, np.array([r.grasp for r in rows]))
        mesh = mesh_scores(obj, mesh_caster(obj), model)
    except GraspOptError as exc:
        return [_unreadable(r.index, r.id, r.source, str(exc)) for r in rows]
    causes = audit_causes(model, mesh, sdf.dx)
    seconds = (time.perf_counter() - start) / len(rows)
    return _verdicts(rows, model, mesh, causes, seconds)


def validate_graspnet(
    table: str | Path | Sequence[Mapping[str, Any]], folder: str | Path | None = None
) -> list[Validation]:
    """Validate every row of a GraspNet table (see the module docstring), in table order.

    Parameters
    ----------
    table : str, path-like or sequence of mappings
        The table file (JSON, CSV or Parquet), or its rows.
    folder : str or path-like, optional
        The folder of the objects' files; default the table's path without its suffix (required
        when ``table`` is rows).

    Raises
    ------
    InvalidGraspError
        If the table cannot be read at all, or ``folder`` is missing for rows.
    """
    records: list[Any]
    if isinstance(table, (str, Path)):
        path = file_path(table)
        records = list(read_records(path))
        where = file_path(folder) if folder is not None else path.with_suffix("")
    else:
        if folder is None:
            raise InvalidGraspError("folder is required when the table is given as rows")
        if isinstance(table, (str, bytes, Mapping)) or not isinstance(table, Sequence):
            raise InvalidGraspError(
                f"table must be a file path or a list of rows, got {type(table).__name__}"
            )
        records, where = list(table), file_path(folder)
    results: dict[int, Validation] = {}
    groups: dict[tuple[str, int | None], list[GraspNetRow]] = {}
    for index, record in enumerate(records):
        try:
            row = read_graspnet_row(record, index)
        except GraspOptError as exc:
            name = str(record.get("id", index)) if isinstance(record, Mapping) else str(index)
            results[index] = _unreadable(index, name, "", str(exc))
            continue
        groups.setdefault((row.stem, row.seed), []).append(row)
    for (stem, seed), rows in groups.items():
        for v in _object_verdicts(where, stem, seed, rows):
            results[v.row] = v
    return [results[k] for k in sorted(results)]


__all__ = [
    "CONVENTION",
    "GRASP_FIELDS",
    "GraspNetRow",
    "object_files",
    "read_graspnet_row",
    "validate_graspnet",
]
