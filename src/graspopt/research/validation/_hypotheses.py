r"""Convention hypotheses: choices a table may not state, tried only where nothing else explains.

When a row's reported number is neither graspopt's Q of the tool's wrench set nor what the
tool's own rules make of it, the table probably misstates a choice the tool made. Each
hypothesis changes one choice of the resolved :class:`~graspopt.research.conventions.GraspSpec`,
rebuilds the tool's wrench set, and keeps the change only if the tool's number under it
reproduces the report, within the match tolerance or the tool's documented accuracy; pairs of
changes of different kinds are tried when no single one does. The ids (the ``cause`` column of a
report) are stable:

=========================  ====================================================================
id                         the change
=========================  ====================================================================
``tangent_frame``          another tangent-frame rule (graspopt, graspit, dexnet, x_projection)
``edges``                  another number of pyramid edges (:data:`EDGE_CANDIDATES`)
``torque_convention``      another torque scale: raw, ÷ largest contact distance, ÷ maxRadius of
                           the vertices, × or ÷ torque_scaling, λ² instead of λ
``dexnet_soft_fingers``    Dex-Net's soft-finger torsion wrenches on (finger_radius, default
                           0.005), or off
``cosine_weighting``       the closing directions' cosine factors on, or off
``closing_direction_unused``  the tool had no closing directions (no cosine, no slip check)
``parallel_jaw_axis``      two contacts closing along the axis between them (Dex-Net's
                           ``close_fingers``)
``norm``                   L1 and L∞ swapped
``torque_center``          torques about the origin, the vertices' mean or the surface centroid
``normals_flipped``        the normals point the other way
``linf_without_zero``      an L∞ sum without the origin in each contact's set (each finger
                           pushing exactly 1; not GraspIt!, whose sets include 0)
=========================  ====================================================================

A cause reads ``id`` (the change reproduces the report), ``id+rule`` (with a tool rule such as
``dexnet_slip``), or ``id+accuracy`` (within the tool's documented error only).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core._grasp import characteristic_length
from ...errors import GraspOptError
from ...methods._hull import minkowski_points, nearest_facet
from ..conventions import FRAME_RULES, Convention, GraspSpec, Tolerance, surface_centroid
from ..conventions._dexnet import DEFAULT_FINGER_RADIUS
from ..conventions._preset import Cause, ToolNumber

EDGE_CANDIDATES = (3, 4, 5, 6, 8, 10, 12, 16, 20, 32)
"""Pyramid edge counts tried."""

HYPOTHESIS_POINT_LIMIT = 3_000
"""Largest hull point set built while testing ``linf_without_zero`` (skipped beyond)."""

MAX_PAIRS = 400
"""Pairs of changes tried at most per row."""

KINDS = {
    "tangent_frame": "another tangent-frame rule",
    "edges": "another number of pyramid edges",
    "torque_convention": "another torque scale",
    "dexnet_soft_fingers": "Dex-Net's soft-finger torsion wrenches",
    "cosine_weighting": "the closing directions' cosine factors",
    "closing_direction_unused": "the tool had no closing directions",
    "parallel_jaw_axis": "two contacts closing along the axis between them",
    "norm": "L1 and L∞ swapped",
    "torque_center": "another torque reference point",
    "normals_flipped": "the normals point the other way",
    "linf_without_zero": "an L∞ sum without the origin in each contact's set",
}
"""Hypothesis ids and what each changes."""

CAUSES = tuple(Cause(k, "convention", v) for k, v in KINDS.items())


@dataclass(frozen=True)
class Change:
    """One hypothesis: its id, a sentence with its parameter, and the changed spec."""

    kind: str
    text: str
    spec: GraspSpec


def _frame_variants(spec: GraspSpec) -> Iterator[Change]:
    for rule in FRAME_RULES:
        if rule != spec.frame or spec.tangent is not None:
            yield Change(
                "tangent_frame", f"the {rule} tangent frame", spec.changed(frame=rule, tangent=None)
            )


def _edges(spec: GraspSpec) -> Iterator[Change]:
    for m in EDGE_CANDIDATES:
        if m != spec.edges:
            yield Change("edges", f"{m} cone edges, not {spec.edges}", spec.changed(edges=m))


def _torques(spec: GraspSpec) -> Iterator[Change]:
    options = [("the raw torque (λ = 1)", 1.0)]
    try:
        rho = characteristic_length(spec.points, spec.center)
        options.append((f"torque ÷ the largest contact distance {rho:.4g}", 1.0 / rho**2))
    except GraspOptError:
        pass
    if spec.vertices is not None and spec.vertices.shape[1] == spec.dim:
        c = np.zeros(spec.dim) if spec.center is None else spec.center
        rho = float(np.max(np.linalg.norm(spec.vertices - c, axis=1)))
        if rho > 0:
            options.append((f"torque ÷ maxRadius {rho:.4g} of the vertices", 1.0 / rho**2))
    if spec.torque_scaling is not None:
        t = spec.torque_scaling
        options += [
            (f"torque × torque_scaling {t:.4g}", t**2),
            (f"torque ÷ torque_scaling {t:.4g}", 1 / t**2),
        ]
    if spec.lam > 0:
        options.append((f"λ² = {spec.lam**2:.4g} instead of λ = {spec.lam:.4g}", spec.lam**2))
        options.append((f"√λ = {np.sqrt(spec.lam):.4g} instead of λ", float(np.sqrt(spec.lam))))
    for text, lam in options:
        if not np.isclose(lam, spec.lam, rtol=1e-12, atol=0.0):
            yield Change("torque_convention", text, spec.changed(lam=lam, torque="lambda"))


def _soft(spec: GraspSpec) -> Iterator[Change]:
    if spec.dim != 3:
        return
    if spec.soft_fingers:
        yield Change(
            "dexnet_soft_fingers", "hard fingers, not soft", spec.changed(soft_fingers=False)
        )
    else:
        radius = spec.finger_radius or DEFAULT_FINGER_RADIUS
        yield Change(
            "dexnet_soft_fingers",
            f"Dex-Net's soft fingers (finger_radius {radius:g})",
            spec.changed(soft_fingers=True, finger_radius=radius),
        )


def _cosines(spec: GraspSpec) -> Iterator[Change]:
    if spec.cosine_weighted:
        yield Change(
            "cosine_weighting", "edges not cosine-weighted", spec.changed(cosine_weighted=False)
        )
    elif spec.cosine is not None or spec.approach is not None:
        yield Change(
            "cosine_weighting", "cosine-weighted edges", spec.changed(cosine_weighted=True)
        )


def _unused(spec: GraspSpec) -> Iterator[Change]:
    if spec.approach is not None and (spec.cosine_weighted or spec.slip_check):
        yield Change(
            "closing_direction_unused",
            "no closing directions: no cosine factors, no slip check",
            spec.changed(approach=None, cosine=None, cosine_weighted=False, slip_check=False),
        )


def _axis(spec: GraspSpec) -> Iterator[Change]:
    if spec.n_contacts == 2 and spec.approach is None and spec.dim == 3:
        axis = spec.points[1] - spec.points[0]
        if np.linalg.norm(axis) > 0:
            yield Change(
                "parallel_jaw_axis",
                "closing directions along the axis between the two contacts",
                spec.changed(
                    approach=np.stack([axis, -axis]),
                    cosine=None,
                    cosine_weighted=True,
                    slip_check=True,
                ),
            )


def _norm(spec: GraspSpec) -> Iterator[Change]:
    other = "linf" if spec.norm == "l1" else "l1"
    yield Change("norm", f"the {other} norm, not {spec.norm}", spec.changed(norm=other))


def _centers(spec: GraspSpec) -> Iterator[Change]:
    seen = [spec.center if spec.center is not None else np.zeros(spec.dim)]
    options = [("torques about the origin", np.zeros(spec.dim))]
    if spec.vertices is not None and spec.vertices.shape[1] == spec.dim:
        options.append(("torques about the vertices' mean", spec.vertices.mean(axis=0)))
        if spec.faces is not None:
            try:
                options.append(
                    (
                        "torques about the surface centroid",
                        surface_centroid(spec.vertices, spec.faces),
                    )
                )
            except GraspOptError:
                pass
    for text, c in options:
        if not any(np.allclose(c, s, rtol=1e-12, atol=1e-15) for s in seen):
            seen.append(c)
            yield Change("torque_center", text, spec.changed(center=c))


def _flipped(spec: GraspSpec) -> Iterator[Change]:
    yield Change(
        "normals_flipped", "normals pointing the other way", spec.changed(normals=-spec.normals)
    )


GENERATORS: dict[str, Callable[[GraspSpec], Iterator[Change]]] = {
    "tangent_frame": _frame_variants,
    "edges": _edges,
    "torque_convention": _torques,
    "dexnet_soft_fingers": _soft,
    "cosine_weighting": _cosines,
    "closing_direction_unused": _unused,
    "parallel_jaw_axis": _axis,
    "norm": _norm,
    "torque_center": _centers,
    "normals_flipped": _flipped,
}


def changes(preset: Convention, spec: GraspSpec) -> list[Change]:
    """Every single change worth trying for a row under ``preset``."""
    out: list[Change] = []
    for kind in preset.hypothesis_kinds:
        if kind in GENERATORS:
            out += list(GENERATORS[kind](spec))
    return out


@dataclass(frozen=True)
class Finding:
    """A hypothesis that reproduces a report: its cause id, its sentence, the tool's number."""

    cause: str
    text: str
    value: float


def _number(preset: Convention, spec: GraspSpec) -> ToolNumber:
    tool = preset.build(spec)
    return preset.tool_number(tool, tool.quality())


def _cause(kinds: list[str], rule: str, fit: str) -> str:
    parts = list(kinds)
    if rule not in ("quality", "non_closure"):
        parts.append(rule)
    if fit:
        parts.append(fit)
    return "+".join(parts)


def _without_zero(
    preset: Convention, spec: GraspSpec, reported: float, tol: Tolerance
) -> list[Finding]:
    """The L∞ sum without the origin (graspopt-preset rows only; reported as a signed distance)."""
    if spec.norm != "linf":
        return []
    tool = preset.build(spec)
    blocks = tool.contact_sets()
    if int(np.prod([len(b) for b in blocks], dtype=np.float64)) > HYPOTHESIS_POINT_LIMIT:
        return []
    try:
        signed, _, _ = nearest_facet(minkowski_points(blocks, HYPOTHESIS_POINT_LIMIT))
    except GraspOptError:
        return []
    if tol.close(reported, signed):
        text = "each contact's set without the origin (each finger pushing exactly 1)"
        return [Finding("linf_without_zero", text, signed)]
    return []


def explain_by_hypotheses(
    preset: Convention, spec: GraspSpec, reported: float, tol: Tolerance, *, pairs: bool = True
) -> list[Finding]:
    """The single changes (else pairs of changes of different kinds) that reproduce ``reported``."""
    singles = changes(preset, spec)
    found: list[Finding] = []
    for change in singles:
        try:
            number = _number(preset, change.spec)
        except GraspOptError:
            continue
        fit = preset.reproduces(reported, number, tol)
        if fit is not None:
            found.append(
                Finding(_cause([change.kind], number.rule, fit), change.text, number.value)
            )
    if "linf_without_zero" in preset.hypothesis_kinds:
        found += _without_zero(preset, spec, reported, tol)
    if found or not pairs:
        return found
    tried = 0
    for first, second in itertools.combinations(singles, 2):
        if first.kind == second.kind or tried >= MAX_PAIRS:
            continue
        tried += 1
        combined = _combine(spec, first.spec, second.spec)
        try:
            number = _number(preset, combined)
        except GraspOptError:
            continue
        fit = preset.reproduces(reported, number, tol)
        if fit is not None:
            found.append(
                Finding(
                    _cause([first.kind, second.kind], number.rule, fit),
                    f"{first.text} and {second.text}",
                    number.value,
                )
            )
    return found


def _combine(base: GraspSpec, a: GraspSpec, b: GraspSpec) -> GraspSpec:
    """``base`` with the fields that ``a`` and ``b`` each change."""
    changed: dict[str, Any] = {}
    for other in (a, b):
        for name in base.__dataclass_fields__:
            x, y = getattr(base, name), getattr(other, name)
            same = (
                (x is y)
                or (
                    isinstance(x, np.ndarray)
                    and isinstance(y, np.ndarray)
                    and x.shape == y.shape
                    and np.array_equal(x, y)
                )
                or (not isinstance(x, np.ndarray) and not isinstance(y, np.ndarray) and x == y)
            )
            if not same:
                changed[name] = y
    return base.changed(**changed)


__all__ = [
    "CAUSES",
    "EDGE_CANDIDATES",
    "KINDS",
    "MAX_PAIRS",
    "Change",
    "Finding",
    "changes",
    "explain_by_hypotheses",
]
