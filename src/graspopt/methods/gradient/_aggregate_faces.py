r"""The faces that hold a whole pyramid base, solved on the contacts' aggregate forces.

A spatial hard contact's m generators :math:`w_{ij} = B_i e_j`, :math:`e_j = (1, \cos\theta_j,
\sin\theta_j)`, are coplanar: a facet that holds three of them holds its whole base, and then the
foot point's weights on that contact are not unique (m of them for a 3-D aggregate), so
:func:`~._faces.face_of` solves a rank-deficient system, appends the aggregates to decide that
they are unique, and looks for positive weights by NNLS, grasp by grasp. Most faces of 4 × 8
spatial grasps are of this kind. Here the unknowns are the aggregates themselves:

.. math:: \sum_{i\ \text{whole}} B_i x_i + \sum_{(i, j)\ \text{single}} \lambda_{ij} w_{ij}
          = V a, \qquad \text{the group sums of } x_{i,0} \text{ and } \lambda \text{ equal } 1,

with :math:`B_i = W_i^\top (E^+)^\top` read off the generators (E the (m, 3) table of the
:math:`e_j`). When this system has full column rank the aggregates are unique (the rank test of
:func:`~._faces.face_of`); the foot point is strictly inside the face when every single weight is
positive and each whole contact's :math:`x_i = N_i (1, z_i)` has :math:`N_i > 0` and :math:`z_i`
inside its base polygon by the depth :func:`~._faces.FootSystem.interior_weights` asks
(its gauge at most :math:`1/(1 + s)`, s the last of :data:`~._faces.INTERIOR_PUSHES`). The
positive weights are then :math:`N_i\,((1 - g)/m + g\,\beta)`, the mean of the base and the
point of its boundary along :math:`z_i` (gauge g, barycentric :math:`\beta` on that edge); the
inner radius is :func:`~._faces.inner_radius` of those weights. Anything else (a soft or planar
contact, two or m - 1 of a base, a rank-deficient or edge case) is left to ``face_of``: ``None``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ...core._arrays import BoolArray, FloatArray, IntArray
from ...core._contacts import edge_directions
from ._faces import (
    INTERIOR_PUSHES,
    RESIDUAL_RTOL,
    WEIGHT_RTOL,
    Face,
    inner_radius,
)

DEPTH = 1.0 / (1.0 + INTERIOR_PUSHES[-1])
"""A whole base's aggregate must have gauge at most this in its polygon (the face_of depth)."""


def aggregate_faces(
    wrenches: FloatArray, directions: FloatArray, values: FloatArray, tols: FloatArray, linf: bool
) -> list[Face | None]:
    """The faces of a stack of spatial hard-contact pyramid grasps (G, n, m, p), where simple.

    ``directions`` (G, p), ``values`` and ``tols`` (G,) as for
    :func:`~._faces.simplicial_l1_faces`; ``None`` where :func:`~._faces.face_of` must decide.
    """
    m = wrenches.shape[2]
    scores = np.einsum("gimp,gp->gim", wrenches, directions)
    bases = np.einsum("kj,gijp->gikp", _pinv_units(m), wrenches)  # (G, n, 3, p): B_i^T
    scales = np.abs(wrenches).max(axis=(1, 2, 3))
    return [
        _face(
            Problem(wrenches[g], bases[g], scores[g], directions[g], float(values[g]), linf),
            float(tols[g]),
            float(scales[g]),
        )
        for g in range(wrenches.shape[0])
    ]


@functools.lru_cache(maxsize=16)
def _pinv_units(m: int) -> FloatArray:
    """The pseudo-inverse (3, m) of a hard contact's generator units (m, 3): B^T = E^+ W."""
    units = np.concatenate([np.ones((m, 1)), edge_directions(m)], axis=1)
    out = np.linalg.pinv(units)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Problem:
    """One grasp's face problem: its wrenches (n, m, p), bases (n, 3, p), scores, a and V."""

    wrenches: FloatArray
    bases: FloatArray
    scores: FloatArray
    direction: FloatArray
    value: float
    linf: bool


def _face(problem: Problem, tol: float, scale: float) -> Face | None:
    """One grasp's face on aggregates (see the module docstring), or ``None``."""
    wrenches, scores, linf = problem.wrenches, problem.scores, problem.linf
    n, m, p = wrenches.shape
    if linf:
        top = np.maximum(scores.max(axis=1), 0.0)
        total = float(top.sum())
    else:
        top = np.full(n, max(float(scores.max()), 0.0))
        total = float(top[0])
    if abs(total - problem.value) > max(tol, RESIDUAL_RTOL * scale) or not total > tol:
        return None
    chosen = scores >= (top - tol)[:, None]
    origins = top <= tol  # (L∞ only: L1's top is the value, above tol)
    counts = chosen.sum(axis=1)
    whole = counts == m
    if np.any((counts > 2) & ~whole):
        return None
    gap = float(np.min(top - np.where(chosen, -np.inf, scores).max(axis=1)))
    if np.any(~origins):
        gap = min(gap, float(top[~origins].min()))
    unknowns = Unknowns.of(problem, chosen, whole, origins)
    M = unknowns.matrix(n if linf else 1)
    rhs = np.concatenate([problem.value * problem.direction, np.ones(M.shape[0] - p)])
    solved, _, rank, _ = np.linalg.lstsq(M, rhs, rcond=None)
    if rank < M.shape[1] or np.abs(M @ solved - rhs).max() > RESIDUAL_RTOL * max(scale, 1.0):
        return None
    weights = unknowns.positive_weights(solved, whole, m)
    if weights is None:
        return None
    foot = np.einsum("ij,ijp->p", weights, wrenches)
    if np.abs(foot - problem.value * problem.direction).max() > RESIDUAL_RTOL * max(scale, 1.0):
        return None
    return Face(weights, True, gap, unknowns.radius(wrenches, solved, weights, chosen))


@dataclass(frozen=True)
class Unknowns:
    """The unknowns of one face: 3 per whole base (its aggregate), 1 per single or origin.

    ``owner`` is each unknown's contact, ``kind`` its generator (-2 an aggregate's coordinate,
    -1 the origin).
    """

    columns: FloatArray  # (p, K)
    normals: FloatArray  # (K,): each unknown's share of its group's sum
    owner: IntArray
    kind: IntArray
    linf: bool

    @classmethod
    def of(
        cls, problem: Problem, chosen: BoolArray, whole: BoolArray, origins: BoolArray
    ) -> Unknowns:
        p = problem.wrenches.shape[-1]
        columns, normals, owners, kinds = [], [], [], []
        for i in range(chosen.shape[0]):
            if whole[i]:
                columns.append(problem.bases[i].T)
                normals.append(np.array([1.0, 0.0, 0.0]))
                owners.extend([i] * 3)
                kinds.extend([-2] * 3)
            else:
                js = np.flatnonzero(chosen[i])
                columns.append(problem.wrenches[i, js].T)
                normals.append(np.ones(js.size))
                owners.extend([i] * js.size)
                kinds.extend(js.tolist())
            if origins[i]:
                columns.append(np.zeros((p, 1)))
                normals.append(np.ones(1))
                owners.append(i)
                kinds.append(-1)
        return cls(
            np.hstack(columns),
            np.concatenate(normals),
            np.asarray(owners),
            np.asarray(kinds),
            problem.linf,
        )

    def matrix(self, groups: int) -> FloatArray:
        """The system's matrix: the columns over one row per group sum."""
        rows = np.zeros((groups, self.owner.size))
        rows[self.owner if self.linf else 0, np.arange(self.owner.size)] = self.normals
        return np.vstack([self.columns, rows])

    def positive_weights(self, solved: FloatArray, whole: BoolArray, m: int) -> FloatArray | None:
        """The (n, m) generator weights, if every one can be positive (see the module docstring)."""
        singles = self.kind != -2
        if solved[singles].size and solved[singles].min() <= WEIGHT_RTOL:
            return None
        out = np.zeros((whole.size, m))
        picked = self.kind >= 0
        out[self.owner[picked], self.kind[picked]] = solved[picked]
        for i in np.flatnonzero(whole):
            x = solved[(self.owner == i) & ~singles]
            if not x[0] > WEIGHT_RTOL:
                return None
            spread = base_weights(x[1:] / x[0], m)
            if spread is None:
                return None
            out[i] = x[0] * spread
        return out

    def radius(
        self, wrenches: FloatArray, solved: FloatArray, weights: FloatArray, chosen: BoolArray
    ) -> float:
        """:func:`~._faces.inner_radius` over every candidate generator and origin."""
        contacts, generators = np.nonzero(chosen)
        origin = self.kind == -1
        p = wrenches.shape[-1]
        columns = np.hstack([wrenches[contacts, generators].T, np.zeros((p, int(origin.sum())))])
        owners = np.concatenate([contacts, self.owner[origin]])
        groups = owners if self.linf else np.zeros_like(owners)
        candidate_weights = np.concatenate([weights[contacts, generators], solved[origin]])
        return inner_radius(columns, candidate_weights, groups, p)


def base_weights(z: FloatArray, m: int) -> FloatArray | None:
    r"""Positive barycentric weights (m,) of a point z of a regular m-gon's interior, or ``None``.

    The polygon's vertices are :math:`(\cos\theta_j, \sin\theta_j)`; its gauge at z is
    :math:`g = \max_j z^\top \nu_j / \cos(\pi/m)` over its edges' normals :math:`\nu_j`. The
    weights mix the vertices' mean (the centre) and the boundary point z/g on edge j:
    :math:`(1 - g)/m + g\,\beta`. ``None`` unless :math:`g \le` :data:`DEPTH`.
    """
    vertices = edge_directions(m)
    half = math.pi / m
    angles = 2.0 * math.pi * np.arange(m) / m + half
    gauges = (np.cos(angles) * z[0] + np.sin(angles) * z[1]) / math.cos(half)
    j = int(np.argmax(gauges))
    g = float(gauges[j])
    if not g <= DEPTH:
        return None
    out = np.full(m, (1.0 - g) / m)
    if g > 0:
        a, b = vertices[j], vertices[(j + 1) % m]
        t = float(np.clip((z / g - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0))
        out[j] += g * (1.0 - t)
        out[(j + 1) % m] += g * t
    return out


__all__ = ["aggregate_faces", "base_weights"]
