r"""The faces that hold a whole pyramid base, solved on the contacts' aggregate forces.

A spatial hard contact's m generators :math:`w_{ij} = B_i e_j`, :math:`e_j = (1, \cos\theta_j,
\sin\theta_j)`, are coplanar: a facet that holds three of them holds its whole base, and then the
foot point's weights on that contact are not unique (m of them for a 3-D aggregate), so
:func:`~._faces.face_of` solves a rank-deficient system, appends the aggregates to decide that
they are unique, and looks for positive weights by NNLS, grasp by grasp. Most faces of 4 × 8
spatial grasps are of this kind. Here the unknowns are the aggregates themselves, the same
number for every grasp of a stack (so the whole stack is one batched SVD): each contact's
:math:`x_i \in \mathbb R^3` and origin weight :math:`o_i`,

.. math:: \sum_i B_i x_i = V a, \qquad \text{the group sums of } x_{i,0} + o_i = 1,
          \qquad P_i x_i = 0, \qquad o_i = 0 \text{ unless the origin is a candidate},

with :math:`B_i = W_i^\top (E^+)^\top` read off the generators (E the (m, 3) table of the
:math:`e_j`) and :math:`P_i` the projector off the span of contact i's candidates' :math:`e_j`
(the identity for none, 0 for a whole base). When this system has full column rank the aggregates are unique (the rank test of
:func:`~._faces.face_of`); the foot point is strictly inside the face when every single weight is
positive (one or two candidates of a contact: their weights are read off :math:`x_i`), every
origin weight too, and each whole contact's :math:`x_i = N_i (1, z_i)` has :math:`N_i > 0` and :math:`z_i`
inside its base polygon by the depth :func:`~._faces.FootSystem.interior_weights` asks
(its gauge at most :math:`1/(1 + s)`, s the last of :data:`~._faces.INTERIOR_PUSHES`). The
positive weights are then :math:`N_i\,((1 - g)/m + g\,\beta)`, the mean of the base and the
point of its boundary along :math:`z_i` (gauge g, barycentric :math:`\beta` on that edge); the
inner radius is that of :func:`~._faces.inner_radius` for those weights, with the projector onto
the weight changes that keep the group sums in place of its orthonormal basis (the same singular
values), zero-padded to one shape. Anything else (a soft or planar
contact, three to m - 1 of a base, a rank-deficient or edge case) is left to ``face_of``: ``None``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from ...core._arrays import BoolArray, FloatArray
from ...core._contacts import edge_directions
from ._faces import INTERIOR_PUSHES, RESIDUAL_RTOL, WEIGHT_RTOL, Face

RANK_RTOL = 1e-12
"""The system has full column rank when the least eigenvalue of its normal matrix is above this
share of the largest (a condition number below 1e6: a nearer one is left to face_of)."""

DEPTH = 1.0 / (1.0 + INTERIOR_PUSHES[-1])
"""A whole base's aggregate must have gauge at most this in its polygon (the face_of depth)."""


def aggregate_faces(
    wrenches: FloatArray,
    directions: FloatArray,
    values: FloatArray,
    tols: FloatArray,
    linf: bool,
    with_origin: bool = True,
    inert: Callable[[int, list[FloatArray]], bool] | None = None,
) -> list[Face | None]:
    """The faces of a stack of spatial hard-contact pyramid grasps (G, n, m, p), where simple.

    ``directions`` (G, p), ``values`` and ``tols`` (G,) as for
    :func:`~._faces.simplicial_l1_faces`, ``with_origin`` as for :func:`~._faces.face_of`
    (``False``: the 0-less set of a miss); ``None`` where ``face_of`` must decide.

    A system without full column rank (two contacts' whole sets in one facet, whose forces along
    the line through them trade off) gets its least-norm solution; ``inert(g, changes)`` is asked
    whether the changes of weights (n, m) that keep grasp g's foot point change no derivative
    (as in ``face_of``), and the face counts only if they do not and that solution is positive.
    """
    G, n, m, _ = wrenches.shape
    finite = np.isfinite(directions).all(axis=1) & np.isfinite(values)
    finite &= np.isfinite(wrenches).all(axis=(1, 2, 3))
    if not finite.all():  # (none of those: zeros keep the linear algebra quiet)
        wrenches = np.where(finite[:, None, None, None], wrenches, 0.0)
        directions = np.where(finite[:, None], directions, 0.0)
        values = np.where(finite, values, 0.0)
    scale = np.maximum(np.abs(wrenches).max(axis=(1, 2, 3)), 1.0)
    scores = np.einsum("gimp,gp->gim", wrenches, directions)
    best = scores.max(axis=2) if linf else np.repeat(scores.max(axis=(1, 2))[:, None], n, axis=1)
    top = np.maximum(best, 0.0) if with_origin else best
    total = top.sum(axis=1) if linf else top[:, 0]
    chosen = scores >= (top - tols[:, None])[..., None]
    origins = (top <= tols[:, None]) if linf and with_origin else np.zeros((G, n), dtype=bool)
    counts = chosen.sum(axis=2)
    whole = counts == m
    ok = finite & (np.abs(total - values) <= np.maximum(tols, RESIDUAL_RTOL * scale))
    ok &= ~np.any((counts > 2) & ~whole, axis=1)
    gaps = np.min(top - np.where(chosen, -np.inf, scores).max(axis=2), axis=1)
    if with_origin:
        ok &= total > tols
        gaps = np.minimum(gaps, np.where(origins, np.inf, top).min(axis=1))
    solved, good, null = _solve(
        wrenches, chosen, origins, directions * values[:, None], linf, scale
    )
    ok &= good
    x, o = solved[..., :3], solved[..., 3]  # (G, n, 3), (G, n)
    weights, positive = _weights(x, chosen, counts, whole, m)
    ok &= positive & np.all(~origins | (o > WEIGHT_RTOL), axis=1)
    foot = np.einsum("gij,gijp->gp", weights, wrenches)
    ok &= np.abs(foot - directions * values[:, None]).max(axis=1) <= RESIDUAL_RTOL * scale
    for g in np.flatnonzero(ok & np.any(null, axis=(1, 2, 3))):
        ok[g] = inert is not None and inert(int(g), _weight_changes(null[g], m))
    radii = _radii(wrenches, chosen, origins, weights, o, linf)
    return [
        Face(weights[g], True, float(gaps[g]), float(radii[g])) if ok[g] else None for g in range(G)
    ]


@functools.lru_cache(maxsize=16)
def _units(m: int) -> tuple[FloatArray, FloatArray]:
    """A hard contact's generator units E (m, 3) and the pseudo-inverse (3, m): B^T = E^+ W."""
    units = np.concatenate([np.ones((m, 1)), edge_directions(m)], axis=1)
    inverse = np.linalg.pinv(units)
    units.setflags(write=False)
    inverse.setflags(write=False)
    return units, inverse


def _solve(
    wrenches: FloatArray,
    chosen: BoolArray,
    origins: BoolArray,
    foot: FloatArray,
    linf: bool,
    scale: FloatArray,
) -> tuple[FloatArray, BoolArray, FloatArray]:
    """The unknowns (G, n, 4) of every grasp's system, whether they solve it, and its null space.

    The null space (G, K, n, 4) holds a basis of the system's null vectors (zero rows for the
    rest): empty where the system has full column rank.

    Columns: contact i's :math:`x_i` (3) then :math:`o_i`. Rows: the wrench, the group sums, the
    origins left out, the projectors (see the module docstring).
    """
    G, n, m, p = wrenches.shape
    units, inverse = _units(m)
    bases = np.einsum("kj,gijp->gipk", inverse, wrenches)  # (G, n, p, 3): B_i
    projector = _projectors(chosen, units)
    K, groups = 4 * n, n if linf else 1
    M = np.zeros((G, p + groups + n + 3 * n, K))
    M[:, :p].reshape(G, p, n, 4)[..., :3] = bases.transpose(0, 2, 1, 3)
    rows = M[:, p : p + groups].reshape(G, groups, n, 4)
    if linf:
        rows[:, np.arange(n), np.arange(n), 0] = 1.0
        rows[:, np.arange(n), np.arange(n), 3] = 1.0
    else:
        rows[:, 0, :, 0] = 1.0
    left_out = M[:, p + groups : p + groups + n].reshape(G, n, n, 4)
    left_out[:, np.arange(n), np.arange(n), 3] = (~origins).astype(float)
    spans = M[:, p + groups + n :].reshape(G, n, 3, n, 4)
    spans[:, np.arange(n), :, np.arange(n), :3] = projector.transpose(1, 0, 2, 3)
    rhs = np.zeros((G, M.shape[1]))
    rhs[:, :p] = foot
    rhs[:, p : p + groups] = 1.0
    MtM = M.transpose(0, 2, 1) @ M
    Mtb = (M.transpose(0, 2, 1) @ rhs[..., None])[..., 0]
    spectrum = np.linalg.eigvalsh(MtM)
    full = spectrum[:, 0] > RANK_RTOL * spectrum[:, -1]
    solved = np.zeros((G, K))
    if full.any():
        solved[full] = np.linalg.solve(MtM[full], Mtb[full][..., None])[..., 0]
    null = np.zeros((G, K, K))
    if not full.all():  # (the least-norm solution, and the null space)
        values, vectors = np.linalg.eigh(MtM[~full])
        kept = values > RANK_RTOL * values[:, -1:]
        inverse = np.where(kept, 1.0 / np.where(kept, values, 1.0), 0.0)
        along = np.einsum("gkl,gk->gl", vectors, Mtb[~full])
        solved[~full] = np.einsum("gkl,gl->gk", vectors, inverse * along)
        null[~full] = np.where(~kept[:, None, :], vectors, 0.0).transpose(0, 2, 1)
    residual = np.abs(np.einsum("grk,gk->gr", M, solved) - rhs).max(axis=1)
    return solved.reshape(G, n, 4), residual <= RESIDUAL_RTOL * scale, null.reshape(G, K, n, 4)


def _weight_changes(null: FloatArray, m: int) -> list[FloatArray]:
    r"""The null directions (K, n, 4) of a system as changes of weights (n, m) with their forces.

    Contact i's aggregate change :math:`(\delta N, \delta y)` is that of the weights
    :math:`\delta N/m + (2/m)\,\delta y^\top(\cos\theta_j, \sin\theta_j)` (a regular base's
    directions sum to 0 and their outer products to m/2); the origin's weight moves no force.
    """
    directions = edge_directions(m)
    return [v[:, :1] / m + (2.0 / m) * v[:, 1:3] @ directions.T for v in null if np.any(v)]


def _projectors(chosen: BoolArray, units: FloatArray) -> FloatArray:
    r"""Each contact's projector (G, n, 3, 3) off the span of its candidates' units.

    None chosen: the identity; one, e: :math:`I - ee^\top/e^\top e`; two: :math:`\hat\nu
    \hat\nu^\top`, :math:`\nu = e_1 \times e_2`; three or more (a whole base): 0.
    """
    counts = chosen.sum(axis=2)
    order = np.argsort(~chosen, axis=2, kind="stable")
    first, second = units[order[..., 0]], units[order[..., 1]]  # (G, n, 3)
    out = np.zeros((*counts.shape, 3, 3))
    out[counts == 0] = np.eye(3)
    e = first[counts == 1]
    out[counts == 1] = (
        np.eye(3) - np.einsum("ti,tj->tij", e, e) / (e * e).sum(axis=1)[:, None, None]
    )
    nu = np.cross(first[counts == 2], second[counts == 2])
    nu /= np.linalg.norm(nu, axis=1)[:, None]
    out[counts == 2] = np.einsum("ti,tj->tij", nu, nu)
    return out


def _weights(
    x: FloatArray, chosen: BoolArray, counts: FloatArray, whole: BoolArray, m: int
) -> tuple[FloatArray, BoolArray]:
    """Positive generator weights (G, n, m) rebuilding each aggregate, and whether they exist."""
    units, _ = _units(m)
    G, n, _ = x.shape
    weights = np.zeros((G, n, m))
    ok = np.ones(G, dtype=bool)
    one = counts == 1  # (its weight is the aggregate's normal part)
    weights[one] = chosen[one] * x[one][:, :1]
    ok &= ~np.any(one & ~(x[..., 0] > WEIGHT_RTOL), axis=1)
    two = counts == 2
    if np.any(two):
        js = np.sort(np.argsort(~chosen[two], axis=1, kind="stable")[:, :2], axis=1)
        E = units[js]  # (T, 2, 3)
        lam = np.linalg.solve(E @ E.transpose(0, 2, 1), (E @ x[two][..., None]))[..., 0]
        rows = np.zeros((js.shape[0], m))
        np.put_along_axis(rows, js, lam, axis=1)
        weights[two] = rows
        bad = np.zeros((G, n), dtype=bool)
        bad[two] = ~(lam.min(axis=1) > WEIGHT_RTOL)
        ok &= ~bad.any(axis=1)
    if np.any(whole):
        normal = x[whole][:, 0]
        spread, inside = base_weights(
            x[whole][:, 1:] / np.where(normal > 0, normal, 1.0)[:, None], m
        )
        weights[whole] = normal[:, None] * spread
        bad = np.zeros((G, n), dtype=bool)
        bad[whole] = ~(inside & (normal > WEIGHT_RTOL))
        ok &= ~bad.any(axis=1)
    return weights, ok


def base_weights(z: FloatArray, m: int) -> tuple[FloatArray, BoolArray]:
    r"""Positive barycentric weights (T, m) of points z (T, 2) of a regular m-gon, and which are.

    The polygon's vertices are :math:`(\cos\theta_j, \sin\theta_j)`; its gauge at z is
    :math:`g = \max_j z^\top \nu_j / \cos(\pi/m)` over its edges' normals :math:`\nu_j`. The
    weights mix the vertices' mean (the centre) and the boundary point z/g on edge j:
    :math:`(1 - g)/m + g\,\beta`; they are positive where :math:`g \le` :data:`DEPTH`.
    """
    vertices = edge_directions(m)
    half = math.pi / m
    angles = 2.0 * math.pi * np.arange(m) / m + half
    gauges = (z @ np.stack([np.cos(angles), np.sin(angles)])) / math.cos(half)  # (T, m)
    j = np.argmax(gauges, axis=1)
    g = gauges[np.arange(z.shape[0]), j]
    a, b = vertices[j], vertices[(j + 1) % m]
    boundary = z / np.where(g > 0, g, 1.0)[:, None]
    t = np.clip(
        np.einsum("td,td->t", boundary - a, b - a) / np.einsum("td,td->t", b - a, b - a), 0, 1
    )
    out = np.repeat(((1.0 - g) / m)[:, None], m, axis=1)
    rows = np.arange(z.shape[0])
    lean = np.maximum(g, 0.0)
    out[rows, j] += lean * (1.0 - t)
    out[rows, (j + 1) % m] += lean * t
    if np.any(g < 0):  # (g < 0 only at the centre's rounding: the mean alone)
        out[g < 0] = 1.0 / m
    return out, g <= DEPTH


def _radii(
    wrenches: FloatArray,
    chosen: BoolArray,
    origins: BoolArray,
    weights: FloatArray,
    o: FloatArray,
    linf: bool,
) -> FloatArray:
    r"""Each face's :func:`~._faces.inner_radius`, (G,), on zero-padded candidates.

    Slots (i, j), j < m a generator and j = m contact i's origin; the weight changes that keep the
    group sums are those of :math:`\Pi = \operatorname{diag}(c) - \sum_g c_g c_g^\top / |g|` (c
    the indicator of the candidates of the groups of two or more), the orthogonal projector onto
    them, so the singular values of :math:`C\Pi` (each candidate's point less its group's mean)
    are those of :math:`CZ` (and zeros).
    """
    G, n, _, p = wrenches.shape
    slots = np.concatenate([chosen, origins[..., None]], axis=2)  # (G, n, m + 1)
    columns = np.concatenate([wrenches, np.zeros((G, n, 1, p))], axis=2)  # (G, n, m + 1, p)
    shares = np.concatenate([weights, o[..., None]], axis=2)
    if linf:
        sizes = slots.sum(axis=2)  # (G, n)
        moving = slots & (sizes >= 2)[..., None]
        least = np.where(moving, shares, np.inf).min(axis=2)
        limit = (least / np.sqrt(1.0 - 1.0 / np.maximum(sizes, 2))).min(axis=1)
        means = np.einsum("gijp,gij->gip", columns, moving) / np.maximum(sizes, 1)[..., None]
        moved = (columns - means[:, :, None, :]) * moving[..., None]  # (C Pi, slot by slot)
    else:
        flat = slots.reshape(G, -1)
        size = flat.sum(axis=1)
        least = np.where(flat, shares.reshape(G, -1), np.inf).min(axis=1)
        limit = least / np.sqrt(1.0 - 1.0 / np.maximum(size, 2))
        spread = columns.reshape(G, -1, p)
        mean = np.einsum("gkp,gk->gp", spread, flat) / size[:, None]
        moved = (spread - mean[:, None, :]) * flat[..., None]
    A = moved.reshape(G, -1, p)
    spectrum = np.linalg.eigvalsh(A.transpose(0, 2, 1) @ A)  # (G, p), ascending: sigma^2
    second = np.maximum(spectrum[:, 1] - EIGEN_SLACK * spectrum[:, -1], 0.0)
    return np.sqrt(second) * np.where(np.isfinite(limit), limit, 0.0)


EIGEN_SLACK = 64 * float(np.finfo(float).eps)
"""The squared singular values come from :math:`A^\top A` with an error below this share of the
largest: each is lowered by it, so the radius stays a lower bound."""


__all__ = ["aggregate_faces", "base_weights"]
