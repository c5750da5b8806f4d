r"""The derivatives of each result of a batch: faces, weights, the chain rule, certificates.

For each grasp (see :mod:`graspopt.methods.gradient` for the derivation):

1. the value V and direction a of its finished result: Q and ``worst_direction`` for a
   force-closure grasp, :math:`-D` and minus the separating normal for a certified miss (the
   distance to the 0-less set S: Wolfe's algorithm, :func:`~graspopt.programs._wolfe.nearest_points`,
   or the QP of :func:`~graspopt.programs._nearest_wrench.closure_distance`);
2. the face touched and the weights of its foot point (:mod:`._faces`; a miss's foot point is then
   made exact: the point of the face's affine hull nearest the origin);
3. :math:`\partial V/\partial w_{ij} = \lambda_{ij} a`, chained through the wrenches
   (:mod:`graspopt.core._wrench_derivatives`);
4. for force-closure grasps with a unique face, the certificate that no other facet is as near
   (:mod:`._uniqueness`), all grasps of the batch at once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ...core._arrays import FloatArray
from ...core._forcesets import ForceSet, LInf
from ...core._grasp import Grasp
from ...core._wrench import primitive_wrenches, primitive_wrenches_many
from ...core._wrench_derivatives import (
    ActiveForces,
    ContactDerivatives,
    derivatives_many,
    wrench_functional_derivatives,
)
from ...errors import GraspOptError
from ...programs._wolfe import NearestPoint, nearest_points
from .._gradient_result import ContactGradient, QualityGradient
from .._result import QualityResult
from ._aggregate_faces import aggregate_faces
from ._curved import curved_start
from ._faces import (
    ACTIVE_RTOL,
    Face,
    FootSystem,
    candidate_groups,
    face_of,
    simplicial_l1_faces,
)
from ._forces import generator_units, pyramid_forces
from ._pending import Pending
from ._uniqueness import MAX_ROUNDS, Touch, pushed_runs

AXIS_RTOL = 1e-9
"""A spatial pyramid on the default tangent frame whose two smallest normal components are this
close sits where the frame's axis switches (its pyramid turns by a jump): uncertified there."""

MISSED = ("not_force_closure", "degenerate")


def with_gradients(
    results: list[QualityResult], grasps: list[Grasp], force_set: ForceSet, errors: str = "raise"
) -> list[QualityResult]:
    """Each result with its :class:`~graspopt.methods.QualityGradient`.

    A result that records an error keeps ``gradient=None``; with ``errors="record"``, so does one
    whose derivative raised a graspopt error (its message in ``details["gradient_error"]``).
    """
    linf = isinstance(force_set, LInf)
    wrenches = stacked_wrenches(grasps)
    faces = batched_faces(results, grasps, wrenches, linf)
    misses = batched_misses(results, grasps, wrenches, linf)
    pending: list[Pending | None] = []
    failures: dict[int, str] = {}
    for k, (r, g) in enumerate(zip(results, grasps, strict=True)):
        try:
            point, face = misses.get(k, (None, None))
            known = faces.get(k, face)
            pending.append(start(r, g, force_set, linf, wrenches[k], known, point))
        except GraspOptError as exc:
            if errors == "raise":
                raise
            pending.append(None)
            failures[k] = str(exc)
    certify([p for p in pending if p is not None and p.touch is not None])
    mains = main_derivatives(pending)
    out = []
    for k, (r, p) in enumerate(zip(results, pending, strict=True)):
        if k in failures:
            out.append(replace(r, details={**r.details, "gradient_error": failures[k]}))
        else:
            out.append(r if p is None else replace(r, gradient=finished(p, mains.get(k))))
    return out


def main_derivatives(pending: list[Pending | None]) -> dict[int, ContactGradient]:
    """The derivatives of each pending face, all grasps of one dimension and frame at once."""
    groups: dict[tuple[int, str], list[tuple[int, Pending, ActiveForces]]] = {}
    for k, p in enumerate(pending):
        if p is None or p.face is None:
            continue
        forces = p.forces or pyramid_forces(p.grasp, p.face.weights)
        groups.setdefault((p.grasp.dim, forces.frame), []).append((k, p, forces))
    out = {}
    for members in groups.values():
        found = derivatives_many(
            [p.grasp for _, p, _ in members],
            [p.direction for _, p, _ in members],
            [f for _, _, f in members],
        )
        for (k, _, _), d in zip(members, found, strict=True):
            out[k] = ContactGradient(d.points, d.normals, d.mu)
    return out


def stacked_wrenches(grasps: list[Grasp]) -> list[FloatArray | None]:
    """Each pyramid grasp's primitive wrenches, computed a stack of one shape at a time."""
    out: list[FloatArray | None] = [None] * len(grasps)
    groups: dict[tuple[int, int, str, int], list[int]] = {}
    for k, g in enumerate(grasps):
        if g.is_polyhedral:
            groups.setdefault(g.wrench_shape, []).append(k)
    for members in groups.values():
        stack = primitive_wrenches_many([grasps[k] for k in members])
        for k, w in zip(members, stack, strict=True):
            out[k] = w
    return out


def batched_faces(
    results: list[QualityResult],
    grasps: list[Grasp],
    wrenches: list[FloatArray | None],
    linf: bool,
) -> dict[int, Face]:
    """The faces of the optimal force-closure results that a stack of one shape solves at once.

    :func:`~._faces.simplicial_l1_faces` first (L1), then, for spatial hard contacts,
    :func:`~._aggregate_faces.aggregate_faces` (a whole pyramid base in the face); the others are
    left to :func:`~._faces.face_of`.
    """
    groups: dict[tuple[tuple[int, ...], int, str], list[int]] = {}
    for k, (r, w) in enumerate(zip(results, wrenches, strict=True)):
        if w is not None and r.force_closure and r.status == "optimal":
            groups.setdefault((w.shape, grasps[k].dim, grasps[k].contact), []).append(k)
    out: dict[int, Face] = {}
    for (_, dim, contact), members in groups.items():
        stack = np.array([wrenches[k] for k in members])
        scale = np.maximum(np.abs(stack).max(axis=(1, 2, 3)), 1e-300)
        gaps = np.array([results[k].gap for k in members])
        directions = np.array([results[k].worst_direction for k in members])
        values = np.array([results[k].value for k in members])
        tols = np.maximum(ACTIVE_RTOL * scale, 2.0 * gaps)
        found: list[Face | None] = [None] * len(members)
        if not linf:
            found = simplicial_l1_faces(stack, directions, values, tols)
        if dim == 3 and contact == "hard":
            left = [s for s, f in enumerate(found) if f is None]
            if left:
                more = aggregate_faces(
                    stack[left],
                    directions[left],
                    values[left],
                    tols[left],
                    linf,
                    inert=inert_among([grasps[members[s]] for s in left], directions[left]),
                )
                for s, f in zip(left, more, strict=True):
                    found[s] = f
        out.update({k: f for k, f in zip(members, found, strict=True) if f is not None})
    return out


def batched_misses(
    results: list[QualityResult],
    grasps: list[Grasp],
    wrenches: list[FloatArray | None],
    linf: bool,
) -> dict[int, tuple[NearestPoint, Face | None]]:
    """The nearest points of S of the certified pyramid misses, and their faces, stack by stack.

    :func:`~graspopt.programs._wolfe.nearest_points`, then (spatial hard contacts)
    :func:`~._aggregate_faces.aggregate_faces` at those points; a miss whose run has its own
    point (``signed=True``), or whose bracket Wolfe's algorithm does not close, is left to
    :func:`nearest_of_miss`, a face not found there to :func:`~._faces.face_of`.
    """
    groups: dict[tuple[tuple[int, ...], int, str], list[int]] = {}
    for k, (r, w) in enumerate(zip(results, wrenches, strict=True)):
        own = "closure_distance" in r.details
        if w is not None and r.status in MISSED and not r.force_closure and not own:
            groups.setdefault((w.shape, grasps[k].dim, grasps[k].contact), []).append(k)
    out: dict[int, tuple[NearestPoint, Face | None]] = {}
    for (_, dim, contact), members in groups.items():
        stack = np.array([wrenches[k] for k in members])
        found = nearest_points(stack, linf)
        scales = np.abs(stack).max(axis=(1, 2, 3))
        for s, f in enumerate(found):
            if f is not None:
                out[members[s]] = (f, None)
        # (a face only away from the origin: nearer, missed_start calls it on the boundary)
        apart = [
            s for s, f in enumerate(found) if f is not None and f.distance > ACTIVE_RTOL * scales[s]
        ]
        if apart and dim == 3 and contact == "hard":
            points = [f for f in (found[s] for s in apart) if f is not None]
            distances = np.array([f.distance for f in points])
            faces = aggregate_faces(
                stack[apart],
                -np.array([f.point for f in points]) / distances[:, None],
                -distances,
                np.maximum(ACTIVE_RTOL * scales[apart], 2.0 * np.array([f.gap for f in points])),
                linf,
                with_origin=False,
            )
            for s, f, face in zip(apart, points, faces, strict=True):
                out[members[s]] = (f, face)
    return out


def start(
    result: QualityResult,
    grasp: Grasp,
    force_set: ForceSet,
    linf: bool,
    wrenches: FloatArray | None = None,
    known: Face | None = None,
    nearest: NearestPoint | None = None,
) -> Pending | None:
    """The value, direction and face of one result (and its touch, if a certificate is due).

    ``known`` is its face when :func:`batched_faces` found it (for a miss: its face at
    ``nearest``, its nearest point, when :func:`batched_misses` found them).
    """
    if result.status == "error" or result.worst_direction is None:
        return None
    if not grasp.is_polyhedral:
        return curved_start(result, grasp, force_set, linf)
    if wrenches is None:
        wrenches = primitive_wrenches(grasp)
    scale = float(np.abs(wrenches).max(initial=0.0)) or 1.0
    if result.force_closure:
        value, direction = result.value, np.asarray(result.worst_direction, dtype=float)
        tol = max(ACTIVE_RTOL * scale, 2.0 * result.gap)
        face = known or face_of(
            wrenches,
            generator_units(grasp),
            direction,
            value,
            linf=linf,
            with_origin=True,
            tol=tol,
            scale=scale,
            inert=inert_for(grasp, direction),
        )
        p = Pending(grasp, value, direction, face)
        if face is None:
            p.status, p.reason = "uncertified", "the direction and the value do not agree"
        elif result.status != "optimal":
            p.status, p.reason = "uncertified", f"the run ended {result.status!r}"
        elif axis_switch(grasp):
            p.status, p.reason = "uncertified", "the default tangent axis switches here"
        elif face.unique:
            p.touch = Touch(
                wrenches, generator_units(grasp), value, linf, tol, [direction], [face.radius]
            )
        else:
            p.status, p.reason = "nondifferentiable", face.reason
        return p
    if result.status not in MISSED:
        return Pending(
            grasp,
            result.value,
            np.asarray(result.worst_direction, dtype=float),
            None,
            "uncertified",
            f"the run ended {result.status!r} without a verdict",
        )
    return missed_start(result, grasp, force_set, linf, wrenches, scale, nearest, known)


def missed_start(
    result: QualityResult,
    grasp: Grasp,
    force_set: ForceSet,
    linf: bool,
    wrenches: FloatArray,
    scale: float,
    found: NearestPoint | None = None,
    known: Face | None = None,
) -> Pending:
    r"""The signed value :math:`-D` of a miss, its direction and face (the foot made exact).

    ``known`` is the face at ``found``'s point when :func:`batched_misses` solved it: Wolfe's
    point is already the nearest point of its face's affine hull (the affine minimiser of its
    corral, on which every point of the face scores the same), so it is not made exact again.
    """
    nearest, miss_gap = nearest_of_miss(result, grasp, force_set, linf, wrenches, found)
    distance = float(np.linalg.norm(nearest))
    if not distance > ACTIVE_RTOL * scale:
        u = np.asarray(result.worst_direction, dtype=float)
        return Pending(
            grasp, 0.0, u, None, "nondifferentiable", "the origin is on the boundary of the set"
        )
    direction = -nearest / distance
    if found is not None and known is not None:
        return missed_pending(grasp, -distance, direction, known)
    tol = max(ACTIVE_RTOL * scale, 2.0 * miss_gap)
    units = generator_units(grasp)
    face = face_of(
        wrenches,
        units,
        direction,
        -distance,
        linf=linf,
        with_origin=False,
        tol=tol,
        scale=scale,
        inert=inert_for(grasp, direction),
    )
    if face is not None and face.unique:
        exact = exact_foot(wrenches, units, direction, -distance, linf, tol)
        if exact is not None:
            foot, refined = exact
            distance = float(np.linalg.norm(foot))
            direction = -foot / distance
            face = refined
    return missed_pending(grasp, -distance, direction, face)


def missed_pending(grasp: Grasp, value: float, direction: FloatArray, face: Face | None) -> Pending:
    """The pending derivative of a miss of signed value ``value`` and its face."""
    p = Pending(grasp, value, direction, face)
    if face is None:
        p.status, p.reason = "uncertified", "the nearest wrench and its face do not agree"
    elif face.unique:
        p.status, p.reason = "differentiable", "a unique nearest point of S, inside its face"
        p.margin = face.gap
    else:
        p.status, p.reason = "nondifferentiable", face.reason
    return p


def nearest_of_miss(
    result: QualityResult,
    grasp: Grasp,
    force_set: ForceSet,
    linf: bool,
    wrenches: FloatArray,
    found: NearestPoint | None = None,
) -> tuple[FloatArray, float]:
    """A miss's nearest point of the 0-less set S and the width of its certified bracket.

    ``found`` (the batch's: Wolfe's algorithm, :func:`batched_misses`), else the run's own
    (``signed=True``), else the distance QP (where Wolfe's bracket does not close).
    """
    if found is not None:
        return found.point, found.gap
    miss = result.details.get("closure_distance")
    if miss is None:
        from ...programs._nearest_wrench import closure_distance

        miss = closure_distance(grasp, force_set)
    return np.asarray(miss.nearest_wrench, dtype=float), float(miss.gap)


def exact_foot(
    wrenches: FloatArray,
    units: FloatArray,
    direction: FloatArray,
    value: float,
    linf: bool,
    tol: float,
) -> tuple[FloatArray, Face] | None:
    r"""The point of the face's affine hull nearest the origin, and the face there.

    The weights solve :math:`\min \lVert x_0 + C\lambda\rVert^2` subject to the group sums
    (:class:`~._faces.FootSystem`), a small KKT system; the face is then found again at the
    exact direction.
    """
    scale = float(np.abs(wrenches).max())
    groups, _, _ = candidate_groups(wrenches @ direction, value, linf, False, tol)
    system = FootSystem.of(wrenches, groups, np.zeros(wrenches.shape[-1]), units)
    k, g = system.free, system.matrix.shape[0] - wrenches.shape[-1]
    base = -system.rhs[: wrenches.shape[-1]]  # (the fixed candidates' sum)
    C, E = system.columns, system.matrix[wrenches.shape[-1] :]
    kkt = np.block([[C.T @ C, E.T], [E, np.zeros((g, g))]])
    try:
        solved = np.linalg.solve(kkt, np.concatenate([-C.T @ base, np.ones(g)]))
    except np.linalg.LinAlgError:
        return None
    foot = base + C @ solved[:k]
    length = float(np.linalg.norm(foot))
    if not length > 0:
        return None
    face = face_of(
        wrenches,
        units,
        -foot / length,
        -length,
        linf=linf,
        with_origin=False,
        tol=tol,
        scale=scale,
    )
    return (foot, face) if face is not None and face.unique else None


INERT_RTOL = 1e-9
"""A change of weights that keeps the foot point changes no derivative when the chain rule gives
it at most this times the grasp's wrench scale."""


def inert_among(
    grasps: list[Grasp], directions: FloatArray
) -> Callable[[int, list[FloatArray]], bool]:
    """:func:`inert_for` of the g-th of ``grasps`` along its direction, for a stack's faces."""

    def inert(g: int, changes: list[FloatArray]) -> bool:
        return inert_for(grasps[g], directions[g])(changes)

    return inert


def inert_for(grasp: Grasp, direction: FloatArray) -> Callable[[list[FloatArray]], bool]:
    """Whether weight changes (n, m) each leave every derivative of this grasp along a unchanged."""
    scale = max(1.0, float(np.abs(grasp.points - grasp.center).max()))

    def inert(changes: list[FloatArray]) -> bool:
        for w in changes:
            d = wrench_functional_derivatives(grasp, direction, pyramid_forces(grasp, w))
            size = max(np.abs(d.points).max(), np.abs(d.normals).max(), np.abs(d.mu).max())
            if size > INERT_RTOL * scale * max(1.0, float(np.abs(w).max())):
                return False
        return True

    return inert


def axis_switch(grasp: Grasp) -> bool:
    """Whether a spatial pyramid on the default frame sits where its tangent axis switches."""
    if grasp.dim != 3 or grasp.tangent is not None or grasp.contact == "frictionless":
        return False
    sizes = np.abs(grasp.normals)
    least, most = sizes.min(axis=1), sizes.max(axis=1)
    middle = sizes.sum(axis=1) - least - most  # (the second smallest of three)
    return bool(np.any(middle - least <= AXIS_RTOL))


def certify(pending: list[Pending]) -> None:
    """The pushed runs of :mod:`._uniqueness` for every touch, round by round, in place."""
    live = list(pending)
    for _ in range(MAX_ROUNDS):
        touches = [p.touch for p in live if p.touch is not None]
        if not touches:
            break
        pushed_runs(touches)
        still = []
        for p in live:
            t = p.touch
            assert t is not None
            if t.verdict == "tied":
                for u in t.found:
                    add_tie(p, u)
                if t.verdict == "tied":  # (add_tie leaves it "uncertified" for a degenerate one)
                    t.verdict = "pending"
                    still.append(p)
            elif t.verdict == "pending":
                still.append(p)
        live = still
    for p in pending:
        t = p.touch
        assert t is not None
        if t.verdict == "unique" and not p.tied_faces:
            p.status, p.reason = (
                "differentiable",
                "a unique nearest facet, its foot point inside it",
            )
        elif t.verdict == "unique":
            p.status, p.reason = "nondifferentiable", f"{1 + len(p.tied_faces)} facets nearest"
        elif p.tied_faces:
            p.status = "nondifferentiable"
            p.reason = f"{1 + len(p.tied_faces)} facets nearest (maybe more: not certified)"
        else:
            p.status, p.reason = "uncertified", "no certificate that the facet is the only nearest"
        face = p.face
        assert face is not None
        p.margin = min(t.margin, face.gap, face.radius) if t.verdict == "unique" else 0.0
        p.complete = t.verdict == "unique"


def add_tie(p: Pending, u: FloatArray) -> None:
    """Another nearest facet, along u: its face joins the pending derivative and its touch."""
    t = p.touch
    assert t is not None
    scale = float(np.abs(t.wrenches).max())
    face = face_of(
        t.wrenches,
        t.units,
        u,
        t.value,
        linf=t.linf,
        with_origin=True,
        tol=t.tie_tol,
        scale=scale,
    )
    if face is None or not face.unique:
        t.verdict = "uncertified"
        if face is not None:
            p.tied_faces.append(face)
            p.tied_directions.append(u)
        return
    p.tied_faces.append(face)
    p.tied_directions.append(u)
    t.directions.append(u)
    t.radii.append(face.radius)


def finished(p: Pending, main: ContactGradient | None = None) -> QualityGradient:
    """The :class:`QualityGradient` of a pending derivative (``main``: its face's, if known)."""
    grasp = p.grasp
    if p.face is None:
        nan_points = np.full(grasp.points.shape, math.nan)
        return QualityGradient(
            p.value,
            nan_points,
            nan_points.copy(),
            np.full(grasp.n_contacts, math.nan),
            p.status,
            p.direction,
            np.zeros((grasp.n_contacts, grasp.n_generators)),
            reason=p.reason,
        )
    if main is None:
        main = derivatives(grasp, p.direction, p.forces or pyramid_forces(grasp, p.face.weights))
    pieces: list[ContactGradient] = []
    if p.status == "nondifferentiable":
        if p.face.alternatives and p.forces is None:
            pieces = [
                derivatives(grasp, p.direction, pyramid_forces(grasp, w))
                for w in p.face.alternatives
            ]
        else:
            pieces = [main]
        for face, u in zip(p.tied_faces, p.tied_directions, strict=True):
            pieces.append(derivatives(grasp, u, pyramid_forces(grasp, face.weights)))
    complete = p.complete and p.face.complete
    return QualityGradient(
        p.value,
        main.points,
        main.normals,
        main.mu,
        p.status,
        p.direction,
        p.face.weights,
        margin=p.margin,
        subgradients=tuple(pieces),
        complete=complete if p.status == "nondifferentiable" else p.status == "differentiable",
        reason=p.reason,
    )


def derivatives(grasp: Grasp, direction: FloatArray, forces: ActiveForces) -> ContactGradient:
    """The chain rule for one face's forces (:mod:`graspopt.core._wrench_derivatives`)."""
    d: ContactDerivatives = wrench_functional_derivatives(grasp, direction, forces)
    return ContactGradient(d.points, d.normals, d.mu)


__all__ = ["with_gradients"]
