r"""The point of a pyramid grasp's 0-less wrench set nearest the origin, by Wolfe's algorithm.

The set is that of :mod:`._nearest_wrench`: :math:`S = \operatorname{conv}\{w_{ij}\}` for
:math:`L_1`, :math:`S = C_1 \oplus \dots \oplus C_n` with :math:`C_i = \operatorname{conv}_j
\{w_{ij}\}` for :math:`L_\infty`. Both are polytopes whose linear minimisation is a closed form,

.. math:: \operatorname*{arg\,min}_{s \in S} x^\top s =
          \begin{cases} w_{ij},\ (i, j) = \operatorname{arg\,min} x^\top w_{ij} & L_1 \\
          \sum_i w_{i j_i},\ j_i = \operatorname{arg\,min}_j x^\top w_{ij} & L_\infty, \end{cases}

so Wolfe's minimum-norm-point algorithm (P. Wolfe, "Finding the nearest point in a polytope",
Math. Programming 11, 1976) applies without a solver: it keeps a *corral*, at most p + 1 affinely
independent vertices of S, whose affine hull's point nearest the origin is inside their hull, and
adds the vertex the current point's hyperplane is violated by most, until none is. It ends in
finitely many steps at the exact nearest point (to rounding), a few dozen small NumPy calls: a
hundred times less than the QP on OSQP.

The answer certifies itself the way :class:`~._nearest_wrench.ClosureDistance` does: x lies in S,
so :math:`D \le \lVert x\rVert`, and :math:`D \ge \min_{s \in S} u^\top s` at
:math:`u = x/\lVert x\rVert`, in closed form. ``None`` when the bracket does not close (the origin
in S or on its boundary, rounding at a degenerate corral): the caller then solves the QP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray

MAX_STEPS = 200
"""Major and minor steps of Wolfe's algorithm at most (p + 1 points in 6-D need a few dozen)."""

OPTIMALITY_RTOL = 1e-12
r"""The point is optimal when :math:`\lVert x\rVert^2 - \min_s x^\top s` is at most this times the
largest squared vertex norm."""

CERTIFIED_RTOL = 1e-9
"""The bracket must close to this fraction of the largest primitive wrench, the tolerance of the
QP's own certificate (:data:`~._nearest_wrench.DISTANCE_ATOL`)."""

WEIGHT_ATOL = 1e-14
"""An affine weight at most this leaves the corral (the nearest point left its hull)."""


@dataclass(frozen=True)
class NearestPoint:
    r"""The nearest point of S, its certified bracket and the vertices that hold it.

    ``lower <= D <= distance``; ``point`` is :math:`x`, ``weights`` (n, m) the generator weights
    of x (summing to 1 for :math:`L_1`, to 1 per contact for :math:`L_\infty`).
    """

    point: FloatArray
    distance: float
    lower: float
    weights: FloatArray

    @property
    def gap(self) -> float:
        """``distance - lower``."""
        return self.distance - self.lower


def nearest_point(wrenches: FloatArray, linf: bool) -> NearestPoint | None:
    """The point of S nearest the origin (see the module docstring); ``None`` if not certified.

    Parameters
    ----------
    wrenches : ndarray, (n, m, p)
        The primitive wrenches.
    linf : bool
        The Minkowski sum of the contacts' hulls (else the hull of all of them).
    """
    n, m, p = wrenches.shape
    scale = float(np.abs(wrenches).max(initial=0.0))
    if not scale > 0:
        return None
    flat = wrenches.reshape(n * m, p)
    picks = [_vertex(wrenches, flat, flat.sum(axis=0), linf)]
    corral = np.array([_point(wrenches, flat, picks[0], linf)])
    lam = np.ones(1)
    x = corral[0]
    big = float((corral[0] ** 2).sum())
    for _ in range(MAX_STEPS):
        pick = _vertex(wrenches, flat, x, linf)
        v = _point(wrenches, flat, pick, linf)
        big = max(big, float(v @ v))
        if float(x @ x) - float(x @ v) <= OPTIMALITY_RTOL * big or len(picks) > p:
            break
        if pick in picks:
            break
        picks.append(pick)
        corral = np.vstack([corral, v])
        lam = np.append(lam, 0.0)
        corral, lam, picks = _minor_cycles(corral, lam, picks)
        keep = lam > WEIGHT_ATOL
        corral, lam = corral[keep], lam[keep] / lam[keep].sum()
        picks = [q for q, k in zip(picks, keep, strict=True) if k]
        x = lam @ corral
    return _certified(wrenches, flat, x, lam, picks, linf, scale)


def _minor_cycles(
    corral: FloatArray, lam: FloatArray, picks: list[tuple[int, ...]]
) -> tuple[FloatArray, FloatArray, list[tuple[int, ...]]]:
    """Wolfe's minor cycles: move towards the corral's affine minimiser, dropping vertices."""
    picks = list(picks)
    for _ in range(MAX_STEPS):
        mu = _affine_minimiser(corral)
        if mu is None:
            break
        if mu.min() > WEIGHT_ATOL:
            return corral, mu, picks
        out = mu <= WEIGHT_ATOL
        theta = float(np.min(lam[out] / np.maximum(lam[out] - mu[out], 1e-300)))
        lam = lam + min(max(theta, 0.0), 1.0) * (mu - lam)
        drop = int(np.flatnonzero(out)[np.argmin(lam[out])])
        keep = np.ones(lam.size, dtype=bool)
        keep[drop] = False
        corral, lam = corral[keep], np.maximum(lam[keep], 0.0)
        del picks[drop]
        lam = lam / lam.sum()
    return corral, lam, picks


def _affine_minimiser(corral: FloatArray) -> FloatArray | None:
    r"""The weights :math:`\mu` (summing to 1) of the corral's affine point nearest the origin."""
    k = corral.shape[0]
    kkt = np.ones((k + 1, k + 1))
    kkt[:k, :k] = corral @ corral.T
    kkt[k, k] = 0.0
    rhs = np.zeros(k + 1)
    rhs[k] = 1.0
    try:
        solved = np.linalg.solve(kkt, rhs)
    except np.linalg.LinAlgError:
        return None
    return solved[:k] if np.all(np.isfinite(solved)) else None


def _vertex(wrenches: FloatArray, flat: FloatArray, x: FloatArray, linf: bool) -> tuple[int, ...]:
    """The indices of the vertex of S least along x: one flat index (L1) or one per contact."""
    if linf:
        return tuple(np.argmin(wrenches @ x, axis=1).tolist())
    return (int(np.argmin(flat @ x)),)


def _point(wrenches: FloatArray, flat: FloatArray, pick: tuple[int, ...], linf: bool) -> FloatArray:
    """The vertex of S with the indices ``pick``."""
    if linf:
        return wrenches[np.arange(wrenches.shape[0]), list(pick)].sum(axis=0)
    return flat[pick[0]]


def _certified(
    wrenches: FloatArray,
    flat: FloatArray,
    x: FloatArray,
    lam: FloatArray,
    picks: list[tuple[int, ...]],
    linf: bool,
    scale: float,
) -> NearestPoint | None:
    """The answer with its closed-form bracket, if it closes (see the module docstring)."""
    distance = float(np.linalg.norm(x))
    if not distance > CERTIFIED_RTOL * scale:
        return None
    u = x / distance
    lower = float((wrenches @ u).min(axis=1).sum()) if linf else float((flat @ u).min())
    if not distance - lower <= CERTIFIED_RTOL * scale:
        return None
    n, m, _ = wrenches.shape
    weights = np.zeros((n, m))
    for w, pick in zip(lam, picks, strict=True):
        if linf:
            weights[np.arange(n), list(pick)] += w
        else:
            weights.reshape(-1)[pick[0]] += w
    return NearestPoint(x, distance, max(lower, 0.0), weights)


__all__ = ["CERTIFIED_RTOL", "NearestPoint", "nearest_point"]
