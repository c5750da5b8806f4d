r"""Validate Q values that hull-based tools reported, and explain the mismatches.

A *validation table* holds grasps with the quality some other tool computed for them. For every
grasp, :func:`validate` computes graspopt's exact value under the conventions the row declares,
compares, and when they differ tries the usual culprits one at a time (then in pairs), keeping the
ones that reproduce the reported number:

* the torque scaling convention (raw torque, ÷ maxRadius, × torque_scaling, λ),
* the 0 missing from the L∞ sum (each finger pushing exactly 1 instead of at most 1),
* the number of friction-cone edges,
* cosine-weighted edges (Dex-Net) or not,
* the sign convention for a grasp that is not force closure (−1, 0 or a negative signed distance),
* the norm (Q1 and Q∞ swapped) and the torque reference point.

Table schema
------------
A JSON file holds a list of objects (or ``{"grasps": [...]}``); a CSV file one row per grasp, with
array-valued cells written as JSON (``"[[1, 0, 0], [-1, 0, 0]]"``) and empty cells for missing
values. Fields:

================  ========  ===============================================================
field             required  meaning
================  ========  ===============================================================
``reported_q``    yes       the Q the other tool gave
``points``        yes       contact points, (n, 2) or (n, 3)
``normals``       yes       contact normals, same shape
``mu``            yes       friction, a number or one per contact
``id``                      grasp name (default: the row number)
``source``                  the tool: ``graspit``, ``dexnet``, ``graspopt`` or any name; a
                            known tool sets the defaults of the convention fields below
``norm``                    ``l1`` (default) or ``linf``
``edges``                   friction-pyramid edges (default: the tool's, else 8)
``normals_point``           ``in`` (default) or ``out`` (Dex-Net stores outward normals)
``torque``                  ``lambda``, ``max_radius``, ``scaling`` or ``none`` (see
                            :mod:`graspopt.conventions`; default: the tool's, else
                            ``lambda`` if ``lam`` is given, else ``none``)
``lam``                     torque weight λ for ``torque = lambda``
``torque_scaling``          Dex-Net's factor for ``torque = scaling``
``max_radius``              GraspIt!'s maxRadius; else computed from ``vertices``
``vertices``                the object's vertices (for maxRadius)
``center``                  torque reference point (the centre of gravity; default origin)
``cosine_weighted``         ``true``/``false`` (default: the tool's)
``cosine``                  per-contact cosine factors; else from ``approach``
``approach``                per-contact closing directions (default for two contacts: the
                            axis between them)
================  ========  ===============================================================

Examples
--------
>>> from graspopt.validate import Record, validate_record
>>> rec = Record.from_mapping({"points": [[1, 0], [-1, 0]], "normals": [[-1, 0], [1, 0]],
...                            "mu": 0.5, "reported_q": 0.3333333, "lam": 1.0})
>>> v = validate_record(rec, method="hull")
>>> v.status, round(v.ours, 6)
('match', 0.333333)
"""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .contacts import FloatArray
from .conventions import (
    CONVENTIONS,
    TORQUE_CONVENTIONS,
    Convention,
    ScaledL1,
    build,
    get_convention,
    torque_lambda,
)
from .errors import GraspOptError, InvalidGraspError, ProblemTooLargeError
from .forcesets import L1, ForceSet
from .grasp import Grasp, characteristic_length
from .parallel import parallel_map
from .quality.hull import HULL_POINT_LIMIT, hull_points, minkowski_points, nearest_facet
from .wrench import primitive_wrenches

RTOL = 1e-6
"""Default relative tolerance for a reported value to match ours (tools print ~6-7 digits)."""
ATOL = 1e-9
"""Default absolute tolerance (for values near 0)."""

EDGE_CANDIDATES = (3, 4, 5, 6, 8, 10, 12, 16, 20, 32)
"""Pyramid edge counts tried when looking for the cause of a mismatch."""

HYPOTHESIS_POINT_LIMIT = 3_000
"""Largest hull point set tried while testing a hypothesis (the hull reference and the 0-less
L∞ sum grow as (m+1)^n; a hypothesis too large to test is skipped, never an error)."""

NON_CLOSURE_VALUES = (-1.0, 0.0)
"""Values tools report for a grasp that is not force closure (besides a signed distance)."""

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


# -- settings: one way of computing Q -----------------------------------------------------------


@dataclass(frozen=True)
class Settings:
    """The choices that turn a record into a number (the record's, or a hypothesis about them)."""

    norm: str
    edges: int
    lam: float
    cosine_weighted: bool
    center: tuple[float, ...] | None
    include_zero: bool = True
    non_closure: float | str = 0.0  # a number, or "signed" for the signed facet distance
    lam_label: str = ""


def _preset(record: Record, convention: str | Convention | None) -> Convention:
    if convention is not None:
        return get_convention(convention)
    key = record.source.replace("-", "").replace("!", "")
    return CONVENTIONS.get(key, CONVENTIONS["graspopt"])


def _torque_kind(record: Record, conv: Convention, forced: bool) -> str:
    if record.torque is not None and not forced:
        return record.torque
    if conv.name == "graspopt" and not forced:
        return "lambda" if record.lam is not None else "none"
    return conv.torque


def _lam_for(record: Record, torque: str) -> float:
    return torque_lambda(
        torque,
        lam=record.lam,
        torque_scaling=record.torque_scaling,
        max_radius=record.max_radius,
        vertices=record.vertices,
        points=record.points,
        center=record.center,
    )


def declared_settings(record: Record, convention: str | Convention | None = None) -> Settings:
    """The settings the record declares, with a preset's defaults (``convention`` overrides)."""
    conv = _preset(record, convention)
    forced = convention is not None
    torque = _torque_kind(record, conv, forced)
    edges = conv.edges if (forced and conv.edges is not None) else record.edges
    if edges is None:
        edges = conv.edges if conv.edges is not None else 8
    cosine = (
        conv.cosine_weighted
        if (forced or record.cosine_weighted is None)
        else bool(record.cosine_weighted)
    )
    return Settings(
        norm=record.norm,
        edges=int(edges),
        lam=_lam_for(record, torque),
        cosine_weighted=cosine,
        center=None if record.center is None else tuple(float(v) for v in record.center),
        non_closure=conv.non_closure,
        lam_label=torque,
    )


# -- computing a value under some settings ------------------------------------------------------


def default_method() -> str:
    """``"exact"`` when graspopt has it, else the ``"hull"`` reference."""
    from .quality import METHODS

    return "exact" if "exact" in METHODS else "hull"


def grasp_and_force_set(record: Record, s: Settings) -> tuple[Grasp, ForceSet]:
    """The graspopt grasp and force set for a record under settings ``s``."""
    return build(
        record.points,
        record.normals,
        record.mu,
        convention=Convention(
            "custom", torque="lambda", edges=s.edges, cosine_weighted=s.cosine_weighted
        ),
        norm=s.norm,
        lam=s.lam,
        center=s.center,
        approach=record.approach,
        cosine=record.cosine,
    )


def _reference_points(
    grasp: Grasp, force_set: ForceSet, include_zero: bool, limit: int = HULL_POINT_LIMIT
) -> FloatArray:
    """Points whose hull is the wrench set (or the L∞ sum without the 0s)."""
    w = primitive_wrenches(grasp)
    p = w.shape[2]
    zero = np.zeros((1 if include_zero else 0, p))
    if isinstance(force_set, ScaledL1):
        c = np.asarray(force_set.factors)[:, None, None]
        return np.vstack([zero, (c * w).reshape(-1, p)])
    if isinstance(force_set, L1):
        return np.vstack([zero, w.reshape(-1, p)])
    if include_zero:
        return hull_points(force_set, w, limit)
    limits = force_set.contact_limits(grasp.n_contacts)
    if limits is None:
        raise InvalidGraspError("the 0-less sum is defined for per-contact (L∞) bounds only")
    return minkowski_points([b * wi for b, wi in zip(limits, w, strict=True)], limit)


def signed_distance(record: Record, s: Settings, limit: int = HULL_POINT_LIMIT) -> float:
    """Signed distance from the origin to the nearest facet (negative when it is outside)."""
    grasp, force_set = grasp_and_force_set(record, s)
    q, _, _ = nearest_facet(_reference_points(grasp, force_set, s.include_zero, limit))
    return float(q)


def graspopt_value(
    record: Record, s: Settings, method: str | None = None, limit: int = HULL_POINT_LIMIT
) -> tuple[float, bool]:
    """graspopt's Q (0 if not force closure) and whether the grasp is force closure.

    ``limit`` bounds the hull reference's point sets (it refuses larger problems).
    """
    from .quality import quality

    grasp, force_set = grasp_and_force_set(record, s)
    method = method or default_method()
    if method == "hull" and isinstance(force_set, ScaledL1):
        q, _, _ = nearest_facet(_reference_points(grasp, force_set, True, limit))
        return max(q, 0.0), q > 0
    options: dict[str, Any] = {"limit": limit} if method == "hull" else {}
    result = quality(grasp, force_set, method=method, **options)
    return float(result.value), bool(result.force_closure)


def tool_value(
    record: Record, s: Settings, method: str | None = None, limit: int = HULL_POINT_LIMIT
) -> float:
    """The number a tool following settings ``s`` would report."""
    if not s.include_zero:
        return signed_distance(record, s, limit)
    q, closure = graspopt_value(record, s, method, limit)
    if closure:
        return q
    if s.non_closure == "signed":
        return signed_distance(record, s, limit)
    return float(s.non_closure)


# -- hypotheses ---------------------------------------------------------------------------------

Hypothesis = tuple[str, str, dict[str, Any]]
"""(kind, description, the settings fields it changes)."""


def _close(a: float, b: float, rtol: float, atol: float) -> bool:
    return math.isclose(a, b, rel_tol=rtol, abs_tol=atol)


def _torque_hypotheses(record: Record, s: Settings) -> list[Hypothesis]:
    options: list[tuple[str, float]] = [("the raw torque (λ = 1)", 1.0)]
    size = characteristic_length(record.points, record.center)
    options.append((f"torque ÷ the largest contact distance {size:.4g}", 1.0 / size**2))
    if record.vertices is not None:
        rho = characteristic_length(record.vertices, record.center)
        options.append((f"torque ÷ maxRadius {rho:.4g} (GraspIt!)", 1.0 / rho**2))
    if record.max_radius is not None:
        options.append(
            (f"torque ÷ max_radius {record.max_radius:.4g} (GraspIt!)", 1 / record.max_radius**2)
        )
    if record.torque_scaling is not None:
        t = record.torque_scaling
        options.append((f"torque × torque_scaling {t:.4g} (Dex-Net)", t**2))
        options.append((f"torque ÷ torque_scaling {t:.4g}", 1.0 / t**2))
    if record.lam is not None:
        options.append((f"λ = {record.lam:.4g} as given", record.lam))
        options.append((f"torque × λ = {record.lam:.4g} instead of × √λ", record.lam**2))
    hyps: list[Hypothesis] = []
    for text, lam in options:
        if not _close(lam, s.lam, 1e-12, 0.0):
            hyps.append(("torque", f"torque scaling convention: {text}", {"lam": lam}))
    return hyps


def hypotheses(record: Record, s: Settings) -> list[Hypothesis]:
    """Every single change of convention worth trying for a record under settings ``s``."""
    hyps = _torque_hypotheses(record, s)
    if s.norm == "linf" and s.include_zero:
        hyps.append(
            (
                "zero",
                "the 0 is missing from the L∞ sum (each finger pushing exactly 1, not at most 1)",
                {"include_zero": False},
            )
        )
    if record.points.shape[1] == 3:
        for m in EDGE_CANDIDATES:
            if m != s.edges:
                hyps.append(
                    (
                        "edges",
                        f"number of cone edges: {m} instead of {s.edges}",
                        {"edges": m},
                    )
                )
    can_cosine = record.cosine is not None or record.approach is not None
    can_cosine = can_cosine or record.points.shape[0] == 2
    if s.cosine_weighted:
        hyps.append(("cosine", "edges not cosine-weighted", {"cosine_weighted": False}))
    elif can_cosine:
        hyps.append(
            (
                "cosine",
                "cosine-weighted edges (Dex-Net's normal_force_magnitude)",
                {"cosine_weighted": True},
            )
        )
    other = "linf" if s.norm == "l1" else "l1"
    hyps.append(("norm", f"the norm: {other} instead of {s.norm}", {"norm": other}))
    if s.center is not None and any(s.center):
        hyps.append(("center", "torques taken about the origin", {"center": None}))
    elif record.vertices is not None:
        c = tuple(float(v) for v in np.mean(record.vertices, axis=0))
        hyps.append(
            (
                "center",
                "torques about the vertices' mean",
                {"center": c},
            )
        )
    return hyps


def _non_closure_causes(record: Record, s: Settings, rtol: float, atol: float) -> list[str]:
    causes = []
    for value in NON_CLOSURE_VALUES:
        if value != 0.0 and _close(record.reported, value, rtol, atol):
            causes.append(
                f"not force closure: the tool reports {value:g} where graspopt reports 0 "
                "(a sign convention, not a disagreement)"
            )
    if record.reported < 0 and not causes:
        d = signed_distance(record, replace(s, include_zero=False))
        if _close(record.reported, d, rtol, atol):
            causes.append(
                f"not force closure: the tool reports the signed facet distance {d:.6g} of the "
                "hull without the origin (negative: the origin is outside); graspopt reports 0"
            )
    return causes


# -- validation ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Validation:
    """The verdict on one grasp of a validation table.

    ``status`` is ``"match"`` (ours equals the reported value within tolerance), ``"explained"``
    (they differ and ``causes`` lists the conventions that reproduce the reported value),
    ``"unexplained"`` (they differ for no reason tried) or ``"error"`` (the row could not be
    evaluated; ``message`` says why).
    """

    id: str
    source: str
    norm: str
    reported: float
    ours: float
    force_closure: bool
    status: str
    causes: tuple[str, ...] = ()
    method: str = ""
    message: str = ""
    settings: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def difference(self) -> float:
        """``reported - ours``."""
        return self.reported - self.ours

    @property
    def relative(self) -> float:
        """``(reported - ours) / max(|ours|, tiny)``."""
        return self.difference / max(abs(self.ours), 1e-300)

    def row(self) -> dict[str, Any]:
        """A flat dict for tables (``causes`` joined with "; ")."""
        return {
            "id": self.id,
            "source": self.source,
            "norm": self.norm,
            "reported": self.reported,
            "ours": self.ours,
            "difference": self.difference if math.isfinite(self.ours) else math.nan,
            "force_closure": self.force_closure,
            "status": self.status,
            "likely_cause": "; ".join(self.causes) if self.causes else self.message,
            "method": self.method,
        }


def _explain(
    record: Record, s: Settings, rtol: float, atol: float, method: str, pairs: bool
) -> list[str]:
    """Descriptions of the single changes (else pairs of changes) that reproduce the report."""
    found: list[str] = []
    singles = hypotheses(record, s)

    def reproduces(t: Settings) -> bool:
        try:
            value = tool_value(record, t, method, HYPOTHESIS_POINT_LIMIT)
            return _close(record.reported, value, rtol, atol)
        except (ProblemTooLargeError, InvalidGraspError):
            return False

    for _, text, change in singles:
        if reproduces(replace(s, **change)):
            found.append(text)
    if found or not pairs:
        return found
    for (k1, t1, c1), (k2, t2, c2) in itertools.combinations(singles, 2):
        if k1 != k2 and reproduces(replace(s, **c1, **c2)):
            found.append(f"{t1} and {t2}")
    return found


def validate_record(
    record: Record,
    convention: str | Convention | None = None,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
    method: str | None = None,
    pairs: bool = True,
) -> Validation:
    """Compare one record's reported Q with graspopt's and explain a mismatch.

    Parameters
    ----------
    record : Record
    convention : str or Convention, optional
        Force a preset (``"graspit"``, ``"dexnet"``, ``"graspopt"``) instead of the record's
        ``source`` and convention fields.
    rtol, atol : float
        Tolerance of a match.
    method : str, optional
        graspopt method for our value (default :func:`default_method`).
    pairs : bool
        When no single change explains a mismatch, try pairs of changes.
    """
    method = method or default_method()
    try:
        s = declared_settings(record, convention)
        ours, closure = graspopt_value(record, s, method)
        described = {
            "edges": s.edges,
            "lam": s.lam,
            "torque": s.lam_label,
            "cosine_weighted": s.cosine_weighted,
        }
        base: dict[str, Any] = {
            "id": record.id,
            "source": record.source,
            "norm": record.norm,
            "reported": record.reported,
            "ours": ours,
            "force_closure": closure,
            "method": method,
            "settings": described,
        }
        if _close(record.reported, ours, rtol, atol):
            return Validation(status="match", **base)
        causes: list[str] = []
        if not closure:
            causes = _non_closure_causes(record, s, rtol, atol)
        if not causes:
            causes = _explain(record, s, rtol, atol, method, pairs)
        return Validation(
            status="explained" if causes else "unexplained", causes=tuple(causes), **base
        )
    except GraspOptError as exc:
        return Validation(
            id=record.id,
            source=record.source,
            norm=record.norm,
            reported=record.reported,
            ours=math.nan,
            force_closure=False,
            status="error",
            method=method,
            message=str(exc),
        )


@dataclass(frozen=True)
class _Task:
    """A picklable unit of work for :func:`parallel_map`."""

    convention: str | Convention | None
    rtol: float
    atol: float
    method: str | None
    pairs: bool

    def __call__(self, record: Record) -> Validation:
        return validate_record(
            record,
            self.convention,
            rtol=self.rtol,
            atol=self.atol,
            method=self.method,
            pairs=self.pairs,
        )


def validate(
    table: str | Path | Iterable[Record],
    convention: str | Convention | None = None,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
    method: str | None = None,
    pairs: bool = True,
    client: Any = None,
    processes: int | None = None,
    progress: bool = False,
) -> list[Validation]:
    """Validate every grasp of a table (a path or records); see :func:`validate_record`.

    ``client``/``processes`` run the rows on a Dask cluster or a local pool
    (:func:`graspopt.parallel.parallel_map`).
    """
    records = read_table(table) if isinstance(table, (str, Path)) else list(table)
    task = _Task(convention, rtol, atol, method, pairs)
    return parallel_map(task, records, client=client, processes=processes, progress=progress)


def to_frame(validations: Sequence[Validation]) -> Any:
    """A pandas DataFrame with one row per grasp (:meth:`Validation.row`)."""
    from .study import require_pandas

    pd = require_pandas()
    return pd.DataFrame([v.row() for v in validations])


def format_report(validations: Sequence[Validation]) -> str:
    """A plain-text table of the validation, one grasp per line, then a count per status."""
    header = ("id", "source", "norm", "reported", "ours", "difference", "status", "likely cause")
    rows = []
    for v in validations:
        r = v.row()
        rows.append(
            (
                r["id"],
                r["source"],
                r["norm"],
                f"{v.reported:.6g}",
                f"{v.ours:.6g}",
                f"{r['difference']:+.3g}",
                v.status,
                r["likely_cause"],
            )
        )
    widths = [max(len(str(x[k])) for x in [header, *rows]) for k in range(len(header) - 1)]
    lines = []
    for row in [header, (*("-" * w for w in widths), "-" * 12), *rows]:
        cells = [str(c).ljust(w) for c, w in zip(row[:-1], widths, strict=True)]
        lines.append("  ".join([*cells, str(row[-1])]).rstrip())
    counts: dict[str, int] = {}
    for v in validations:
        counts[v.status] = counts.get(v.status, 0) + 1
    lines.append("")
    lines.append(", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
    return "\n".join(lines)


__all__ = [
    "ATOL",
    "EDGE_CANDIDATES",
    "RTOL",
    "Record",
    "Settings",
    "Validation",
    "declared_settings",
    "default_method",
    "format_report",
    "graspopt_value",
    "hypotheses",
    "read_table",
    "signed_distance",
    "to_frame",
    "tool_value",
    "validate",
    "validate_record",
    "write_table",
]
