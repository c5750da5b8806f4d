"""Reading and writing validation tables: one :class:`Record` per grasp with a reported Q.

The schema is in the docstring of :mod:`graspopt.research.validation`.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...core.arrays import FloatArray
from ...errors import InvalidGraspError
from ..conventions import TORQUE_CONVENTIONS

REQUIRED = ("points", "normals", "mu", "reported_q")
OPTIONAL = (
    "id",
    "source",
    "norm",
    "edges",
    "normals_point",
    "torque",
    "lam",
    "torque_scaling",
    "max_radius",
    "vertices",
    "center",
    "cosine_weighted",
    "cosine",
    "approach",
)


# -- records ------------------------------------------------------------------------------------


def _array(value: Any, where: str, *, ndim: int | None = None) -> FloatArray | None:
    if value is None or (isinstance(value, str) and value.strip() == ""):
        return None
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError as exc:
            raise InvalidGraspError(f"{where}: not a number or JSON array: {value!r}") from exc
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidGraspError(f"{where}: not numeric: {value!r}") from exc
    if ndim is not None and arr.ndim != ndim:
        raise InvalidGraspError(f"{where}: expected {ndim}-D data, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidGraspError(f"{where}: contains NaN or inf")
    return arr


def _number(value: Any, where: str) -> float | None:
    arr = _array(value, where)
    if arr is None:
        return None
    if arr.size != 1:
        raise InvalidGraspError(f"{where}: expected one number, got {arr.tolist()}")
    return float(arr.reshape(-1)[0])


def _flag(value: Any, where: str) -> bool | None:
    if value is None or (isinstance(value, str) and value.strip() == ""):
        return None
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("1", "true", "yes"):
        return True
    if text in ("0", "false", "no"):
        return False
    raise InvalidGraspError(f"{where}: expected true or false, got {value!r}")


def _text(value: Any) -> str | None:
    if value is None or (isinstance(value, str) and value.strip() == ""):
        return None
    return str(value).strip()


@dataclass(frozen=True, eq=False)
class Record:
    """One grasp of a validation table, with the Q another tool reported (see the module schema)."""

    id: str
    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    reported: float
    source: str = "unknown"
    norm: str = "l1"
    edges: int | None = None
    torque: str | None = None
    lam: float | None = None
    torque_scaling: float | None = None
    max_radius: float | None = None
    vertices: FloatArray | None = None
    center: FloatArray | None = None
    cosine_weighted: bool | None = None
    cosine: FloatArray | None = None
    approach: FloatArray | None = None

    @classmethod
    def from_mapping(
        cls, row: Mapping[str, Any], index: int = 0, *, reported_required: bool = True
    ) -> Record:
        """Parse one row (a dict from JSON or CSV); errors name the row and the field.

        With ``reported_required=False`` (grasp files for studies) ``reported_q`` may be absent
        and is then NaN.
        """
        name = _text(row.get("id")) or str(index)
        where = f"row {index} (id {name!r})"
        unknown = sorted(set(row) - set(REQUIRED) - set(OPTIONAL))
        if unknown:
            raise InvalidGraspError(
                f"{where}: unknown field(s) {', '.join(unknown)}; "
                f"the schema has {', '.join(REQUIRED + OPTIONAL)}"
            )
        required = REQUIRED if reported_required else REQUIRED[:-1]
        missing = [k for k in required if _text(row.get(k)) is None and row.get(k) is None]
        if missing:
            raise InvalidGraspError(f"{where}: missing required field(s) {', '.join(missing)}")
        points = _array(row["points"], f"{where} points", ndim=2)
        normals = _array(row["normals"], f"{where} normals", ndim=2)
        mu = _array(row["mu"], f"{where} mu")
        reported = _number(row.get("reported_q"), f"{where} reported_q")
        reported = math.nan if reported is None and not reported_required else reported
        assert points is not None and normals is not None and mu is not None
        assert reported is not None
        if points.shape != normals.shape:
            raise InvalidGraspError(
                f"{where}: points {points.shape} and normals {normals.shape} differ in shape"
            )
        direction = (_text(row.get("normals_point")) or "in").lower()
        if direction not in ("in", "out"):
            raise InvalidGraspError(f"{where} normals_point: 'in' or 'out', got {direction!r}")
        if direction == "out":
            normals = -normals
        norm = (_text(row.get("norm")) or "l1").lower()
        if norm not in ("l1", "linf"):
            raise InvalidGraspError(f"{where} norm: 'l1' or 'linf', got {norm!r}")
        torque = _text(row.get("torque"))
        if torque is not None and torque not in TORQUE_CONVENTIONS:
            raise InvalidGraspError(
                f"{where} torque: one of {', '.join(TORQUE_CONVENTIONS)}, got {torque!r}"
            )
        edges = _number(row.get("edges"), f"{where} edges")
        if edges is not None and (edges != int(edges) or edges < 1):
            raise InvalidGraspError(f"{where} edges: a positive integer, got {edges}")
        return cls(
            id=name,
            points=points,
            normals=normals,
            mu=np.broadcast_to(mu.reshape(-1) if mu.ndim else mu, (points.shape[0],)).copy(),
            reported=reported,
            source=(_text(row.get("source")) or "unknown").lower(),
            norm=norm,
            edges=None if edges is None else int(edges),
            torque=torque,
            lam=_number(row.get("lam"), f"{where} lam"),
            torque_scaling=_number(row.get("torque_scaling"), f"{where} torque_scaling"),
            max_radius=_number(row.get("max_radius"), f"{where} max_radius"),
            vertices=_array(row.get("vertices"), f"{where} vertices", ndim=2),
            center=_array(row.get("center"), f"{where} center", ndim=1),
            cosine_weighted=_flag(row.get("cosine_weighted"), f"{where} cosine_weighted"),
            cosine=_array(row.get("cosine"), f"{where} cosine", ndim=1),
            approach=_array(row.get("approach"), f"{where} approach", ndim=2),
        )

    def to_mapping(self) -> dict[str, Any]:
        """The record as a JSON-ready dict (the inverse of :meth:`from_mapping`)."""
        out: dict[str, Any] = {"id": self.id, "source": self.source, "reported_q": self.reported}
        for key in ("points", "normals", "mu", "vertices", "center", "cosine", "approach"):
            value = getattr(self, key)
            if value is not None:
                out[key] = np.asarray(value).tolist()
        for key in ("norm", "edges", "torque", "lam", "torque_scaling", "max_radius"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        if self.cosine_weighted is not None:
            out["cosine_weighted"] = self.cosine_weighted
        return out


def read_table(path: str | Path, *, reported_required: bool = True) -> list[Record]:
    """Read a validation table (``.json`` or ``.csv``; see the module docstring for the schema)."""
    p = Path(path)
    if not p.is_file():
        raise InvalidGraspError(f"validation table {str(p)!r} does not exist")
    suffix = p.suffix.lower()
    if suffix == ".json":
        try:
            data = json.loads(p.read_text())
        except json.JSONDecodeError as exc:
            raise InvalidGraspError(f"{p}: not valid JSON: {exc}") from exc
        rows = data.get("grasps") if isinstance(data, dict) else data
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise InvalidGraspError(f"{p}: expected a list of grasp objects or {{'grasps': [...]}}")
    elif suffix == ".csv":
        with p.open(newline="") as handle:
            rows = list(csv.DictReader(handle))
    else:
        raise InvalidGraspError(f"{p}: a validation table is .csv or .json, not {suffix or 'none'}")
    if not rows:
        raise InvalidGraspError(f"{p}: the table has no grasps")
    return [
        Record.from_mapping(row, k, reported_required=reported_required)
        for k, row in enumerate(rows)
    ]


def write_table(records: Sequence[Record], path: str | Path) -> None:
    """Write records as a ``.json`` or ``.csv`` validation table."""
    p = Path(path)
    maps = [r.to_mapping() for r in records]
    if p.suffix.lower() == ".json":
        p.write_text(json.dumps(maps, indent=1) + "\n")
        return
    keys = [k for k in ("id", "source", *REQUIRED, *OPTIONAL) if any(k in m for m in maps)]
    keys = list(dict.fromkeys(keys))
    with p.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        for m in maps:
            writer.writerow(
                {k: json.dumps(v) if isinstance(v, (list, bool)) else v for k, v in m.items()}
            )
