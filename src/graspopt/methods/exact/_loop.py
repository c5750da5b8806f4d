r"""Exact, certified quality without the full hull: an expanding inner polytope.

:math:`Q = \min_{\|u\|=1} h_W(u)` is found by growing a polytope :math:`P \subset W` from support
points, in the manner of the expanding-polytope algorithm (and of Zheng 2013's incremental
scheme for grasp quality):

1. Start from the simplex spanned by :math:`0 \in W` and support points :math:`w^*(u)` chosen so
   that each adds a new dimension; if none does, W is lower-dimensional and :math:`Q = 0`. (For
   L∞ and weighted sets with pyramids, the support points of the one-contact subset
   :math:`W_1 = \operatorname{conv}(0, b_i w_{ij}) \subset W`, which has W's span:
   :meth:`~graspopt.core._support_function.SupportOracle.one_contact_subset`: small points near
   the origin, from which the expansion reaches W's vertices where they are needed, rather than
   W's extreme points along the axes, far from the nearest facet. At 4 × 8 L∞, force-closure
   grasps end with 18 % fewer facets, and misses are decided in 5.5 steps instead of 12.3.)
2. Take the facet of P nearest the origin, with outward unit normal :math:`u` and distance
   :math:`b` (with closed-form support, while the origin is still a vertex of P, the facet
   through it along which W is thinnest instead: :func:`origin_facet`; on 200 seeded 4-contact
   exact-cone grasps it decides 65 of the 75 misses at L1, 26 of 78 at L∞, before the
   force-closure check, against 50 and 6 without). Since :math:`P \subset W`, the
   ball of radius :math:`\min_f b_f` lies in W, and any direction bounds Q from above:

   .. math:: \text{lower} = \max_k \min_f b_f^{(k)} \;\le\; Q \;\le\;
             \text{upper} = \min_{\text{queried } u} h_W(u).

3. If :math:`h_W(u) - b \le` ``tol`` :math:`\cdot\,` upper, stop: the facet supports W (to the
   tolerance). Otherwise add :math:`w^*(u)`, which lies beyond that facet, and repeat.

**Why the bracket is a theorem.** ``upper`` is a minimum of closed-form support values, each an
upper bound on Q by definition. ``lower`` is the largest, over the run, of the distance from the
origin to the nearest facet plane of the polytope at that moment: every facet's plane is computed
from its own vertices (support points, which lie in W), the facets form a closed surface around
an interior point, so the ball of that radius lies inside conv(vertices) ⊂ W — and P only grows,
so a radius certified once stays certified, whatever rounding later does to the facet structure.

**Coordinates.** The polytope is grown in scaled coordinates :math:`y = D w` that bring the force
and torque parts of the wrenches to unit size (:func:`~graspopt.core._tolerances.scaling_metric`):
its geometry, visibility tests and tolerances are then independent of the units and of
:math:`\lambda`, while distances and support values are measured in the original metric. A grasp
and the same grasp scaled by :math:`s` with :math:`\lambda / s^2` have the same wrenches and the
same Q; a grasp whose torques dwarf its forces (contacts at 10¹² with :math:`\lambda = 1`) is
handled like any other.

**Force closure** is decided in the scaled coordinates, where "a ball around the origin" means the
same at any units: the grasp is force closure when the scaled wrench set :math:`DW` certainly
contains a ball of radius :math:`\tau` = :data:`~graspopt.core._tolerances.FORCE_CLOSURE_RTOL`
(its inradius bound ``scaled_lower`` > :math:`\tau`), not force closure when some scaled
support value certainly is at most :math:`\tau` (``scaled_upper`` ≤ :math:`\tau`),
and undecided (``None``) in between — only when a run stops early. A grasp that is not force
closure stops as soon as such a direction is found, and it is the certificate. A curved W (exact cones, soft fingers) whose polytope does not yet
contain the ball of radius :math:`\tau` after :data:`CLOSURE_CHECK_AFTER` steps is checked
once: first against two pyramid grasps (:func:`sandwich_grasps`) — if the pyramid around the
cones misses, its separating u is checked against the cones' support function; if the inscribed
pyramid is force closure there is no miss to find and the loop goes on — then by the
force-closure program, whose dual gives that u where the loop would only creep towards it; when
the dual is not accurate enough to certify :math:`h(u) \le \tau`, finer pyramids that contain
the cones (:data:`OUTER_PYRAMID_EDGES`) give it instead.

Only the support function is needed: closed forms for L1, L∞ and weighted sets with pyramids,
exact cones and soft fingers, and a small LP in the normal forces for general polyhedral sets.
For polyhedral W, support points are vertices of W, so the loop ends, exact to rounding; for
exact cones it converges to ``tol``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from functools import cache
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from ...core._arrays import FloatArray
from ...core._forcesets import L1, ForceSet
from ...core._grasp import Grasp
from ...core._support_function import SupportOracle
from ...core._tolerances import FORCE_CLOSURE_RTOL, RANK_RTOL, scaling_metric
from ...core._wrench import primitive_wrenches
from ...errors import InvalidGraspError, SolverError
from .._hull import hull_quality
from .._result import QualityResult
from ._bracket import SEPARATED, Bracket, bracket_result
from ._polytope import NOISE_RTOL, InnerPolytope, PolytopeError, PolytopeTimeout
from ._settings import (
    MAX_ITERATIONS,
    POLYHEDRAL_TOL,
    SMOOTH_TOL,
    STATUSES,
    TIME_LIMIT,
    check_exact_options,
)
from ._step import KERNELS

CLOSURE_CHECK_AFTER = 20
"""A curved wrench set (exact cones, soft fingers) whose polytope does not yet hold the ball of
radius tau after this many iterations is checked once (:meth:`_Run.certify_miss`). Where the
origin lies on the boundary of a curved W, the support values only creep towards 0 (1e-3, 1e-4,
1e-5 after 100, 300, 1000 iterations on a measured grasp) and no h(u) <= 0 would be found; the
pyramids of :func:`sandwich_grasps` or the program decide at once, and give the separating
direction. (At 50, the soft-finger pairs of a robust-quality run that miss force closure spent two
thirds of its time, with qhull rebuilds, getting there. The two pyramids cost two runs of the
loop on pyramids; the program about 2 ms.)"""

OUTER_PYRAMID_EDGES = (16, 128, 1024)
r"""The regular pyramids with these many edges and friction :math:`\mu / \cos(\pi/E)`, which
contain the exact cones: the first is asked before the force-closure program
(:func:`sandwich_grasps`), the others when the program's dual cannot certify a miss. If such a
pyramid grasp is not force closure, neither is the cone grasp, and the pyramid's separating
direction is checked against the cone's own support function. The band this cannot decide is
:math:`1/\cos(\pi/E) - 1` of μ (5e-6 at 1,024 edges)."""

SANDWICH_TOL = 0.5
"""The ``tol`` of the pyramid runs of the force-closure check: only their verdicts are used."""

Sandwich: TypeAlias = tuple[QualityResult | None, QualityResult | None]
"""The results of the runs of :func:`sandwich_grasps` made already (``None``: not run)."""

PyramidRun: TypeAlias = Callable[[Grasp, float], QualityResult]
"""How the force-closure check runs a pyramid grasp (within the seconds given, at
:data:`SANDWICH_TOL`, under the run's force set): this loop by default, the compiled loop for a run
of the compiled loop (:func:`certify_curved_miss`)."""


def sandwich_grasps(grasp: Grasp) -> tuple[Grasp, Grasp]:
    r"""The pyramid grasps the force-closure check of exact cones asks first, in turn.

    They are the regular pyramid with ``OUTER_PYRAMID_EDGES[0]`` edges and friction
    :math:`\mu/\cos(\pi/E)` around the cones (:meth:`~graspopt.Grasp.sandwich_pyramids`),
    whose miss certifies one of the cones, and the inscribed pyramid (the grasp's own ``edges``,
    whose wrenches the scaling metric is taken from, so that its scaled coordinates are the cone
    set's), whose force closure shows there is no miss to find.
    """
    _, outer = grasp.sandwich_pyramids(OUTER_PYRAMID_EDGES[0])
    return outer, grasp.replace(cone="pyramid")


MAX_REBUILDS = 100
"""Stop (status ``"stalled"``, bracket kept) once the polytope has needed this many qhull rebuilds."""


if TYPE_CHECKING:
    from ...programs._support_program import SupportProgram

    Oracle: TypeAlias = SupportOracle | SupportProgram
    """What the exact method asks: ``support_point(u)``, ``support_points(U)``, ``wrench_dim``,
    ``sample_wrenches``."""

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


def _via_hull(grasp: Grasp, force_set: ForceSet, start: float) -> QualityResult | None:
    """The hull's answer for a small planar set, or ``None`` when the loop must decide.

    It is ``None`` when qhull could only build the hull on joggled input (accurate to the joggle,
    not to rounding) or not at all, or when the hull calls the set degenerate (its rank test, an
    SVD, can differ from the starting simplex's at the threshold): the loop decides then, as the
    compiled loop does.
    """
    try:
        reference = hull_quality(grasp, force_set)
    except SolverError:
        return None
    if "qhull" in reference.details or reference.details.get("degenerate"):
        return None
    return replace(
        reference,
        method="exact",
        seconds=time.perf_counter() - start,
        details={**reference.details, "via": "full hull (small planar wrench set)", "kernel": None},
    )


def too_few_generators(grasp: Grasp, force_set: ForceSet, start: float) -> QualityResult | None:
    r"""The answer, without building anything, for a grasp with fewer than p + 1 generators.

    Such generators (e.g. frictionless contacts, fewer than p + 1 of them) cannot positively span
    :math:`\mathbb R^p`, so the grasp is not force closure. The certificate is a u with
    :math:`u^\top w_k \le 0` for every generator: a normal to their span when they do not span
    :math:`\mathbb R^p`, else :math:`u = -G^{-1}\mathbf 1` with the generators as the rows of G
    (then :math:`u^\top w_k = -1`).
    """
    if not grasp.is_polyhedral or grasp.n_contacts * grasp.n_generators > grasp.wrench_dim:
        return None
    G = primitive_wrenches(grasp).reshape(-1, grasp.wrench_dim)  # (K, p), K <= p
    p = grasp.wrench_dim
    padded = np.vstack([G, np.zeros((p - G.shape[0], p))])
    _, sv, vt = np.linalg.svd(padded)
    if sv[-1] > RANK_RTOL * max(float(sv[0]), 1e-300):  # K = p independent generators
        u = -np.linalg.solve(G, np.ones(p))  # (rows of G are the generators: G u = -1)
        status, reason = "not_force_closure", "p generators cannot positively span R^p"
    else:
        u, status, reason = vt[-1], "degenerate", STATUSES["degenerate"]
    bracket = Bracket(lower=0.0, upper=0.0, direction=u / np.linalg.norm(u), scaled_upper=0.0)
    details = {"kernel": None, "loop": None, "tau": FORCE_CLOSURE_RTOL, "reason": reason}
    return bracket_result(bracket, status, force_set, start, details)


@cache
def axis_directions(p: int) -> FloatArray:
    r""":math:`\pm e_1, \dots, \pm e_p` as rows."""
    return np.vstack([np.eye(p), -np.eye(p)])


def greedy_span(candidates: FloatArray, tol: float) -> tuple[list[int], FloatArray]:
    """The rows a pivoted Gram–Schmidt picks, and the orthonormal basis of their span.

    Each row picked is the farthest from the span of those before (the first on ties), until none
    is farther than ``tol``. The compiled twin picks the same rows.

    Each basis vector is orthogonalised twice against those before ("twice is enough"): a row
    whose residual is 1e-8 of its size (a nearly frictionless contact, say) carries the rounding
    of the large components it lost, 1e-8 of the residual, and one more pass removes it.
    """
    residual = candidates.copy()
    p = candidates.shape[1]
    picked: list[int] = []
    basis = np.zeros((0, p))
    for _ in range(p):
        norms = np.sqrt(np.einsum("ip,ip->i", residual, residual))
        best = int(np.argmax(norms))
        if not norms[best] > tol:
            break
        q = residual[best] / norms[best]
        q = q - basis.T @ (basis @ q)
        q /= np.linalg.norm(q)
        picked.append(best)
        basis = np.vstack([basis, q])
        residual -= np.outer(residual @ q, q)
    return picked, basis


def normal_to_span(basis: FloatArray, p: int) -> FloatArray:
    """A unit vector orthogonal to the rows of ``basis``.

    It is the coordinate axis with the largest residual, made orthogonal to them (twice, as in
    :func:`greedy_span`).
    """
    residual = np.eye(p)
    for _ in range(2):
        residual = residual - (residual @ basis.T) @ basis
    norms = np.einsum("ip,ip->i", residual, residual)
    best = int(np.argmax(norms))
    return residual[best] / np.sqrt(norms[best])


def initial_simplex(oracle: Oracle, metric: FloatArray) -> tuple[FloatArray | None, FloatArray]:
    r"""A full-dimensional simplex of points of W with 0 as a vertex, or ``(None, v)``.

    The candidates are the support points along :math:`\pm e_k`, in the scaled coordinates
    ``y = metric * w``; the p kept are those a pivoted Gram–Schmidt picks (:func:`greedy_span`).
    Missing dimensions are filled by asking for the support points along a normal ``v`` of the
    span and its opposite (at most p + 1 times); if both lie in the span, W lies in
    :math:`v^\perp` and ``v`` (in the original coordinates) is returned as the certificate. The
    simplex is returned in scaled coordinates.
    """
    p = oracle.wrench_dim
    candidates = oracle.support_points(axis_directions(p)) * metric
    normal = np.zeros(p)
    for _ in range(p + 1):
        tol = RANK_RTOL * max(float(np.abs(candidates).max()), 1e-300)
        picked, basis = greedy_span(candidates, tol)
        if len(picked) == p:
            return np.vstack([np.zeros((1, p)), candidates[picked]]), np.zeros(p)
        normal_y = normal_to_span(basis, p)  # orthogonal (in y) to the span of the kept ones
        normal = normal_y * metric  # the same hyperplane, as a direction in the original w
        normal /= np.linalg.norm(normal)
        pair = oracle.support_points(np.vstack([normal, -normal])) * metric
        if np.max(np.abs(pair @ normal_y)) <= tol:
            return None, normal
        candidates = np.vstack([candidates, pair])
    return None, normal  # (rounding: the rank did not grow; report the last normal)


def origin_facet(poly: InnerPolytope, oracle: Oracle) -> int | None:
    r"""The facet to expand while the origin is still a vertex of the polytope, or ``None``.

    The origin is vertex 0 of the starting simplex. Once it is no longer a vertex the result is
    ``None`` (then the loop expands the nearest facet).

    While it is, the nearest facets all pass through the origin, at distance 0, and which of them
    is expanded decides how soon the run learns anything: of the live facets through the origin,
    the one with the least scaled support value :math:`a_f^\top D\,w^*(u_f)` (the first row on
    ties) is the direction in which the set is thinnest at the origin — where a separating
    direction (not force closure) is found soonest, and the support point that most helps bury the
    origin. Any facet's support point is a point of W, so the polytope stays inside W, and the
    bounds are unchanged: ``lower`` is still the nearest facet's distance, every ``h(u)`` asked
    bounds Q from above. The compiled loop makes the same choice (``origin_facet`` in
    ``kernel/loop.c``), for the sets with closed-form support the Python loop asks it for.
    """
    through = np.flatnonzero(poly.alive & (poly.facets[:, 0] == 0))
    if through.size == 0:
        return None
    normals = poly.normals[through]
    scaled = normals * poly.metric
    directions = scaled / np.sqrt(np.einsum("fp,fp->f", scaled, scaled))[:, None]
    points = oracle.support_points(directions) * poly.metric
    return int(through[int(np.argmin(np.einsum("fp,fp->f", normals, points)))])


def exact_quality(
    grasp: Grasp,
    force_set: ForceSet,
    *,
    tol: float | None = None,
    max_iterations: int = MAX_ITERATIONS,
    time_limit: float = TIME_LIMIT,
    solver: str | None = None,
    kernel: str | None = None,
) -> QualityResult:
    """Q with a certified bracket, by the expanding inner polytope (see the module docstring).

    Parameters
    ----------
    grasp : Grasp
    force_set : ForceSet
    tol : float, optional
        Relative gap ``(upper - lower) / upper`` at which to stop, in [0, 1). Default
        :data:`POLYHEDRAL_TOL` for pyramids, :data:`SMOOTH_TOL` for exact cones.
    max_iterations : int
        Stop with ``status="max_iterations"`` (and the bracket reached) after this many steps.
    time_limit : float
        Stop with ``status="time_limit"`` after this many seconds (default :data:`TIME_LIMIT`).
    solver : str, optional
        Evaluate the support function with :class:`~graspopt.programs.SupportProgram` on this
        backend instead of the closed forms (slower; the cross-check, and solver studies). Every
        answer is made rigorous (:mod:`graspopt.programs._rigorous`), so the bracket is still a
        theorem; an inexact solver only widens it (status ``"solver_limited"``). How many of the
        solver's own answers graspopt's check certified is in ``details["solver_answers"]``.
    kernel : {"compiled", "numpy"}, optional
        The polytope step's kernel (default :data:`~._step.DEFAULT_KERNEL`). This is the
        Python loop; :func:`graspopt.quality` runs the whole loop compiled where it can
        (:mod:`._compiled`).
    """
    start = time.perf_counter()
    tol, max_iterations, time_limit = check_exact_options(tol, max_iterations, time_limit)
    if kernel is not None and (not isinstance(kernel, str) or kernel not in KERNELS):
        raise InvalidGraspError(f"kernel={kernel!r}: choose one of {', '.join(map(repr, KERNELS))}")
    if solver is None and _small_planar(grasp, force_set):
        via_hull = _via_hull(grasp, force_set, start)
        if via_hull is not None:
            return via_hull
    few = too_few_generators(grasp, force_set, start)
    if few is not None:
        return few
    if solver is None:
        oracle: Oracle = SupportOracle.of(grasp, force_set)
    else:  # (the programs and their solvers are imported on first use)
        from ...programs._support_program import SupportProgram

        oracle = SupportProgram(grasp, force_set, solver)
    if tol is None:
        tol = POLYHEDRAL_TOL if grasp.is_polyhedral else SMOOTH_TOL
    run = _Run(grasp, force_set, oracle, solver, tol, start)
    return run.solve(max_iterations, time_limit, kernel)


def resumed_quality(
    grasp: Grasp,
    force_set: ForceSet,
    bracket: Bracket,
    vertices: FloatArray,
    *,
    metric: FloatArray,
    tol: float,
    max_iterations: int,
    time_limit: float,
    seconds: float,
) -> QualityResult:
    """The Python loop going on from a polytope the compiled loop could not update.

    The compiled loop stopped after ``bracket.iterations`` steps and ``seconds``, at a step it
    could not repair (where this loop rebuilds its polytope with qhull); ``vertices`` are its
    polytope's and the point it could not add, scaled by its ``metric``, and ``bracket`` its
    certified bracket. The polytope is rebuilt and the loop goes on for what is left of
    ``max_iterations`` and ``time_limit`` (:meth:`_Run.resume`).
    """
    start = time.perf_counter() - seconds
    run = _Run(grasp, force_set, SupportOracle.of(grasp, force_set), None, tol, start)
    run.bracket, run.metric = bracket, metric  # (the coordinates the vertices are in)
    return run.resume(vertices, bracket.iterations, max_iterations, time_limit)


def certify_curved_miss(
    grasp: Grasp,
    force_set: ForceSet,
    bracket: Bracket,
    deadline: float,
    sandwich: Sandwich | None = None,
    pyramids: PyramidRun | None = None,
) -> str | None:
    """The force-closure check of a curved set, for a run of the compiled loop.

    The compiled loop stops a curved set still undecided after :data:`CLOSURE_CHECK_AFTER` steps
    (with the bracket so far) where this loop makes its force-closure check: this is that check,
    :meth:`_Run.certify_miss`, on the compiled loop's ``bracket`` (updated in place on a miss);
    ``sandwich`` holds the results of the :func:`sandwich_grasps` if they were run already, and
    ``pyramids`` runs the pyramid grasps the check asks (by default this loop).
    """
    run = _Run(grasp, force_set, SupportOracle.of(grasp, force_set), None, SMOOTH_TOL, 0.0)
    run.bracket = bracket
    if pyramids is not None:
        run.pyramids = pyramids
    return run.certify_miss(deadline, sandwich)


class _Run:
    """One evaluation of the exact method: the loop, and the result it ends with."""

    def __init__(
        self,
        grasp: Grasp,
        force_set: ForceSet,
        oracle: Oracle,
        solver: str | None,
        tol: float,
        start: float,
    ) -> None:
        self.grasp, self.force_set, self.oracle = grasp, force_set, oracle
        self.solver, self.tol, self.start = solver, tol, start
        sample = np.asarray(oracle.sample_wrenches)
        self.metric = scaling_metric(sample)
        self.tau = FORCE_CLOSURE_RTOL  # (in the scaled coordinates)
        self.bracket = Bracket()
        self.details: dict[str, Any] = {"kernel": None, "tol": tol, "tau": self.tau}
        # (closed-form support, as in the compiled loop: a support value from a solver is a solve)
        self._by_origin = solver is None
        self.pyramids: PyramidRun = self._python_pyramid_run
        # (the set whose support points build the starting simplex: for L-infinity and weighted
        # sets, the one-contact subset)
        subset = oracle.one_contact_subset() if isinstance(oracle, SupportOracle) else None
        self.simplex_oracle: Oracle = oracle if subset is None else subset

    def support(self, u: FloatArray) -> tuple[FloatArray, float]:
        r"""A point of W along u and an upper bound on :math:`h_W(u)`.

        They are the closed-form support point and its value, or a solver's answer made rigorous
        (:meth:`~graspopt.programs._support_program.SupportProgram.answer`).
        """
        if isinstance(self.oracle, SupportOracle):
            point = self.oracle.support_point(u)
            return point, float(u @ point)
        answer = self.oracle.answer(u)
        return answer.point, answer.bound

    def solve(self, max_iterations: int, time_limit: float, kernel: str | None) -> QualityResult:
        simplex, normal = initial_simplex(self.simplex_oracle, self.metric)
        if simplex is None:
            if self.solver is not None and not self._flat_along(normal):
                return self._finish("solver_limited")
            return self._zero(normal, "degenerate", reason=STATUSES["degenerate"])
        try:
            poly = InnerPolytope(simplex, self.metric, kernel)
        except PolytopeError:
            return self._zero(normal, "degenerate", reason="the starting simplex has no volume")
        self.details.update(kernel=poly.kernel_name, loop="python")
        self.bracket.direction = poly.direction(poly.nearest())[0]
        return self._iterate(poly, 1, max_iterations, self.start + time_limit)

    def resume(
        self, vertices: FloatArray, done: int, max_iterations: int, time_limit: float
    ) -> QualityResult:
        """Go on after ``done`` steps of the compiled loop from its polytope and bracket.

        ``vertices`` (scaled, the starting simplex first) are the compiled loop's polytope and
        the point its step could not add, rebuilt here by qhull, as this loop rebuilds its own
        polytope where a step tears; the bracket (``self.bracket``) is the compiled loop's.
        """
        try:
            poly = InnerPolytope.rebuilt(vertices, self.metric)
        except PolytopeError as exc:
            self.details["reason"] = str(exc).splitlines()[0]
            return self._finish("stalled")
        self.details.update(kernel=poly.kernel_name, loop="python", resumed_after=done)
        return self._iterate(poly, done + 1, max_iterations, self.start + time_limit)

    def _iterate(
        self, poly: InnerPolytope, first: int, max_iterations: int, deadline: float
    ) -> QualityResult:
        """The loop's steps ``first`` .. ``max_iterations`` on ``poly`` (see the module docstring)."""
        b = self.bracket
        for it in range(first, max_iterations + 1):
            b.iterations = it
            nearest = poly.nearest()
            b.bound_below(poly.direction(nearest)[1])  # (every plane from its vertices: certified)
            through_origin = origin_facet(poly, self.oracle) if self._by_origin else None
            f = nearest if through_origin is None else through_origin
            u, offset = poly.direction(f)
            point, h = self.support(u)
            b.bound_above(h, u, self.metric)
            if b.scaled_upper <= self.tau:
                return self._zero(b.direction, "not_force_closure", reason=SEPARATED, poly=poly)
            if b.lower > 0 and b.upper - b.lower <= self.tol * b.upper:
                return self._result("optimal", poly)
            if self.solver is not None and float(u @ point) - offset <= h - float(u @ point):
                # the point adds no more than the solver's own error along u: nothing to learn
                return self._result("optimal", poly)
            y = point * self.metric
            if poly.beyond(f, y) <= NOISE_RTOL * max(poly.scale, 1.0):
                # the facet supports W to rounding: nothing more to learn along u
                return self._result("optimal", poly)
            undecided = float(poly.offsets[nearest]) <= self.tau  # (the nearest facet, scaled)
            if it == CLOSURE_CHECK_AFTER and undecided and not self.grasp.is_polyhedral:
                certificate = self.certify_miss(deadline)
                if certificate is not None:
                    return self._zero(
                        None,
                        "not_force_closure",
                        reason=SEPARATED,
                        poly=poly,
                        certificate=certificate,
                    )
            try:
                poly.add(y, seed=f, deadline=deadline)
            except PolytopeTimeout:
                return self._result("time_limit", poly)
            except PolytopeError as exc:
                self.details["reason"] = str(exc).splitlines()[0]
                return self._result("stalled", poly)
            if poly.rebuilds > MAX_REBUILDS:
                self.details["reason"] = "the inner polytope kept needing rebuilds"
                return self._result("stalled", poly)
            if time.perf_counter() > deadline:
                return self._result("time_limit", poly)
        return self._result("max_iterations", poly)

    def certify_miss(self, deadline: float, sandwich: Sandwich | None = None) -> str | None:
        """How a miss of a curved set still undecided was certified, or ``None``.

        This is the check at :data:`CLOSURE_CHECK_AFTER` steps (``sandwich``: see
        :meth:`_separating_direction`). On a certified miss the bracket takes the separating
        direction and its support value.
        """
        separated = self._separating_direction(deadline, sandwich)
        if separated is None:
            return None
        u, value, certificate = separated
        self.bracket.bound_above(value, u, self.metric)
        self.bracket.direction = u
        return certificate

    def _separating_direction(
        self, deadline: float, sandwich: Sandwich | None = None
    ) -> tuple[FloatArray, float, str] | None:
        """``(u, h(u), how)`` with ``h(u) <= tau``, or ``None``.

        The bound is certified by the cone's own support function. For exact cones the pyramids
        of :func:`sandwich_grasps` are asked first (``sandwich``: the results of those run
        already, ``None`` for one not run): when the one around the cones misses, its separating
        direction is checked; when the inscribed one certainly holds the ball of radius tau, so
        does W, which contains it, in the same scaled coordinates, and no u has h(u) at most tau —
        there is no miss to find. Then the force-closure program's dual is tried, and the finer
        pyramids around the cones.
        """
        from ...programs._closure import CLOSURE_LP_TOL, closure_certificate

        curved = self.solver is None and self.grasp.cone == "exact"
        outer_edges: tuple[int, ...] = OUTER_PYRAMID_EDGES if curved else ()
        if outer_edges:
            known = sandwich or (None, None)
            outer = known[0] or self._pyramid_run(0, deadline)
            if outer is None:
                return None  # (no time left)
            found = self._outer_miss(outer, outer_edges[0])
            if found is not None or outer.force_closure is None:
                return found
            inner = known[1] or self._pyramid_run(1, deadline)
            if inner is None or inner.force_closure is True:
                return None
            outer_edges = outer_edges[1:]
        margin, direction = closure_certificate(self.grasp, self.solver)
        if margin <= CLOSURE_LP_TOL and direction is not None:
            dual = self._certified_miss(np.vstack([direction, -direction]))
            if dual is not None:
                return (*dual, "the dual of the force-closure program")
        for edges in outer_edges:
            left = deadline - time.perf_counter()
            if left <= 0:
                return None
            _, pyramid = self.grasp.sandwich_pyramids(edges)
            r = self.pyramids(pyramid, left)
            found = self._outer_miss(r, edges)
            if found is not None or r.force_closure is None:
                return found
        return None

    def _pyramid_run(self, side: int, deadline: float) -> QualityResult | None:
        """The run of ``sandwich_grasps(grasp)[side]`` (``None`` if the deadline passes first)."""
        left = deadline - time.perf_counter()
        if left <= 0:
            return None
        pyramid = sandwich_grasps(self.grasp)[side]
        return self.pyramids(pyramid, left)

    def _python_pyramid_run(self, pyramid: Grasp, seconds: float) -> QualityResult:
        """The Python loop on a pyramid grasp of the force-closure check (:data:`PyramidRun`)."""
        return exact_quality(pyramid, self.force_set, tol=SANDWICH_TOL, time_limit=seconds)

    def _outer_miss(self, outer: QualityResult, edges: int) -> tuple[FloatArray, float, str] | None:
        r"""The separating direction of a missing pyramid grasp around the cones, if certified."""
        if outer.force_closure is not False or outer.worst_direction is None:
            return None
        found = self._certified_miss(outer.worst_direction[None, :])
        if found is None:
            return None
        return (*found, f"the {edges}-edge pyramid around the cones misses too")

    def _certified_miss(self, candidates: FloatArray) -> tuple[FloatArray, float] | None:
        """The candidate u with the least :math:`h(u)`, if that is at most tau once scaled."""
        values = np.array([self.support(u)[1] for u in candidates])
        k = int(np.argmin(values))
        if values[k] / float(np.linalg.norm(candidates[k] / self.metric)) > self.tau:
            return None  # (not accurate enough to certify: let the polytope go on)
        return candidates[k], float(values[k])

    def _flat_along(self, normal: FloatArray) -> bool:
        """Whether the solver's bounds confirm that W lies in the hyperplane normal to ``normal``.

        Its points alone cannot: an inexact solver's point may fall short of the support.
        """
        for u in (normal, -normal):
            self.bracket.bound_above(self.support(u)[1], u, self.metric)
        return self.bracket.scaled_upper <= self.tau

    def _result(self, status: str, poly: InnerPolytope) -> QualityResult:
        self.details.update(vertices=poly.n_vertices, facets=poly.n_facets, rebuilds=poly.rebuilds)
        self.bracket.scaled_lower = poly.scaled_inradius()
        b = self.bracket
        if status == "optimal" and self.solver is not None:
            if not (b.lower > 0 and b.upper - b.lower <= self.tol * b.upper):
                status = "solver_limited"  # (the polytope is done; the solver's bounds are not)
        return self._finish(status)

    def _zero(
        self,
        direction: FloatArray | None,
        status: str,
        *,
        poly: InnerPolytope | None = None,
        **details: Any,
    ) -> QualityResult:
        self.details.update(details)
        if poly is not None:
            self.details.update(vertices=poly.n_vertices, rebuilds=poly.rebuilds)
        if direction is not None:
            self.bracket.direction = direction
        return self._finish(status)

    def _finish(self, status: str) -> QualityResult:
        solver = None
        if not isinstance(self.oracle, SupportOracle):
            solver = self.oracle.backend.name
            self.details["solver_answers"] = self.oracle.answers_checked()
        return bracket_result(
            self.bracket, status, self.force_set, self.start, self.details, solver=solver
        )
