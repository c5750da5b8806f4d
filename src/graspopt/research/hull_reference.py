"""A solver-free reference for the distance from a point to the convex hull of points.

It uses no optimisation solver: qhull's facets and exact projections onto every face of the
visible ones.

It checks :func:`graspopt.programs.closure_distance` (``tests/test_nearest_wrench.py``,
``benchmarks/bench_osqp.py``); like the hull method, it is for small point sets only (every face
of every visible facet is tried).

The nearest point of a polytope to a point y outside it lies in the relative interior of a face of
a facet that y sees. Each facet of qhull's triangulated hull is a simplex; projecting y onto the
affine hull of every subset of a visible simplex's vertices, and keeping the projections whose
barycentric coordinates are non-negative, lists points of the polytope among which is the nearest.
A lower-dimensional point set is first written in coordinates of its affine hull (the distance
across it adds in quadrature).
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import ArrayLike

from ..core._arrays import FloatArray

BARYCENTRIC_SLACK = 1e-12
"""Barycentric coordinates this far below 0 still count as inside a face (rounding)."""

RANK_RTOL = 1e-10
"""Singular values below this fraction of the largest do not span the point set."""


def hull_distance(points: ArrayLike, y: ArrayLike | None = None) -> float:
    """Euclidean distance from ``y`` (default the origin) to the convex hull of ``points`` (K, p).

    Examples
    --------
    >>> round(hull_distance([[1.0, 1.0], [1.0, -1.0], [2.0, 0.0]]), 12)
    1.0
    >>> round(hull_distance([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0]], [0.0, 0.0, 1.0]), 12)  # across
    1.414213562373
    """
    X = np.asarray(points, dtype=float)
    target = np.zeros(X.shape[1]) if y is None else np.asarray(y, dtype=float)
    centre = X.mean(axis=0)
    _, sv, vt = np.linalg.svd(X - centre, full_matrices=False)
    rank = int(np.sum(sv > RANK_RTOL * max(sv[0], 1e-300))) if sv.size else 0
    basis = vt[:rank].T  # (p, r)
    offset = target - centre
    inside = basis.T @ offset
    across = float(np.linalg.norm(offset - basis @ inside))
    if rank == 0:
        return across
    Y = (X - centre) @ basis
    within = _distance_full(Y, inside) if rank > 1 else _distance_interval(Y[:, 0], inside[0])
    return float(np.hypot(across, within))


def _distance_interval(values: FloatArray, y: float) -> float:
    return float(max(values.min() - y, y - values.max(), 0.0))


def _distance_full(Y: FloatArray, y: FloatArray) -> float:
    import scipy.spatial

    hull = scipy.spatial.ConvexHull(Y)
    heights = hull.equations[:, :-1] @ y + hull.equations[:, -1]
    if np.all(heights <= 0):
        return 0.0
    best = np.inf
    seen: set[tuple[int, ...]] = set()
    for simplex in hull.simplices[heights > 0]:
        for size in range(1, simplex.size + 1):
            for face in itertools.combinations(sorted(simplex.tolist()), size):
                if face in seen:
                    continue
                seen.add(face)
                best = min(best, _face_distance(Y[list(face)], y))
    return float(best)


def _face_distance(V: FloatArray, y: FloatArray) -> float:
    """Distance to the projection of y on the affine hull of the rows of V.

    It is the distance if the projection lies in their convex hull, else infinity.
    """
    if V.shape[0] == 1:
        return float(np.linalg.norm(V[0] - y))
    D = (V[1:] - V[0]).T  # (r, k-1)
    coef, *_ = np.linalg.lstsq(D, y - V[0], rcond=None)
    bary = np.concatenate([[1.0 - coef.sum()], coef])
    if np.any(bary < -BARYCENTRIC_SLACK):
        return np.inf
    return float(np.linalg.norm(V[0] + D @ coef - y))


__all__ = ["hull_distance"]
