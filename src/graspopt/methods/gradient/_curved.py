r"""The face of a curved wrench set (exact cones, soft fingers) at the optimal direction.

Contact i's score along u is :math:`s_i(u) = u_{n,i} + \mu_i\lVert u_{t,i}\rVert
(+\gamma_i\lvert u_{\tau,i}\rvert)` (:mod:`graspopt.core._support_function`), from its local
components :math:`B_i^\top u`; where :math:`u_{t,i} \ne 0` (and :math:`u_{\tau,i} \ne 0`) it is
smooth, with gradient the support point :math:`w_i(u) = B_i(1, \mu_i \hat u_{t,i},
\gamma_i \operatorname{sign} u_{\tau,i})` and Hessian
:math:`H_i = \mu_i B_{t,i}(I - \hat u_t \hat u_t^\top)B_{t,i}^\top / \lVert u_{t,i}\rVert`.

The run's direction is optimal only to its tolerance, so it is refined by Newton's method on the
optimality conditions of :math:`Q = \min_{\lVert u\rVert=1} h(u)` with the active contacts A:

* :math:`L_1` (:math:`h = \max_i s_i`): :math:`\sum_{i\in A}\alpha_i w_i(u) = t u`,
  :math:`s_i(u) = t` (i in A), :math:`\lVert u\rVert = 1`, in :math:`(u, \alpha, t)`;
* :math:`L_\infty` (:math:`h = \sum_i \max(0, s_i)`): :math:`\sum_{i\in A} w_i(u) = t u`,
  :math:`\lVert u\rVert = 1`, in :math:`(u, t)` (every :math:`\alpha_i = 1`).

At the solution :math:`Q = t`, the foot point is :math:`\sum_i \alpha_i w_i(u)` and
:math:`\partial Q/\partial w_i = \alpha_i u` with the support forces held (the envelope theorem:
each support point is itself a maximiser). The face is taken as unique where the Newton system is
regular, every :math:`\alpha_i > 0` (:math:`L_1`), no contact is on the edge of being active and
every active one has :math:`u_{t,i} \ne 0` (and :math:`u_{\tau,i} \ne 0`); that no other
direction is as good is then checked by a pushed run (:mod:`._uniqueness`), whose caps are
:data:`CURVED_CAP` wide: inside them the strict local minimum rests on the second-order
condition (the reduced Hessian :math:`\sum\alpha_i H_i - tI` positive definite on the tangent
space), not on a bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core._arrays import FloatArray
from ...core._forcesets import ForceSet
from ...core._grasp import Grasp
from ...core._support_function import SupportOracle
from ...core._wrench_derivatives import ActiveForces
from .._result import QualityResult
from ._faces import ACTIVE_RTOL, Face
from ._pending import Pending
from ._uniqueness import Touch

NEWTON_STEPS = 30
NEWTON_RTOL = 1e-14
"""Newton stops once the optimality conditions hold to this fraction of the set's scale."""

CURVED_CAP = 0.02
"""The caps (radians) within which a curved set's optimal direction is taken to be the only
local minimiser (the second-order condition; see the module docstring)."""

WEIGHT_FLOOR = 1e-9
"""A weight this near the end of its range (or a force this near the edge of its disc, relative
to its weight) counts as on the edge."""

BRACKET_SLACK = 1e-9
"""The refined Q must lie in the run's certified bracket to this fraction of Q."""


def curved_start(result: QualityResult, grasp: Grasp, force_set: ForceSet, linf: bool) -> Pending:
    """The pending derivative of a curved set's result (see :mod:`._driver`)."""
    direction = np.asarray(result.worst_direction, dtype=float)
    if not result.force_closure:
        return curved_miss(result, grasp, force_set, linf)
    oracle = SupportOracle.of(grasp, force_set)
    scale = oracle.scale
    slack = BRACKET_SLACK * max(result.value, 1e-300) + 2.0 * result.gap
    bracket = (result.lower - slack, result.upper + slack)
    refined = refine(oracle, direction, result.value, linf, scale, bracket)
    if isinstance(refined, str):
        status = "nondifferentiable" if refined in EDGES else "uncertified"
        return Pending(grasp, result.value, direction, None, status, refined)
    u, value, alpha, _, _, x = refined
    forces = support_forces(oracle, x)
    weights = alpha[:, None]
    face = Face(weights, True, gap=scale, radius=value * math.tan(CURVED_CAP / 2.0))
    p = Pending(grasp, value, u, face, forces=forces)
    if result.status != "optimal":
        p.status, p.reason = "uncertified", f"the run ended {result.status!r}"
    else:
        p.touch = Touch(
            np.zeros((grasp.n_contacts, 1, oracle.wrench_dim)),
            np.zeros((grasp.n_contacts, 1, 1)),
            value,
            linf,
            max(ACTIVE_RTOL * scale, 2.0 * result.gap),
            [u],
            [face.radius],
            oracle=oracle,
            grasp=grasp,
        )
    return p


MISSED = ("not_force_closure", "degenerate")


def curved_miss(result: QualityResult, grasp: Grasp, force_set: ForceSet, linf: bool) -> Pending:
    r"""The derivative of a curved miss's signed quality :math:`-D`.

    :math:`-D = \min_{\lVert u\rVert = 1} h_S(u)` over the 0-less set S (its support has no
    :math:`\max(0, \cdot)`), a convex problem with a unique minimiser; the nearest wrench of
    :func:`~graspopt.programs._nearest_wrench.closure_distance` gives the start, refined as for
    force-closure grasps (:func:`refine` with ``with_origin=False``), kept inside the distance's
    certified bracket.
    """
    direction = np.asarray(result.worst_direction, dtype=float)
    if result.status not in MISSED:
        return Pending(
            grasp, result.value, direction, None, "uncertified", f"the run ended {result.status!r}"
        )
    miss = result.details.get("closure_distance")
    if miss is None:
        from ...programs._nearest_wrench import closure_distance

        miss = closure_distance(grasp, force_set)
    oracle = SupportOracle.of(grasp, force_set)
    scale = oracle.scale
    nearest = np.asarray(miss.nearest_wrench, dtype=float)
    distance = float(np.linalg.norm(nearest))
    if not distance > ACTIVE_RTOL * scale:
        return Pending(
            grasp, 0.0, direction, None, "nondifferentiable", "the origin is on the boundary"
        )
    slack = BRACKET_SLACK * distance + 2.0 * float(miss.gap) + 1e-9 * scale
    bracket = (-float(miss.distance) - slack, -float(miss.lower) + slack)
    refined = refine(
        oracle, -nearest / distance, -distance, linf, scale, bracket, with_origin=False
    )
    if isinstance(refined, str):
        status = "nondifferentiable" if refined in EDGES else "uncertified"
        return Pending(grasp, -distance, -nearest / distance, None, status, refined)
    u, value, alpha, _, _, x = refined
    face = Face(alpha[:, None], True, gap=scale)
    p = Pending(grasp, value, u, face, forces=support_forces(oracle, x))
    p.status, p.reason = "differentiable", "a unique nearest point of S, inside its face"
    return p


def local_parts(oracle: SupportOracle, u: FloatArray) -> FloatArray:
    r"""Each contact's local components :math:`B_i^\top u`, (n, k)."""
    return np.einsum("ipk,p->ik", oracle.basis, u)


def scores_and_points(
    oracle: SupportOracle, u: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The scores (n,), support points (n, p) and local components (n, k) along u."""
    local = local_parts(oracle, u)
    tangential = np.hypot(local[:, 1], local[:, 2])
    scores = local[:, 0] + oracle.mu * tangential
    force = np.zeros_like(local)
    force[:, 0] = 1.0
    unit = np.divide(
        local[:, 1:3],
        tangential[:, None],
        out=np.zeros_like(local[:, 1:3]),
        where=tangential[:, None] > 0,
    )
    force[:, 1:3] = oracle.mu[:, None] * unit
    if local.shape[1] == 4:
        scores = scores + oracle.torsion * np.abs(local[:, 3])
        force[:, 3] = oracle.torsion * np.sign(local[:, 3])
    points = np.einsum("ipk,ik->ip", oracle.basis, force)
    return scores, points, local


def hessians(oracle: SupportOracle, local: FloatArray) -> FloatArray:
    r"""Each contact's score Hessian :math:`H_i` (n, p, p) (see the module docstring)."""
    tangential = np.hypot(local[:, 1], local[:, 2])
    safe = np.where(tangential > 0, tangential, 1.0)
    unit = local[:, 1:3] / safe[:, None]
    projector = np.eye(2)[None] - unit[:, :, None] * unit[:, None, :]
    bt = oracle.basis[:, :, 1:3]  # (n, p, 2)
    weight = np.where(tangential > 0, oracle.mu / safe, 0.0)[:, None, None]
    return weight * np.einsum("ipa,iab,iqb->ipq", bt, projector, bt)


SELECT_RTOLS = (1e-8, 1e-6, 1e-4, 1e-3)
"""Tolerances (fractions of the set's scale) tried in turn to tell active contacts from the rest
at the run's direction, which is optimal only to the run's tolerance; the first whose refined
solution is consistent at :data:`ACTIVE_RTOL` is kept."""


EDGE_ACTIVE = "a contact is on the edge of being active"
EDGE_WEIGHT = "a contact's weight at the foot point is at the end of its range"
EDGE_DISC = "the foot point's force is on the edge of a friction disc or torsion range"
EDGE_TOUCH = "an active contact's friction disc or torsion range touches the face at its edge"
EDGES = (EDGE_ACTIVE, EDGE_WEIGHT, EDGE_DISC, EDGE_TOUCH)
"""The reasons that name a kink of Q (status ``"nondifferentiable"``); any other failure of the
refinement leaves the derivative ``"uncertified"``."""


def refine(
    oracle: SupportOracle,
    u: FloatArray,
    value: float,
    linf: bool,
    scale: float,
    bracket: tuple[float, float] = (-math.inf, math.inf),
    *,
    with_origin: bool = True,
) -> tuple[FloatArray, float, FloatArray, FloatArray, float, FloatArray] | str:
    """Newton on the optimality conditions: ``(u, Q, alpha, local, curvature)`` or a reason.

    ``alpha`` (n,) is each contact's weight at the foot point (0 for the inactive ones), ``x``
    (n, k) its local force; the reason says why no consistent solution was found.
    ``curvature`` is the least eigenvalue of the reduced Hessian on the tangent space of the
    conditions.
    """
    reason = "no contact is active"
    for rtol in SELECT_RTOLS:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            out = _refine_with(oracle, u, value, linf, scale, rtol * scale, with_origin)
        if isinstance(out, str):
            reason = out if reason not in EDGES else reason
            continue
        if not bracket[0] <= out[1] <= bracket[1]:
            reason = "Newton left the run's certified bracket"
            continue
        if not out[4] > 0:
            reason = "the second-order condition fails here"
            continue
        return out
    return reason


@dataclass
class Layout:
    """Which contacts take part in the face, and how (see :func:`_refine_with`)."""

    free: np.ndarray  # (n,) bool: a free weight (L1 active, L-infinity kink) with a score row
    full: np.ndarray  # (n,) bool: weight 1 (L-infinity, positive score)
    flat: np.ndarray  # (n,) bool: u_t = 0, the whole friction disc in the face (2 unknowns)
    level: np.ndarray  # (n,) bool: u_tau = 0, the whole torsion range in the face (1 unknown)
    target: float  # (the free contacts' scores are target * t)

    @property
    def taking_part(self) -> np.ndarray:
        return self.free | self.full

    def slots(self) -> list[tuple[int, str, int]]:
        """The unknowns after (u, t): (contact, kind, width) for kinds alpha, disc, twist."""
        out = []
        for i in np.flatnonzero(self.taking_part):
            if self.free[i]:
                out.append((int(i), "alpha", 1))
            if self.flat[i]:
                out.append((int(i), "disc", 2))
            if self.level[i]:
                out.append((int(i), "twist", 1))
        return out


def _layout(
    oracle: SupportOracle, u: FloatArray, linf: bool, select: float, with_origin: bool = True
) -> Layout | None:
    scores, _, local = scores_and_points(oracle, u)
    if linf and not with_origin:  # (the 0-less sum: every contact pushes in full)
        free, full = np.zeros(scores.size, dtype=bool), np.ones(scores.size, dtype=bool)
    elif linf:
        free, full = np.abs(scores) <= select, scores > select
    else:
        free, full = scores >= float(scores.max()) - select, np.zeros(scores.size, dtype=bool)
    if not np.any(free | full):
        return None
    part = free | full
    flat = part & (np.hypot(local[:, 1], local[:, 2]) <= select) & (oracle.mu > 0)
    level = np.zeros_like(flat)
    if local.shape[1] == 4:
        level = part & (np.abs(local[:, 3]) <= select) & (oracle.torsion > 0)
    return Layout(free, full, flat, level, 0.0 if linf else 1.0)


def _local_forces(
    oracle: SupportOracle,
    layout: Layout,
    local: FloatArray,
    weights: FloatArray,
    extra: dict[tuple[int, str], FloatArray],
) -> FloatArray:
    """Each contact's local force (n, k) at the current unknowns."""
    n, k = local.shape
    x = np.zeros((n, k))
    tangential = np.hypot(local[:, 1], local[:, 2])
    for i in np.flatnonzero(layout.taking_part):
        a = weights[i]
        x[i, 0] = a
        if layout.flat[i]:
            x[i, 1:3] = oracle.mu[i] * extra[(int(i), "disc")]
        elif tangential[i] > 0:
            x[i, 1:3] = a * oracle.mu[i] * local[i, 1:3] / tangential[i]
        if k == 4:
            if layout.level[i]:
                x[i, 3] = oracle.torsion[i] * extra[(int(i), "twist")][0]
            else:
                x[i, 3] = a * oracle.torsion[i] * np.sign(local[i, 3])
    return x


def _refine_with(
    oracle: SupportOracle,
    u: FloatArray,
    value: float,
    linf: bool,
    scale: float,
    select: float,
    with_origin: bool = True,
) -> tuple[FloatArray, float, FloatArray, FloatArray, float, FloatArray] | str:
    r""":func:`refine` with the contacts told apart at ``select``.

    :math:`L_1`: the contacts within ``select`` of the best score take part, each with a free
    weight and :math:`s_i(u) = t`; :math:`L_\infty`: those above ``select`` with weight 1, those
    within ``select`` of 0 (a kink of :math:`\max(0, s_i)`) with a free weight in [0, 1] and
    :math:`s_i(u) = 0`. A contact with :math:`u_{t,i} = 0` has its whole friction disc in the
    face (its tangential force :math:`\mu z`, :math:`\lVert z\rVert < \alpha`, is two more
    unknowns, with :math:`B_{t,i}^\top u = 0`); likewise the torsion range when
    :math:`u_{\tau,i} = 0`.
    """
    layout = _layout(oracle, u, linf, select, with_origin)
    if layout is None:
        return "no contact is active"
    slots = _slots_start(oracle, layout, u, value)
    if slots is None:
        return "the foot point's forces are not unique here"
    weights, extra = slots
    t, p = value, u.size
    order = layout.slots()
    width = sum(w for _, _, w in order)
    for _ in range(NEWTON_STEPS):
        _, _, local = scores_and_points(oracle, u)
        residual, jacobian = _conditions(oracle, layout, order, u, t, weights, extra, local)
        if np.abs(residual).max() <= NEWTON_RTOL * scale:
            break
        if not (np.all(np.isfinite(residual)) and np.all(np.isfinite(jacobian))):
            return "Newton did not converge on the optimality conditions"
        try:
            step = np.linalg.solve(jacobian, -residual)
        except np.linalg.LinAlgError:
            return "the optimality conditions are singular here"
        u = u + step[:p]
        t = t + step[p]
        at = p + 1
        for i, kind, w in order:
            if kind == "alpha":
                weights[i] += step[at]
            else:
                extra[(i, kind)] = extra[(i, kind)] + step[at : at + w]
            at += w
        assert at == p + 1 + width
    else:
        return "Newton did not converge on the optimality conditions"
    u = u / np.linalg.norm(u)
    if not (np.all(np.isfinite(u)) and math.isfinite(t)):
        return "Newton did not converge on the optimality conditions"
    scores, _, local = scores_and_points(oracle, u)
    reason = _consistent(
        oracle, layout, scores, local, t, weights, extra, linf and with_origin, scale
    )
    if reason:
        return reason
    x = _local_forces(oracle, layout, local, weights, extra)
    curvature = reduced_curvature(oracle, layout, order, u, t, weights, extra, local)
    return u, float(t), weights.copy(), local, curvature, x


def _slots_start(
    oracle: SupportOracle, layout: Layout, u: FloatArray, t: float
) -> tuple[FloatArray, dict[tuple[int, str], FloatArray]] | None:
    """The unknowns' first values: least squares of the foot point, linear in them at fixed u."""
    _, _, local = scores_and_points(oracle, u)
    _, p, k = oracle.basis.shape
    weights = layout.full.astype(float)
    columns, keys = [], []
    rest = np.zeros(p)
    tangential = np.hypot(local[:, 1], local[:, 2])
    for i in (int(j) for j in np.flatnonzero(layout.taking_part)):
        curved = np.zeros(k)
        curved[0] = 1.0
        if not layout.flat[i] and tangential[i] > 0:
            curved[1:3] = oracle.mu[i] * local[i, 1:3] / tangential[i]
        if k == 4 and not layout.level[i]:
            curved[3] = oracle.torsion[i] * np.sign(local[i, 3])
        point = oracle.basis[i] @ curved
        if layout.free[i]:
            columns.append(point)
            keys.append((i, "alpha", 0))
        else:
            rest += point
        if layout.flat[i]:
            for c in (1, 2):
                columns.append(oracle.mu[i] * oracle.basis[i][:, c])
                keys.append((i, "disc", c - 1))
        if layout.level[i]:
            columns.append(oracle.torsion[i] * oracle.basis[i][:, 3])
            keys.append((i, "twist", 0))
    extra = {(i, kind): np.zeros(w) for i, kind, w in layout.slots() if kind != "alpha"}
    if columns:
        C = np.array(columns).T
        solved = np.linalg.lstsq(C, t * u - rest, rcond=None)[0]
        for (i, kind, c), value in zip(keys, solved, strict=True):
            if kind == "alpha":
                weights[i] = value
            else:
                extra[(i, kind)][c] = value
    return weights, extra


def _conditions(
    oracle: SupportOracle,
    layout: Layout,
    order: list[tuple[int, str, int]],
    u: FloatArray,
    t: float,
    weights: FloatArray,
    extra: dict[tuple[int, str], FloatArray],
    local: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """The residual and Jacobian of the optimality conditions in ``(u, t, slots)``."""
    _, p, k = oracle.basis.shape
    x = _local_forces(oracle, layout, local, weights, extra)
    foot = np.einsum("ipk,ik->p", oracle.basis, x)
    H = hessians(oracle, local)
    curved_weights = np.where(layout.taking_part & ~layout.flat, weights, 0.0)
    size = p + 1 + sum(w for _, _, w in order)
    residual = np.zeros(size)
    jacobian = np.zeros((size, size))
    residual[:p] = foot - t * u
    jacobian[:p, :p] = np.einsum("i,ipq->pq", curved_weights, H) - t * np.eye(p)
    jacobian[:p, p] = -u
    residual[p] = 0.5 * (u @ u - 1.0)
    jacobian[p, :p] = u
    at = p + 1
    tangential = np.hypot(local[:, 1], local[:, 2])
    for i, kind, w in order:
        B = oracle.basis[i]
        if kind == "alpha":
            point = np.zeros(k)
            point[0] = 1.0
            if not layout.flat[i] and tangential[i] > 0:
                point[1:3] = oracle.mu[i] * local[i, 1:3] / tangential[i]
            if k == 4 and not layout.level[i]:
                point[3] = oracle.torsion[i] * np.sign(local[i, 3])
            jacobian[:p, at] = B @ point
            # the score row: its smooth parts only (a flat part is held at 0 by its own rows)
            residual[at] = point @ local[i] - layout.target * t
            jacobian[at, :p] = B @ point
            jacobian[at, p] = -layout.target
        elif kind == "disc":
            jacobian[:p, at : at + 2] = oracle.mu[i] * B[:, 1:3]
            residual[at : at + 2] = local[i, 1:3]
            jacobian[at : at + 2, :p] = B[:, 1:3].T
        else:
            jacobian[:p, at] = oracle.torsion[i] * B[:, 3]
            residual[at] = local[i, 3]
            jacobian[at, :p] = B[:, 3]
        at += w
    return residual, jacobian


def _consistent(
    oracle: SupportOracle,
    layout: Layout,
    scores: FloatArray,
    local: FloatArray,
    t: float,
    weights: FloatArray,
    extra: dict[tuple[int, str], FloatArray],
    linf: bool,
    scale: float,
) -> str:
    """Why the refined solution does not describe a unique face strictly inside, or ''."""
    tight = ACTIVE_RTOL * scale
    others = ~layout.taking_part
    if np.any(others) and scores[others].max() >= (0.0 if linf else t) - tight:
        return EDGE_ACTIVE
    if linf and np.any(layout.full) and scores[layout.full].min() <= tight:
        return EDGE_ACTIVE
    free = layout.free
    if np.any(free) and (
        weights[free].min() <= WEIGHT_FLOOR or (linf and weights[free].max() >= 1 - WEIGHT_FLOOR)
    ):
        return EDGE_WEIGHT
    tangential = np.hypot(local[:, 1], local[:, 2])
    part = layout.taking_part
    if np.any(part & ~layout.flat & (tangential <= tight) & (oracle.mu > 0)):
        return EDGE_TOUCH
    for (i, _), value in extra.items():
        if np.linalg.norm(value) >= weights[i] * (1 - WEIGHT_FLOOR):
            return EDGE_DISC
    if local.shape[1] == 4 and np.any(
        part & ~layout.level & (np.abs(local[:, 3]) <= tight) & (oracle.torsion > 0)
    ):
        return EDGE_TOUCH
    return ""


def reduced_curvature(
    oracle: SupportOracle,
    layout: Layout,
    order: list[tuple[int, str, int]],
    u: FloatArray,
    t: float,
    weights: FloatArray,
    extra: dict[tuple[int, str], FloatArray],
    local: FloatArray,
) -> float:
    r"""The least eigenvalue of the Lagrangian's Hessian in u on the conditions' tangent space.

    The Hessian is :math:`\sum_i \alpha_i H_i - tI` (the curved contacts' score Hessians); the
    tangent space is the null space of the conditions' rows in u (the sphere, the score rows and
    the flat parts' rows).
    """
    p = u.size
    _, jacobian = _conditions(oracle, layout, order, u, t, weights, extra, local)
    constraint = jacobian[p:, :p]
    _, sv, vt = np.linalg.svd(constraint)
    rank = int(np.sum(sv > 1e-12 * max(float(sv[0]), 1e-300)))
    basis = vt[rank:].T
    if basis.shape[1] == 0:
        return math.inf
    hessian = jacobian[:p, :p]
    return float(np.linalg.eigvalsh(basis.T @ hessian @ basis).min())


def support_forces(oracle: SupportOracle, x: FloatArray) -> ActiveForces:
    """The active forces of local forces ``x`` (n, k) (frame-free tangents)."""
    mu = np.where(oracle.mu > 0, oracle.mu, 1.0)
    tangential = x[:, 1:3] / mu[:, None]
    torsion = x[:, 3] if x.shape[1] == 4 else np.zeros(x.shape[0])
    return ActiveForces(x[:, 0].copy(), tangential, torsion, "free")


__all__ = ["CURVED_CAP", "curved_start", "refine"]
