"""The hypotheses about a mismatch: the conventions a tool may have used, and the values they give."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...core.arrays import FloatArray
from ...core.forcesets import L1, ForceSet
from ...core.grasp import Grasp, characteristic_length
from ...core.wrench import primitive_wrenches
from ...errors import InvalidGraspError, ProblemTooLargeError
from ...methods.hull import HULL_POINT_LIMIT, hull_points, minkowski_points, nearest_facet
from ..conventions import (
    CONVENTIONS,
    Convention,
    ScaledL1,
    build,
    get_convention,
    torque_lambda,
)
from .tables import Record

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
    from ...methods.evaluation import METHODS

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
    from ...methods.evaluation import quality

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


def close_enough(a: float, b: float, rtol: float, atol: float) -> bool:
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
        if not close_enough(lam, s.lam, 1e-12, 0.0):
            hyps.append(("torque", f"torque scaling convention: {text}", {"lam": lam}))
    return hyps


def candidate_hypotheses(record: Record, s: Settings) -> list[Hypothesis]:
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


def non_closure_causes(record: Record, s: Settings, rtol: float, atol: float) -> list[str]:
    causes = []
    for value in NON_CLOSURE_VALUES:
        if value != 0.0 and close_enough(record.reported, value, rtol, atol):
            causes.append(
                f"not force closure: the tool reports {value:g} where graspopt reports 0 "
                "(a sign convention, not a disagreement)"
            )
    if record.reported < 0 and not causes:
        d = signed_distance(record, replace(s, include_zero=False))
        if close_enough(record.reported, d, rtol, atol):
            causes.append(
                f"not force closure: the tool reports the signed facet distance {d:.6g} of the "
                "hull without the origin (negative: the origin is outside); graspopt reports 0"
            )
    return causes


def explain(
    record: Record, s: Settings, rtol: float, atol: float, method: str, pairs: bool
) -> list[str]:
    """Descriptions of the single changes (else pairs of changes) that reproduce the report."""
    found: list[str] = []
    singles = candidate_hypotheses(record, s)

    def reproduces(t: Settings) -> bool:
        try:
            value = tool_value(record, t, method, HYPOTHESIS_POINT_LIMIT)
            return close_enough(record.reported, value, rtol, atol)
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
