r"""The face of a wrench set that a quality value touches, and the weights of its foot point.

At the end of an exact run the value :math:`V` (Q, or :math:`-D` for a miss) and its unit
direction :math:`a` are known: :math:`V = h_S(a)` and the foot point :math:`V a` lies on the face
:math:`F = \{x \in S : a^\top x = V\}`. For the sets graspopt measures, F is a sum over the
contacts of faces :math:`F_i` of each contact's set, spanned by the *candidates* of contact i —
the points of its set whose score :math:`a^\top c` is the largest:

* :math:`L_1` (:math:`S = \operatorname{conv}(\{0\} \cup \{w_{ij}\})`, or without the 0 for a
  miss): one group, the primitive wrenches with :math:`a^\top w_{ij} = V`;
* :math:`L_\infty` (:math:`S = \oplus_i \operatorname{conv}(\{0\} \cup \{w_{ij}\}_j)`, or without
  the 0s): one group per contact, its generators of the largest score :math:`h_i`, and its
  origin when :math:`h_i = 0`.

The foot point is :math:`V a = \sum_{ij} \lambda_{ij} c_{ij}` with :math:`\lambda \ge 0` and
:math:`\sum_j \lambda_{ij} = 1` in each group: a linear system solved here in least squares.
By the envelope theorem :math:`\partial V/\partial c_{ij} = \lambda_{ij} a`. The weights need
not be unique for that: the generators of one pyramid are always coplanar (a whole pyramid base
can lie in a facet, and stays there as the contact moves), and the derivatives depend on the
weights only through each contact's aggregate local force :math:`x_i = \sum_j \lambda_{ij}
e_{ij}` (``units``, :func:`~._forces.generator_units`). So the face counts as unique when these
aggregates are (the rank of the system does not grow when they are appended to it) and some
weights with every :math:`\lambda > 0` rebuild the foot point (it is strictly inside F; a small
LP finds them when least squares does not). Otherwise the basic solutions
(:func:`basic_weights`) give the pieces met at this point.

"Largest" is decided to within ``tol`` (:data:`ACTIVE_RTOL` of the set's scale, or the run's
bracket if wider); ``gap`` is how far the best candidate left out falls below.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ...core._arrays import FloatArray, IntArray

ACTIVE_RTOL = 1e-9
"""A point is a candidate of the face when its score is within this fraction of the set's scale
of the largest (or within the run's bracket, if wider)."""

WEIGHT_RTOL = 1e-9
"""A weight at most this (they sum to 1 in each group) counts as zero: the foot point is then on
the edge of the face, not strictly inside it."""

RESIDUAL_RTOL = 1e-8
"""The foot point must be rebuilt from the weights to this fraction of the set's scale, or the
direction and the face do not agree."""

INTERIOR_PUSHES = (1.0, 1e-2, 1e-4, 1e-6)
"""The pushes tried by :meth:`FootSystem.interior_weights`, deepest first: a foot point at least
the last one inside its face (relative to its contacts' forces) gets positive weights."""

MAX_BASES = 512
"""At most this many subsets of candidates are tried for the basic solutions of a degenerate face
(beyond it the list of pieces is marked incomplete)."""


@dataclass
class Face:
    """The face touched, its foot point's weights, and how robustly it is the face.

    ``weights`` is (n, m) over the candidates' generators (the origin's weight is left out);
    ``alternatives`` the basic solutions when they are not unique; ``gap`` the score margin of the
    points left out; ``radius`` a lower bound on the distance from the foot point to the face's
    relative boundary (0 unless unique).
    """

    weights: FloatArray
    unique: bool
    gap: float
    radius: float = 0.0
    alternatives: list[FloatArray] = field(default_factory=list)
    complete: bool = True
    reason: str = ""


def candidate_groups(
    scores: FloatArray, value: float, linf: bool, with_origin: bool, tol: float
) -> tuple[list[list[tuple[int, int]]], float, float]:
    """The candidate groups of the face, the score margin of the rest, and the face's value.

    ``scores`` is (n, m); a candidate is ``(i, j)``, with ``j = -1`` for contact i's origin. The
    value is what the groups' best scores add up to (it must be ``value``).
    """
    n = scores.shape[0]
    if not linf:
        best = float(scores.max())
        top = max(best, 0.0) if with_origin else best
        chosen = scores >= top - tol
        group = [(int(i), int(j)) for i, j in zip(*np.nonzero(chosen), strict=True)]
        if with_origin and top <= tol:
            group.append((-1, -1))
        rest = scores[~chosen]
        gap = top - float(rest.max()) if rest.size else math.inf
        if with_origin and top > tol:
            gap = min(gap, top)
        return [group], gap, top
    groups, gap, total = [], math.inf, 0.0
    for i in range(n):
        row = scores[i]
        best = float(row.max())
        top = max(best, 0.0) if with_origin else best
        chosen = row >= top - tol
        group = [(i, int(j)) for j in np.flatnonzero(chosen)]
        if with_origin and top <= tol:
            group.append((i, -1))
        rest = row[~chosen]
        if rest.size:
            gap = min(gap, top - float(rest.max()))
        if with_origin and top > tol:
            gap = min(gap, top)
        groups.append(group)
        total += top
    return groups, gap, total


def face_of(
    wrenches: FloatArray,
    units: FloatArray,
    direction: FloatArray,
    value: float,
    *,
    linf: bool,
    with_origin: bool,
    tol: float,
    scale: float,
    inert: Callable[[list[FloatArray]], bool] | None = None,
) -> Face | None:
    """The face of the set of ``wrenches`` (n, m, p) along ``direction`` at ``value``.

    ``units`` (n, m, k) are the generators' local forces without friction
    (:func:`~._forces.generator_units`). The result is ``None`` when the direction and the value
    do not agree (no weights rebuild the foot point).

    When the contacts' aggregate forces are not unique either (two contacts whose wrench spaces
    meet, say), ``inert`` is asked whether the changes of weights that keep the foot point, (n, m)
    each, change no derivative (the chain rule is linear in the weights): then the derivative is
    unique all the same.
    """
    scores = wrenches @ direction
    groups, gap, top = candidate_groups(scores, value, linf, with_origin, tol)
    if abs(top - value) > max(tol, RESIDUAL_RTOL * scale):
        return None
    system = FootSystem.of(wrenches, groups, value * direction, units)
    solution = system.solve(scale)
    if solution is None:
        return None
    weights, rank = solution
    n, m = scores.shape
    unique = rank == system.free or rank == system.aggregate_rank()  # (unique weights: done)
    coupled = False
    if not unique and inert is not None:
        coupled = unique = inert(system.null_weights(rank, n, m))
    inside: FloatArray | None = weights
    if system.smallest(weights) <= WEIGHT_RTOL:
        inside = system.lp_interior_weights() if coupled else system.interior_weights(weights)
    if unique and inside is not None:
        radius = system.inner_radius(inside, wrenches.shape[-1])
        return Face(system.weights(inside, n, m), True, gap, radius)
    alternatives, complete = basic_weights(system, rank, scale, n, m)
    reason = (
        "the foot point's forces are not unique (a non-simplicial facet)"
        if not unique
        else "the foot point is on the edge of its face (a weight is zero)"
    )
    first = alternatives[0] if alternatives else system.weights(weights, n, m)
    return Face(first, False, gap, 0.0, alternatives, complete, reason)


@dataclass
class FootSystem:
    r"""The linear system of the foot point's weights.

    :math:`\sum \lambda_k c_k = V a` and one row :math:`\sum_{k \in g} \lambda_k = 1` per group,
    over the candidates of the groups with more than one; a group of one has weight 1 and is
    moved to the right-hand side.
    """

    matrix: FloatArray  # (p + groups, free)
    rhs: FloatArray
    free_candidates: list[tuple[int, int]]
    free_groups: list[int]  # (the group of each free candidate, numbered among free groups)
    fixed: list[tuple[int, int]]
    columns: FloatArray  # (p, free): the free candidates' points
    free: int
    aggregates: FloatArray  # (n k, free): each free candidate's contribution to its contact's x_i
    local_size: int  # k

    @classmethod
    def of(
        cls,
        wrenches: FloatArray,
        groups: list[list[tuple[int, int]]],
        foot: FloatArray,
        units: FloatArray,
    ) -> FootSystem:
        p = wrenches.shape[-1]
        rhs_top = foot.copy()
        free_candidates: list[tuple[int, int]] = []
        free_groups: list[int] = []
        fixed: list[tuple[int, int]] = []
        count = 0
        for group in groups:
            if len(group) == 1:
                i, j = group[0]
                fixed.append((i, j))
                if j >= 0:
                    rhs_top -= wrenches[i, j]
                continue
            free_candidates.extend(group)
            free_groups.extend([count] * len(group))
            count += 1
        columns = np.zeros((p, len(free_candidates)))
        for k, (i, j) in enumerate(free_candidates):
            if j >= 0:
                columns[:, k] = wrenches[i, j]
        ones = np.zeros((count, len(free_candidates)))
        ones[free_groups, np.arange(len(free_candidates))] = 1.0
        matrix = np.vstack([columns, ones])
        rhs = np.concatenate([rhs_top, np.ones(count)])
        n, _, k = units.shape
        aggregates = np.zeros((n * k, len(free_candidates)))
        for c, (i, j) in enumerate(free_candidates):
            if j >= 0:
                aggregates[i * k : (i + 1) * k, c] = units[i, j]
        return cls(
            matrix,
            rhs,
            free_candidates,
            free_groups,
            fixed,
            columns,
            len(free_candidates),
            aggregates,
            k,
        )

    def aggregate_rank(self) -> int:
        """The rank of the system with the contacts' aggregate forces appended to it.

        It equals the system's own rank exactly when every solution has the same aggregates.
        """
        if self.free == 0:
            return 0
        return int(np.linalg.matrix_rank(np.vstack([self.matrix, self.aggregates])))

    def interior_weights(self, weights: FloatArray) -> FloatArray | None:
        r"""Positive weights with the same aggregates as ``weights``, if the foot is inside.

        The aggregates being unique, the contacts decouple: contact i's aggregate
        :math:`x_i = \sum_j \lambda_{ij} e_{ij}` must be a positive combination of its
        candidates, with normal force :math:`N_i` in (0, 1) when its origin is a candidate too.
        Pushed away from the candidates' centroid :math:`\bar e` by :data:`INTERIOR_PUSH`,
        :math:`x' = x + s(x - N\bar e)` must still be a non-negative combination (NNLS); then
        :math:`x = (x' + sN\bar e)/(1 + s)` is a positive one. ``None`` when the foot point is
        on the edge of its face (to that depth).
        """
        from scipy.optimize import nnls

        out = np.zeros(self.free)
        for members, units, origin in self.contact_blocks():
            x = units.T @ weights[members]
            normal = float(x[0])
            if not normal > WEIGHT_RTOL or (origin and not normal < 1.0 - WEIGHT_RTOL):
                return None
            if len(members) == 1:  # (one candidate: its weight is the normal force)
                out[members] = normal
                continue
            centroid = normal * units.mean(axis=0)
            for push in INTERIOR_PUSHES:  # (the deepest that works: weights well inside)
                pushed = x + push * (x - centroid)
                beta, residual = nnls(units.T, pushed)
                if residual <= RESIDUAL_RTOL * max(1.0, float(np.abs(pushed).max())):
                    out[members] = (beta + push * normal / len(members)) / (1 + push)
                    break
            else:
                return None
        for k, (_, j) in enumerate(self.free_candidates):
            if j < 0:  # (an origin: the rest of its group's unit)
                group = [c for c, g in enumerate(self.free_groups) if g == self.free_groups[k]]
                out[k] = 1.0 - sum(out[c] for c in group if c != k)
        if out.min() <= WEIGHT_RTOL or np.abs(self.matrix @ out - self.rhs).max() > 1e-9:
            return None
        return out

    def contact_blocks(self) -> list[tuple[list[int], FloatArray, bool]]:
        """Each contact's free generator candidates, their units, and whether its origin is one."""
        k = self.local_size
        blocks: dict[int, list[int]] = {}
        origins: set[int] = set()
        for c, (i, j) in enumerate(self.free_candidates):
            if j >= 0:
                blocks.setdefault(i, []).append(c)
            elif i >= 0:
                origins.add(i)
        return [
            (members, self.aggregates[i * k : (i + 1) * k, members].T, i in origins)
            for i, members in blocks.items()
        ]

    def solve(self, scale: float) -> tuple[FloatArray, int] | None:
        """The least-squares weights and the system's rank; ``None`` if they miss the foot."""
        if self.free == 0:
            residual = float(np.abs(self.rhs).max(initial=0.0))
            return (np.zeros(0), 0) if residual <= RESIDUAL_RTOL * max(scale, 1.0) else None
        weights, _, rank, _ = np.linalg.lstsq(self.matrix, self.rhs, rcond=None)
        residual = float(np.abs(self.matrix @ weights - self.rhs).max())
        if residual > RESIDUAL_RTOL * max(scale, 1.0):
            return None
        return np.asarray(weights, dtype=float), int(rank)

    def null_weights(self, rank: int, n: int, m: int) -> list[FloatArray]:
        """A basis of the weight changes that keep the foot point, each as (n, m) weights."""
        _, _, vt = np.linalg.svd(self.matrix)
        out = []
        for v in vt[rank:]:
            w = np.zeros((n, m))
            for (i, j), x in zip(self.free_candidates, v, strict=True):
                if j >= 0:
                    w[i, j] += x
            out.append(w)
        return out

    def lp_interior_weights(self) -> FloatArray | None:
        r"""Weights rebuilding the foot point with the largest least weight, if that is positive.

        The LP :math:`\max t` s.t. the system holds and every weight is at least t (for the faces
        whose contacts' forces are coupled, where :meth:`interior_weights` does not apply).
        """
        from scipy.optimize import linprog

        k = self.free
        cost = np.zeros(k + 1)
        cost[-1] = -1.0
        found = linprog(
            cost,
            A_ub=np.hstack([-np.eye(k), np.ones((k, 1))]),
            b_ub=np.zeros(k),
            A_eq=np.hstack([self.matrix, np.zeros((self.matrix.shape[0], 1))]),
            b_eq=self.rhs,
            bounds=[(None, None)] * k + [(None, 1.0)],
            method="highs",
        )
        if found.status != 0 or not -found.fun > WEIGHT_RTOL:
            return None
        weights = np.asarray(found.x[:k], dtype=float)
        return weights if np.abs(self.matrix @ weights - self.rhs).max() <= 1e-9 else None

    def smallest(self, weights: FloatArray) -> float:
        return float(weights.min(initial=1.0))

    def weights(self, free_weights: FloatArray, n: int, m: int) -> FloatArray:
        """The (n, m) generator weights: the free ones, and 1 for each fixed generator."""
        out = np.zeros((n, m))
        for (i, j), w in zip(self.free_candidates, free_weights, strict=True):
            if j >= 0:
                out[i, j] += w
        for i, j in self.fixed:
            if j >= 0 and i >= 0:
                out[i, j] += 1.0
        return out

    def inner_radius(self, weights: FloatArray, p: int) -> float:
        """:func:`inner_radius` of the free candidates (the fixed ones do not move)."""
        return inner_radius(self.columns, weights, np.asarray(self.free_groups, dtype=int), p)


def inner_radius(columns: FloatArray, weights: FloatArray, groups: IntArray, p: int) -> float:
    r"""A lower bound on the distance from a foot point to its face's relative boundary.

    ``columns`` (p, K) are the candidates' points (0 for an origin), ``weights`` (K,) their
    positive weights, ``groups`` (K,) the group of each (its weights sum to 1). Moving the
    weights by :math:`Z\xi` (Z an orthonormal basis of the directions that keep each group's sum)
    keeps them non-negative while :math:`\lVert\xi\rVert \le r = \min_k \lambda_k / \sqrt{1 -
    1/|g_k|}`, and moves the foot point by :math:`C Z \xi`, so the face holds the ball of radius
    :math:`\sigma_{p-1}(CZ)\, r` around it in the span of CZ (the (p - 1)-th singular value:
    coplanar generators make CZ wider than its rank), which is the facet's hyperplane when that
    rank is p - 1; otherwise the bound is 0.
    """
    free = weights.size
    if free == 0:
        return 0.0
    blocks = []
    limit = math.inf
    for g, size in enumerate(np.bincount(groups)):
        if size < 2:
            continue
        members = np.flatnonzero(groups == g)
        block = np.zeros((free, size - 1))
        block[members] = sum_zero_basis(int(size))
        blocks.append(block)
        limit = min(limit, float(weights[members].min()) / math.sqrt(1.0 - 1.0 / size))
    if not blocks:
        return 0.0
    sv = np.linalg.svd(columns @ np.hstack(blocks), compute_uv=False)
    if sv.size < p - 1:
        return 0.0
    return float(sv[p - 2]) * limit


def simplicial_l1_faces(
    wrenches: FloatArray, directions: FloatArray, values: FloatArray, tols: FloatArray
) -> list[Face | None]:
    r"""The faces of many force-closure :math:`L_1` grasps of one shape at once, where simple.

    ``wrenches`` (G, n, m, p), ``directions`` (G, p), ``values`` and ``tols`` (G,). A grasp whose
    face has exactly p candidates (a simplex: the common case) gets its :class:`Face` from one
    batched solve of :math:`[C; \mathbf 1^\top]\lambda = (Q a, 1)` (normal equations, checked
    by their residual) and one batched SVD for the inner radius; every other grasp gets ``None``
    (:func:`face_of` decides it). The faces are those :func:`face_of` finds.
    """
    G, n, m, p = wrenches.shape
    out: list[Face | None] = [None] * G
    scores = np.einsum("gimp,gp->gim", wrenches, directions).reshape(G, -1)
    chosen = scores >= (values - tols)[:, None]
    simple = np.flatnonzero(chosen.sum(axis=1) == p)
    if simple.size == 0:
        return out
    flat = wrenches.reshape(G, -1, p)[simple]
    picks = np.nonzero(chosen[simple])[1].reshape(-1, p)  # (S, p): the candidates, in order
    C = np.take_along_axis(flat, picks[:, :, None], axis=1).transpose(0, 2, 1)  # (S, p, p)
    M = np.concatenate([C, np.ones((simple.size, 1, p))], axis=1)  # (S, p + 1, p)
    rhs = np.concatenate(
        [values[simple, None] * directions[simple], np.ones((simple.size, 1))], axis=1
    )
    MtM = np.einsum("sij,sik->sjk", M, M)
    try:
        weights = np.linalg.solve(MtM, np.einsum("sij,si->sj", M, rhs)[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return out
    residual = np.abs(np.einsum("sij,sj->si", M, weights) - rhs).max(axis=1)
    rest = np.where(chosen[simple], -np.inf, scores[simple])
    gaps = values[simple] - np.maximum(rest.max(axis=1), 0.0)
    Z = sum_zero_basis(p)
    sv = np.linalg.svd(C @ Z, compute_uv=False)  # (S, p - 1)
    radii = sv[:, -1] * weights.min(axis=1) / math.sqrt(1.0 - 1.0 / p)
    scale = np.abs(flat).max(axis=(1, 2))
    for s, g in enumerate(simple):
        if residual[s] > RESIDUAL_RTOL * max(scale[s], 1.0) or weights[s].min() <= WEIGHT_RTOL:
            continue  # (face_of decides it: a degenerate or edge case)
        full = np.zeros(n * m)
        full[picks[s]] = weights[s]
        out[int(g)] = Face(full.reshape(n, m), True, float(gaps[s]), float(radii[s]))
    return out


@functools.lru_cache(maxsize=64)
def sum_zero_basis(size: int) -> FloatArray:
    """An orthonormal basis (columns) of the vectors of ``size`` entries that sum to 0."""
    basis = np.linalg.svd(np.ones((1, size)))[2][1:].T
    basis.setflags(write=False)
    return basis


def basic_weights(
    system: FootSystem, rank: int, scale: float, n: int, m: int
) -> tuple[list[FloatArray], bool]:
    """The basic solutions of the foot system: non-negative weights on independent subsets.

    Each is the foot point written with ``rank`` candidates (fewer candidates could not span the
    face); the list is complete unless :data:`MAX_BASES` subsets did not cover them all.
    """
    found: list[FloatArray] = []
    seen: set[tuple[float, ...]] = set()
    combos = itertools.combinations(range(system.free), rank) if rank else iter([()])
    complete = True
    for count, subset in enumerate(combos):
        if count >= MAX_BASES:
            complete = False
            break
        cols = list(subset)
        sub = system.matrix[:, cols]
        if cols and np.linalg.matrix_rank(sub) < len(cols):
            continue
        weights = np.zeros(system.free)
        if cols:
            solved, *_ = np.linalg.lstsq(sub, system.rhs, rcond=None)
            weights[cols] = solved
        if np.abs(system.matrix @ weights - system.rhs).max(initial=0.0) > RESIDUAL_RTOL * max(
            scale, 1.0
        ):
            continue
        if weights.min(initial=0.0) < -WEIGHT_RTOL:
            continue
        weights = np.maximum(weights, 0.0)
        key = tuple(np.round(system.aggregates @ weights, 12))
        if key in seen:
            continue
        seen.add(key)
        found.append(system.weights(weights, n, m))
    return found, complete


__all__ = [
    "ACTIVE_RTOL",
    "MAX_BASES",
    "RESIDUAL_RTOL",
    "WEIGHT_RTOL",
    "Face",
    "FootSystem",
    "basic_weights",
    "candidate_groups",
    "face_of",
    "inner_radius",
    "simplicial_l1_faces",
]
