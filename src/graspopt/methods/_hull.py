r"""The convex-hull reference: the paper's construction, a thin wrapper over qhull.

* :math:`W_{L_1} = \operatorname{conv}(\{0\} \cup \{w_{ij}\})`
* :math:`W_{L_\infty} = W_1 \oplus \dots \oplus W_n`, :math:`W_i = \operatorname{conv}(\{0, w_{i1},
  \dots, w_{im}\})` (the 0 must be in each :math:`W_i`: the bound is "at most 1", not "equal to 1").
  Per-contact limits :math:`b_i` scale :math:`W_i` by :math:`b_i`.

:math:`Q` is the smallest distance from the origin to a facet hyperplane, or 0 when the origin is
not strictly inside (that includes wrench sets of lower dimension, where qhull would fail).

The Minkowski sum has up to :math:`(m+1)^n` points; it is pruned to the hull's vertices after every
contact, and refused with :class:`~graspopt.ProblemTooLargeError` once a step would exceed
:data:`HULL_POINT_LIMIT` points. Use ``method="exact"`` beyond it.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..core._arrays import FloatArray, IntArray
from ..core._forcesets import L1, ForceSet
from ..core._grasp import Grasp
from ..core._tolerances import FORCE_CLOSURE_RTOL, RANK_RTOL, null_direction, scaling_metric
from ..core._wrench import primitive_wrenches
from ..errors import InvalidGraspError, ProblemTooLargeError, SolverError
from ._result import QualityResult

HULL_POINT_LIMIT = 7_000
"""Largest point set the hull reference accepts: the L1 point set, or one Minkowski step of the
L∞ sum before pruning. 4 contacts × 8 edges (L∞: 6,561 points, about 460,000 facets) take about
12 s here; 4 × 16 (83,521 points) took 11 minutes and 1.1 GB, so it is refused."""


def _span(points: FloatArray) -> tuple[int, FloatArray]:
    """Rank of the point set and an orthonormal basis (rows) of its linear span."""
    _, sv, vt = np.linalg.svd(points, full_matrices=False)
    if sv.size == 0 or sv[0] == 0:
        return 0, vt[:0]
    rank = int(np.sum(sv > RANK_RTOL * sv[0]))
    return rank, vt[:rank]


def _flat_rank(scaled: FloatArray) -> int:
    """The rank of a scaled point set, counting a thin direction only where it is flat.

    :func:`_span` drops a direction whose singular value is below :data:`RANK_RTOL` of the
    largest, which grows with the square root of the number of points: a set with an inradius
    above the force-closure tolerance could be called flat (two antipodal planar contacts with
    μ = 1e-8: inradius 1.2e-10 > 1e-10 in scaled units, rank 2 by the ratio). A dropped direction
    counts as flat only when every point lies within :data:`FORCE_CLOSURE_RTOL` of the span, the
    same bound the verdict uses: no set with a larger inradius is flat, and a flat one's inradius
    is at most it.
    """
    rank, _ = _span(scaled)
    p = scaled.shape[1]
    if rank < p:
        dropped = np.linalg.svd(scaled, full_matrices=False)[2][rank:]
        if np.abs(scaled @ dropped.T).max() > FORCE_CLOSURE_RTOL:
            return p
    return rank


def prune_to_vertices(points: FloatArray) -> FloatArray:
    """The points that are vertices of their convex hull (all points if qhull cannot tell).

    The hull is taken inside the linear span of the points (they contain the origin), so
    lower-dimensional partial Minkowski sums are pruned too.
    """
    rank, basis = _span(points)
    if rank == 0:
        return points[:1]
    from scipy.spatial import ConvexHull, QhullError

    coords = points @ basis.T
    if rank == 1:
        return points[[int(np.argmin(coords[:, 0])), int(np.argmax(coords[:, 0]))]]
    try:
        return points[ConvexHull(coords).vertices]
    except QhullError:
        return np.unique(points, axis=0)


def minkowski_points(sets: list[FloatArray], limit: int = HULL_POINT_LIMIT) -> FloatArray:
    """Vertices of the Minkowski sum of the convex hulls of ``sets``, pruned after every step."""
    acc = np.zeros((1, sets[0].shape[1]))
    for i, pts in enumerate(sets):
        size = acc.shape[0] * pts.shape[0]
        if size > limit:
            raise ProblemTooLargeError(
                f"the hull reference would need {size:,} points after contact {i} "
                f"(limit HULL_POINT_LIMIT = {limit:,}); use method='exact', which needs no hull"
            )
        acc = prune_to_vertices((acc[:, None, :] + pts[None, :, :]).reshape(-1, acc.shape[1]))
    return acc


def hull_points(
    force_set: ForceSet, wrenches: FloatArray, limit: int = HULL_POINT_LIMIT
) -> FloatArray:
    """The point set whose convex hull is the wrench set of ``force_set`` (wrenches: (n, m, p))."""
    n, _, p = wrenches.shape
    zero = np.zeros((1, p))
    if isinstance(force_set, L1):
        if n * wrenches.shape[1] + 1 > limit:
            raise ProblemTooLargeError(
                f"the hull reference would need {n * wrenches.shape[1] + 1:,} points "
                f"(limit HULL_POINT_LIMIT = {limit:,}); use method='exact', which needs no hull"
            )
        return np.vstack([zero, wrenches.reshape(-1, p)])
    limits = force_set.contact_limits(n)
    if limits is None:
        raise InvalidGraspError(
            f"the hull reference handles the l1, linf and weighted force sets, not {force_set.name!r}; "
            "use method='exact'"
        )
    return minkowski_points(
        [np.vstack([zero, b * w]) for b, w in zip(limits, wrenches, strict=False)], limit
    )


DUPLICATE_RTOL = 1e-12
"""Points closer than this (relative to the set's scale, in scaled coordinates) are merged before
qhull sees them: near-duplicates make qhull fail (QH6271 dupridge), and merging them moves the hull
by at most this much."""


def merge_near_duplicates(points: FloatArray, rtol: float = DUPLICATE_RTOL) -> FloatArray:
    """``points`` without the rows that lie near an earlier row.

    A row is dropped when it lies within ``rtol`` times the largest coordinate of an earlier row.
    The result is a subset, so its hull is inside the original one. Rows that repeat an earlier
    one exactly go first, by sorting (a cluster of k coincident rows would give the pair search
    k²/2 pairs: 6,000 coincident wrenches took 630 MB).
    """
    scale = float(np.abs(points).max(initial=0.0))
    if points.shape[0] < 2 or scale == 0:
        return points
    from scipy.spatial import cKDTree

    _, first = np.unique(points, axis=0, return_index=True)
    points = points[np.sort(first)]
    pairs = cKDTree(points).query_pairs(rtol * scale, output_type="ndarray")
    drop = np.unique(pairs.max(axis=1)) if pairs.size else np.zeros(0, dtype=np.int64)
    return np.delete(points, drop, axis=0)


def nearest_facet(
    points: FloatArray, metric: FloatArray | None = None
) -> tuple[float, FloatArray, dict[str, Any]]:
    """Signed distance from the origin to the nearest facet hyperplane of ``conv(points)``.

    Returns ``(q, normal, info)``: ``q > 0`` when the origin is strictly inside, and ``normal`` the
    facet's outward unit normal (so ``normal . x <= q`` on the hull). A set of lower dimension gives
    ``q = 0``, a normal to its span and ``info["degenerate"] = True``.

    The hull is built in the scaled coordinates ``y = metric * x`` (see
    :func:`~graspopt.core._tolerances.scaling_metric`), where rank and duplicate tests do not depend
    on units, and its facets are measured in the original ones. qhull is asked once more with
    joggled input (option ``QJ``) when it fails — then the answer is the hull of slightly moved
    points, accurate to the joggle rather than to rounding, and ``info["qhull"]`` says so; if it
    fails again a :class:`~graspopt.SolverError` says so — a qhull failure is never reported as a
    verdict.
    """
    p = points.shape[1]
    d = np.ones(p) if metric is None else metric
    scaled = merge_near_duplicates(points * d)
    rank = _flat_rank(scaled)
    info: dict[str, Any] = {"points": int(points.shape[0])}
    if rank < p:
        info["reason"] = f"the wrench set spans only {rank} of {p} dimensions"
        info["degenerate"] = True
        info["scaled_inradius"] = 0.0
        normal = null_direction(scaled) * d
        return 0.0, normal / np.linalg.norm(normal), info
    equations, vertices = _qhull(scaled, info)
    normals = equations[:, :-1] * d  # the facet planes in the original coordinates
    length = np.linalg.norm(normals, axis=1)
    distances = -equations[:, -1] / length
    k = int(np.argmin(distances))
    info["scaled_inradius"] = float((-equations[:, -1]).min())
    info["facets"] = int(distances.size)
    info["vertices"] = int(vertices)
    return float(distances[k]), normals[k] / length[k], info


def _qhull(points: FloatArray, info: dict[str, Any]) -> tuple[FloatArray, int]:
    """The hull's facet equations ``[n, -b]`` (``n . x <= b``, unit ``n``) and vertex count.

    When qhull fails on the points as they are, it is asked again with joggled input (``QJ``), and
    each facet of that hull is refitted to the points themselves (:func:`refitted_facets`).
    """
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
        return hull.equations, int(hull.vertices.size)
    except QhullError as first:
        try:
            hull = ConvexHull(points, qhull_options="QJ")
        except QhullError as exc:
            raise SolverError(
                f"qhull could not build the hull of {points.shape[0]} points, even with joggled "
                f"input: {str(exc).splitlines()[0].strip()}"
            ) from exc
        info["qhull"] = (
            "joggled input (QJ), its facets refitted to the points, after: "
            f"{str(first).splitlines()[0].strip()}"
        )
        return refitted_facets(points, hull.simplices, hull.equations), int(hull.vertices.size)


REFIT_CHUNK = 4096
"""Facets refitted at a time (the support values take chunk × points floats)."""


def refitted_facets(points: FloatArray, simplices: IntArray, joggled: FloatArray) -> FloatArray:
    r"""Facet equations of a joggled hull, moved back onto the points qhull was given.

    qhull's ``QJ`` moves every point by a random amount (about 1e-11 of the set's size, more when
    it must retry) and returns the hull of the moved points: its distances are off by the joggle,
    not by rounding (2.5e-7 on a 256-edge soft tetrahedron). Each facet's vertices are points of
    the set; the hyperplane through the *unmoved* vertices has the unit normal :math:`n` of least
    singular value of the centred vertices (oriented as the joggled facet's), and its offset is
    the exact support value :math:`b = h(n) = \max_x n \cdot x` over all the points. Every
    refitted equation is a supporting hyperplane of the true hull, so no distance is below the
    true one; a facet of the true hull, triangulated by the joggle, is found again exactly (its
    vertices lie on it), so the smallest refitted distance is the true one to rounding.
    """
    facets = points[simplices]  # (F, p, p): each facet's p vertices
    centred = facets - facets.mean(axis=1, keepdims=True)
    normals = np.linalg.svd(centred)[2][:, -1, :]
    flip = np.einsum("fj,fj->f", normals, joggled[:, :-1]) < 0
    normals[flip] *= -1.0
    offsets = np.empty(len(normals))
    for start in range(0, len(normals), REFIT_CHUNK):
        block = normals[start : start + REFIT_CHUNK]
        offsets[start : start + REFIT_CHUNK] = (block @ points.T).max(axis=1)
    return np.column_stack([normals, -offsets])


def hull_quality(
    grasp: Grasp, force_set: ForceSet, *, limit: int = HULL_POINT_LIMIT
) -> QualityResult:
    r"""Q by the wrench set's convex hull (the reference every other method is checked against).

    Parameters
    ----------
    grasp : Grasp
        A grasp with polyhedral cones (``cone="pyramid"``, or any planar or frictionless grasp).
    force_set : ForceSet
        :class:`~graspopt.L1`, :class:`~graspopt.LInf` or :class:`~graspopt.Weighted`.
    limit : int
        Refuse when the point set (a Minkowski step of L∞) would exceed this many points.

    Returns
    -------
    QualityResult
        ``status`` ``"optimal"``, ``"not_force_closure"`` (Q at most the force-closure tolerance
        :math:`\tau`) or ``"degenerate"`` (a lower-dimensional wrench set).
    """
    start = time.perf_counter()
    if isinstance(limit, bool) or not isinstance(limit, (int, np.integer)) or limit < 1:
        raise InvalidGraspError(f"limit must be a positive integer, got {limit!r}")
    if not grasp.is_polyhedral:
        raise InvalidGraspError(
            "the hull reference needs polyhedral friction cones: cone='exact' has infinitely many "
            "generators. Use cone='pyramid' or method='exact'"
        )
    force_set.check(grasp.n_contacts)
    wrenches = primitive_wrenches(grasp)
    flat = wrenches.reshape(-1, wrenches.shape[2])
    # (the Minkowski pruning is done in scaled coordinates too)
    metric = scaling_metric(force_set.reach(wrenches).reshape(flat.shape))
    points = hull_points(force_set, wrenches * metric, int(limit)) / metric
    q, normal, info = nearest_facet(points, metric)
    tau = FORCE_CLOSURE_RTOL  # (on the inradius in the scaled coordinates, as the exact method)
    info["tau"] = tau
    inradius = info.pop("scaled_inradius")
    closure = inradius > tau and q > 0
    status = (
        "optimal" if closure else "degenerate" if info.get("degenerate") else "not_force_closure"
    )
    if not closure:
        info.setdefault(
            "reason",
            f"the scaled inradius {inradius:.3g} is not above the force-closure "
            f"tolerance {tau:.3g} (Q = {q:.3g})",
        )
    value = q if closure else 0.0
    return QualityResult(
        value=value,
        lower=value,
        upper=value if closure else max(q, 0.0),
        force_closure=closure,
        norm=force_set.name,
        method="hull",
        worst_direction=normal,
        seconds=time.perf_counter() - start,
        status=status,
        scaled_lower=inradius,
        scaled_upper=inradius,
        details=info,
    )
