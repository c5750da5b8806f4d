r"""Exact, certified quality without the full hull: an expanding inner polytope.

:math:`Q = \min_{\|u\|=1} h_W(u)` is found by growing a polytope :math:`P \subset W` from support
points, in the manner of the expanding-polytope algorithm (and of Zheng 2013's incremental
scheme for grasp quality):

1. Start from the simplex spanned by :math:`0 \in W` and support points :math:`w^*(u)` chosen so
   that each adds a new dimension; if none does, W is lower-dimensional and :math:`Q = 0`.
2. Take the facet of P nearest the origin, with outward normal :math:`u` and offset :math:`b`.
   Since :math:`P \subset W`, the ball of radius :math:`b` lies in W, and any direction bounds
   Q from above:

   .. math:: \text{lower} = \max(0, b) \;\le\; Q \;\le\; \text{upper} = \min_{\text{queried } u} h_W(u).

3. If :math:`h_W(u) - b \le` ``tol`` :math:`\cdot\,` upper, stop: the facet supports W (to the
   tolerance). Otherwise add :math:`w^*(u)`, which lies strictly beyond that facet, and repeat.

Only the support function is needed: closed forms for L1, L∞ and weighted sets with pyramids,
exact cones and soft fingers, and a small LP in the normal forces for general polyhedral sets.
For polyhedral W, support points are vertices of W, so the loop ends, exact to rounding; for
exact cones it converges to ``tol``. When ``upper`` drops to zero the grasp is not force closure
and :math:`u` separates W from the outside (:math:`u^\top w \le 0` on W). A curved W that still
has the origin outside the polytope after :data:`CLOSURE_CHECK_AFTER` steps is put to the
force-closure program once, whose dual gives that u where the loop would only creep towards it.
"""

from __future__ import annotations

import time
from dataclasses import replace
from functools import cache

import numpy as np
import scipy.linalg
from scipy.linalg.lapack import dgeqp3 as geqp3

from ..core.arrays import FloatArray
from ..core.forcesets import L1, ForceSet
from ..core.grasp import Grasp
from ..core.support_function import SupportOracle
from ..core.tolerances import FORCE_CLOSURE_RTOL, RANK_RTOL
from ..programs.closure import CLOSURE_LP_TOL, closure_certificate
from ..programs.support_program import SupportProgram
from .hull import hull_quality
from .polytope import InnerPolytope, PolytopeError
from .result import QualityResult

POLYHEDRAL_TOL = 1e-10
"""Default relative gap for polyhedral wrench sets (pyramids): exact to rounding."""

SMOOTH_TOL = 1e-6
"""Default relative gap for exact cones and soft fingers."""

MAX_ITERATIONS = 20_000

SEPARATED = "a direction u with h(u) <= 0: every achievable wrench has u.w <= 0"
ON_BOUNDARY = "the origin lies on the boundary of the wrench set"

CLOSURE_CHECK_AFTER = 50
"""A curved wrench set (exact cones, soft fingers) whose polytope still has the origin on or
outside its surface after this many iterations is put to the force-closure program once. Where
the origin lies on the boundary of a curved W, the support values only creep towards 0 (1e-3,
1e-4, 1e-5 after 100, 300, 1000 iterations on a measured grasp) and no h(u) <= 0 would be found;
the program decides at once, and its dual gives the separating direction."""

MAX_REBUILDS = 100
"""Stop (status ``"stalled"``, bracket kept) once the polytope has needed this many qhull rebuilds."""

Oracle = SupportOracle | SupportProgram
"""What the exact method asks: ``support_point(u)``, ``support_points(U)``, ``scale``, ``wrench_dim``."""


SMALL_PLANAR_POINTS = 200
"""A planar polyhedral wrench set with at most this many hull points is solved by its full hull:
in three dimensions qhull on a few dozen points is the cheapest exact method there is."""


def _small_planar(grasp: Grasp, force_set: ForceSet) -> bool:
    if grasp.wrench_dim != 3 or not grasp.is_polyhedral:
        return False
    # (the L-infinity Minkowski hull needs a qhull call per contact: no faster than the loop)
    return (
        isinstance(force_set, L1)
        and grasp.n_contacts * grasp.n_generators + 1 <= SMALL_PLANAR_POINTS
    )


def _via_hull(grasp: Grasp, force_set: ForceSet, start: float) -> QualityResult:
    reference = hull_quality(grasp, force_set)
    return replace(
        reference,
        method="exact",
        seconds=time.perf_counter() - start,
        details={**reference.details, "via": "full hull (small planar wrench set)", "kernel": None},
    )


@cache
def axis_directions(p: int) -> FloatArray:
    """:math:`\\pm e_1, \\dots, \\pm e_p` as rows."""
    return np.vstack([np.eye(p), -np.eye(p)])


def initial_simplex(oracle: Oracle) -> tuple[FloatArray | None, FloatArray]:
    """A full-dimensional simplex of points of W with 0 as a vertex, or ``(None, v)``.

    The candidates are the support points along :math:`\\pm e_k`; the p kept are those a
    QR factorisation with column pivoting (LAPACK ``geqp3``) picks, each the farthest from the
    span of those before it: greedy Gram–Schmidt, with :math:`|R_{kk}|` the distance. Missing
    dimensions are filled by asking for the support points along a normal ``v`` of the span and
    its opposite; if both lie in the span, W lies in :math:`v^\\perp` and ``v`` is returned as
    the certificate.
    """
    p = oracle.wrench_dim
    tol = RANK_RTOL * max(oracle.scale, 1e-300)
    candidates = oracle.support_points(axis_directions(p))
    while True:
        qr, pivots, _, _, _ = geqp3(candidates.T)
        pivots = pivots - 1  # (LAPACK counts from 1)
        rank = int(np.count_nonzero(np.abs(qr.diagonal()) > tol))
        if rank == p:
            return np.vstack([np.zeros((1, p)), candidates[pivots[:p]]]), np.zeros(p)
        q = scipy.linalg.qr(candidates[pivots[:rank]].T)[0]
        normal = q[:, rank]  # orthogonal to the span of the kept candidates
        pair = oracle.support_points(np.vstack([normal, -normal]))
        if np.max(np.abs(pair @ normal)) <= tol:
            return None, normal
        candidates = np.vstack([candidates, pair])


def _separating_direction(
    grasp: Grasp, oracle: Oracle, solver: str | None
) -> tuple[FloatArray, float] | None:
    """``(u, h(u))`` with h(u) within the force-closure floor of 0 when the force-closure program
    finds the grasp not force closure and its dual gives such a u; else ``None``."""
    margin, direction = closure_certificate(grasp, solver)
    if margin > CLOSURE_LP_TOL or direction is None:
        return None
    signed = np.vstack([direction, -direction])
    values = np.array([float(u @ oracle.support_point(u)) for u in signed])
    k = int(np.argmin(values))
    if values[k] > FORCE_CLOSURE_RTOL * oracle.scale:
        return None  # (the dual is not accurate enough to certify: let the polytope go on)
    return signed[k], max(0.0, float(values[k]))


def exact_quality(
    grasp: Grasp,
    force_set: ForceSet,
    *,
    tol: float | None = None,
    max_iterations: int = MAX_ITERATIONS,
    solver: str | None = None,
) -> QualityResult:
    """Q with a certified bracket, by the expanding inner polytope (see the module docstring).

    Parameters
    ----------
    grasp : Grasp
    force_set : ForceSet
    tol : float, optional
        Relative gap ``(upper - lower) / upper`` at which to stop. Default
        :data:`POLYHEDRAL_TOL` for pyramids, :data:`SMOOTH_TOL` for exact cones.
    max_iterations : int
        Stop with ``status="max_iterations"`` (and the bracket reached) after this many steps.
    solver : str, optional
        Evaluate the support function with :class:`~graspopt.programs.SupportProgram` on this
        backend instead of the closed forms (slower; the cross-check, and solver studies).
    """
    start = time.perf_counter()
    if solver is None and _small_planar(grasp, force_set):
        return _via_hull(grasp, force_set, start)
    oracle: Oracle = (
        SupportOracle.of(grasp, force_set)
        if solver is None
        else SupportProgram(grasp, force_set, solver)
    )
    if tol is None:
        tol = POLYHEDRAL_TOL if grasp.is_polyhedral else SMOOTH_TOL
    closure_floor = FORCE_CLOSURE_RTOL * oracle.scale
    kernel: str | None = None  # the polytope step's kernel, once a polytope is built

    def result(
        lower: float, upper: float, direction: FloatArray, status: str, it: int, **details: object
    ) -> QualityResult:
        # force closure is certified by a positive lower bound (or by convergence)
        zero = status in ("not_force_closure", "degenerate")
        closure = not zero and (status == "optimal" or lower > 0)
        return QualityResult(
            value=0.0 if zero else 0.5 * (lower + upper),
            lower=0.0 if zero else lower,
            upper=0.0 if zero else upper,
            force_closure=closure,
            norm=force_set.name,
            method="exact",
            solver=None if solver is None else oracle.backend.name,  # type: ignore[union-attr]
            worst_direction=direction,
            seconds=time.perf_counter() - start,
            iterations=it,
            status=status,
            details={"kernel": kernel, **details},
        )

    simplex, normal = initial_simplex(oracle)
    if simplex is None:
        return result(
            0.0,
            0.0,
            normal,
            "degenerate",
            0,
            reason="the wrench set lies in a hyperplane: u.w = 0 for all w (u = worst_direction)",
        )
    try:
        poly = InnerPolytope(simplex)
        kernel = poly.kernel_name
    except PolytopeError:
        return result(
            0.0,
            0.0,
            normal,
            "degenerate",
            0,
            reason="the wrench set is flat to rounding (its starting simplex has no volume)",
        )
    upper, best = np.inf, simplex[1] / np.linalg.norm(simplex[1])
    lower, it = 0.0, 0
    status = "optimal"
    for it in range(1, max_iterations + 1):
        f = poly.nearest()
        u, offset = poly.plane(f)
        point = oracle.support_point(u)
        h = float(u @ point)
        if h < upper:
            upper, best = h, u
        if upper <= closure_floor:
            return result(
                0.0,
                0.0,
                best,
                "not_force_closure",
                it,
                reason=SEPARATED,
                support_value=upper,
                vertices=poly.vertices.shape[0],
            )
        if offset > 0 and upper - offset <= tol * upper:
            # the certificate: that facet's plane recomputed exactly from its vertices (the
            # incremental planes carry rounding), and still the nearest
            offset = poly.refresh(f)
            if poly.nearest() == f and upper - offset <= tol * upper:
                lower = offset
                break
            continue
        lower = max(0.0, offset)
        if it == CLOSURE_CHECK_AFTER and offset <= 0 and not grasp.is_polyhedral:
            separated = _separating_direction(grasp, oracle, solver)
            if separated is not None:
                u, h = separated
                certificate = "the dual of the force-closure program"
                return result(
                    0.0,
                    0.0,
                    u,
                    "not_force_closure",
                    it,
                    reason=SEPARATED,
                    support_value=h,
                    certificate=certificate,
                )
        try:
            grew = poly.add(point, seed=f)
        except PolytopeError as exc:  # pragma: no cover - qhull could not rebuild
            return result(lower, upper, best, "numerical_trouble", it, reason=str(exc))
        if poly.rebuilds > MAX_REBUILDS:  # rounding defeats the updates: stop with the bracket
            return result(
                lower,
                upper,
                best,
                "stalled",
                it,
                rebuilds=poly.rebuilds,
                reason="the inner polytope kept needing rebuilds (a nearly flat wrench set)",
            )
        if not grew:  # no facet sees the support point: P's facet supports W to rounding
            if offset > 0:
                break
            return result(0.0, 0.0, best, "not_force_closure", it, reason=ON_BOUNDARY)
    else:
        status = "max_iterations"
    stats = {"vertices": poly.vertices.shape[0], "facets": poly.n_facets, "rebuilds": poly.rebuilds}
    return result(lower, upper, best, status, it, tol=tol, **stats)
