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
finitely many steps at the exact nearest point (to rounding). Here it runs on a whole stack of
grasps at once: each corral is p + 1 slots with a mask, each affine minimiser one batched solve,
a few dozen NumPy calls for the stack, far less than one QP on OSQP a grasp.

The answer certifies itself the way :class:`~._nearest_wrench.ClosureDistance` does: x lies in S,
so :math:`D \le \lVert x\rVert`, and :math:`D \ge \min_{s \in S} u^\top s` at
:math:`u = x/\lVert x\rVert`, in closed form. A point within :data:`CERTIFIED_RTOL` of the origin
comes back with the bracket :math:`[0, \lVert x\rVert]` (the origin in S or on its boundary, to
rounding); ``None`` when the bracket does not close otherwise (rounding at a degenerate corral):
the caller then solves the QP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._arrays import BoolArray, FloatArray, IntArray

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
    return nearest_points(wrenches[None], linf)[0]


def nearest_points(wrenches: FloatArray, linf: bool) -> list[NearestPoint | None]:
    """:func:`nearest_point` of each grasp of a stack (G, n, m, p), all at once."""
    state = _Corrals.start(wrenches, linf)
    for _ in range(MAX_STEPS):
        if state.done.all():
            break
        state.major_step()
    return [
        _certified(wrenches[g], state.x[g], state.lam[g], state.picks[g], state.active[g], linf)
        for g in range(wrenches.shape[0])
    ]


@dataclass
class _Corrals:
    """Every grasp's corral: p + 1 slots of vertices (their indices, points, weights, a mask)."""

    wrenches: FloatArray  # (G, n, m, p)
    linf: bool
    points: FloatArray  # (G, K, p)
    picks: IntArray  # (G, K, n): each slot's generator per contact (L1: the flat index, n = 1)
    lam: FloatArray  # (G, K)
    active: BoolArray  # (G, K)
    x: FloatArray  # (G, p)
    big: FloatArray  # (G,): the largest squared vertex norm met
    done: BoolArray  # (G,)

    @classmethod
    def start(cls, wrenches: FloatArray, linf: bool) -> _Corrals:
        G, _, _, p = wrenches.shape
        K = p + 1
        pick, point = _vertices(wrenches, wrenches.reshape(G, -1, p).sum(axis=1), linf)
        picks = np.zeros((G, K, pick.shape[1]), dtype=np.int64)
        picks[:, 0] = pick
        points = np.zeros((G, K, p))
        points[:, 0] = point
        lam = np.zeros((G, K))
        lam[:, 0] = 1.0
        active = np.zeros((G, K), dtype=bool)
        active[:, 0] = True
        big = (point**2).sum(axis=1)
        done = ~(np.abs(wrenches).max(axis=(1, 2, 3)) > 0)
        return cls(wrenches, linf, points, picks, lam, active, point.copy(), big, done)

    def major_step(self) -> None:
        """Add each live grasp's most violated vertex to its corral, then its minor cycles."""
        pick, v = _vertices(self.wrenches, self.x, self.linf)
        self.big = np.maximum(self.big, (v**2).sum(axis=1))
        xx = (self.x**2).sum(axis=1)
        optimal = xx - np.einsum("gp,gp->g", self.x, v) <= OPTIMALITY_RTOL * self.big
        repeated = np.any(self.active & np.all(self.picks == pick[:, None, :], axis=2), axis=1)
        full = self.active.all(axis=1)
        self.done |= optimal | repeated | full
        live = ~self.done
        if not live.any():
            return
        slot = np.argmin(self.active, axis=1)  # (the first free slot)
        rows = np.flatnonzero(live)
        self.picks[rows, slot[rows]] = pick[rows]
        self.points[rows, slot[rows]] = v[rows]
        self.lam[rows, slot[rows]] = 0.0
        self.active[rows, slot[rows]] = True
        self.minor_cycles(live)
        self.x = np.einsum("gk,gkp->gp", self.lam, self.points)

    def minor_cycles(self, live: BoolArray) -> None:
        """Move towards each corral's affine minimiser, dropping the vertices that leave it."""
        moving = live.copy()
        for _ in range(MAX_STEPS):
            if not moving.any():
                return
            mu, solved = _affine_minimisers(self.points, self.active)
            self.done |= moving & ~solved  # (a singular corral: stop where it is)
            moving &= solved
            inside = np.all(~self.active | (mu > WEIGHT_ATOL), axis=1)
            arrived = moving & inside
            self.lam[arrived] = mu[arrived]
            moving &= ~inside
            if not moving.any():
                return
            out = self.active & (mu <= WEIGHT_ATOL) & moving[:, None]
            ratio = np.where(out, self.lam / np.maximum(self.lam - mu, 1e-300), np.inf)
            theta = np.clip(ratio.min(axis=1), 0.0, 1.0)[:, None]
            stepped = self.lam + theta * (mu - self.lam)
            self.lam = np.where(moving[:, None], np.where(self.active, stepped, 0.0), self.lam)
            drop = np.argmin(np.where(out, self.lam, np.inf), axis=1)
            rows = np.flatnonzero(moving)
            self.active[rows, drop[rows]] = False
            self.lam[rows, drop[rows]] = 0.0
            kept = np.where(self.active, np.maximum(self.lam, 0.0), 0.0)
            self.lam = np.where(moving[:, None], kept / kept.sum(axis=1)[:, None], self.lam)


def _affine_minimisers(points: FloatArray, active: BoolArray) -> tuple[FloatArray, BoolArray]:
    r"""The weights :math:`\mu` (summing to 1) of each corral's affine point nearest the origin.

    One KKT system per grasp, (K + 1)²; an empty slot gets the identity row (its weight 0).
    """
    G, K, _ = points.shape
    kkt = np.zeros((G, K + 1, K + 1))
    mask = active[:, :, None] & active[:, None, :]
    kkt[:, :K, :K] = np.where(mask, points @ points.transpose(0, 2, 1), 0.0)
    kkt[:, :K, :K] += np.eye(K) * ~active[:, :, None]
    kkt[:, :K, K] = active
    kkt[:, K, :K] = active
    rhs = np.zeros((G, K + 1))
    rhs[:, K] = 1.0
    solved = np.zeros((G, K + 1))
    ok = np.abs(np.linalg.det(kkt)) > 0
    if ok.any():
        solved[ok] = np.linalg.solve(kkt[ok], rhs[ok][..., None])[..., 0]
    ok &= np.all(np.isfinite(solved), axis=1)
    return np.where(active, solved[:, :K], 0.0), ok


def _vertices(wrenches: FloatArray, x: FloatArray, linf: bool) -> tuple[IntArray, FloatArray]:
    """Each grasp's vertex of S least along x: its indices (G, n or 1) and point (G, p)."""
    G, _, _, p = wrenches.shape
    scores = np.einsum("gimp,gp->gim", wrenches, x)
    if linf:
        pick = np.argmin(scores, axis=2)
        point = np.take_along_axis(wrenches, pick[:, :, None, None], axis=2)[:, :, 0].sum(axis=1)
        return pick, point
    flat = np.argmin(scores.reshape(G, -1), axis=1)
    return flat[:, None], wrenches.reshape(G, -1, p)[np.arange(G), flat]


def _certified(
    wrenches: FloatArray,
    x: FloatArray,
    lam: FloatArray,
    picks: IntArray,
    active: BoolArray,
    linf: bool,
) -> NearestPoint | None:
    """One grasp's answer with its closed-form bracket, if it closes (the module docstring)."""
    n, m, _ = wrenches.shape
    scale = float(np.abs(wrenches).max(initial=0.0))
    distance = float(np.linalg.norm(x))
    if distance > CERTIFIED_RTOL * scale:
        u = x / distance
        scores = wrenches @ u
        lower = float(scores.min(axis=1).sum()) if linf else float(scores.min())
        if not distance - lower <= CERTIFIED_RTOL * scale:
            return None
    else:  # (the origin within rounding of S: D in [0, distance])
        lower = 0.0
    weights = np.zeros((n, m))
    for w, pick in zip(lam[active], picks[active], strict=True):
        if linf:
            weights[np.arange(n), pick] += w
        else:
            weights.reshape(-1)[pick[0]] += w
    return NearestPoint(x.copy(), distance, max(lower, 0.0), weights)


__all__ = ["CERTIFIED_RTOL", "NearestPoint", "nearest_point", "nearest_points"]
