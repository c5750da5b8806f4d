r"""Points on a triangle mesh that move along its surface, within a face and across its edges.

A point is a face index and barycentric coordinates :math:`b` (:math:`b \ge 0`, :math:`\sum b = 1`),
so it is on the surface by construction: its position :math:`p = \sum_k b_k v_k` is exact to the
rounding of one affine combination. :func:`walk` moves a point by a displacement in its face's
plane; where the path leaves the face through an edge it continues on the neighbouring face, the
rest of the displacement unfolded about the shared edge (its component along the edge kept, its
component across the edge turned into the neighbour's plane): a straightest path on the surface.
At a boundary edge (an open mesh), a non-manifold edge's missing neighbour or a neighbour of zero
area the point stops on the edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray, IntArray

MAX_CROSSINGS = 64
"""The most edges one step crosses (a longer path stops where it is)."""


@dataclass(frozen=True)
class SurfaceGraph:
    """The triangles of a mesh and, for each face edge, the face on its other side.

    Attributes
    ----------
    triangles : ndarray, shape (k, 3, 3)
        The vertices of each face (any frame).
    normals : ndarray, shape (k, 3)
        The outward unit normals (0 for a face of zero area).
    across : ndarray, shape (k, 3)
        ``across[f, e]`` is the face beyond edge ``e`` of face ``f`` (edge ``e`` is opposite vertex
        ``e``), or -1 where there is none.
    """

    triangles: FloatArray
    normals: FloatArray
    across: IntArray

    @classmethod
    def build(cls, triangles: FloatArray, faces: IntArray, normals: FloatArray) -> SurfaceGraph:
        """The graph of a mesh given by its faces' vertex indices (shared edges join faces)."""
        k = len(faces)
        across = np.full((k, 3), -1, dtype=np.int64)
        owner: dict[tuple[int, int], tuple[int, int]] = {}
        usable = np.linalg.norm(normals, axis=1) > 0
        for f in range(k):
            if not usable[f]:
                continue
            for e in range(3):
                a, b = int(faces[f, (e + 1) % 3]), int(faces[f, (e + 2) % 3])
                key = (min(a, b), max(a, b))
                other = owner.get(key)
                if other is None:
                    owner[key] = (f, e)
                elif across[other[0], other[1]] == -1:
                    across[other[0], other[1]] = f
                    across[f, e] = other[0]
        return cls(np.asarray(triangles, dtype=float), np.asarray(normals, dtype=float), across)

    def points(self, faces: IntArray, bary: FloatArray) -> FloatArray:
        """The positions of points given by faces (any shape) and barycentric coordinates."""
        return np.einsum("...k,...kd->...d", bary, self.triangles[faces])


def barycentric(triangle: FloatArray, point: FloatArray) -> FloatArray:
    """The barycentric coordinates of ``point`` projected on ``triangle``'s plane."""
    a, b, c = triangle
    e1, e2, d = b - a, c - a, point - a
    m = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
    s, t = np.linalg.solve(m, [d @ e1, d @ e2])
    return np.array([1.0 - s - t, s, t])


def walk(
    graph: SurfaceGraph, face: int, bary: FloatArray, move: FloatArray, *, cross: bool = True
) -> tuple[int, FloatArray]:
    """The face and barycentric coordinates after moving by ``move`` along the surface.

    ``move`` is projected on the face's plane first (the part along the normal is dropped). With
    ``cross=False`` the point stays on its face: at an edge the rest of the move is projected on
    the edge and the point slides along it (stopping at the next edge, a vertex).
    """
    slid = False
    bary = np.asarray(bary, dtype=float).copy()
    normal = graph.normals[face]
    move = move - (move @ normal) * normal
    for _ in range(MAX_CROSSINGS):
        tri = graph.triangles[face]
        # the barycentric rate of change along move
        rate = barycentric(tri, tri[0] + move) - np.array([1.0, 0.0, 0.0])
        end = bary + rate
        # (sliding along an edge, that edge's coordinate stays 0 up to rounding)
        leaving = (end < 0) & (bary > 0) if slid else end < 0
        if not leaving.any():
            return face, _normalised(end, bary)
        t_exit = np.where(leaving, bary / np.where(leaving, bary - end, 1.0), np.inf)
        edge = int(np.argmin(t_exit))
        t = float(np.clip(t_exit[edge], 0.0, 1.0))
        at_edge = bary + t * rate
        at_edge[edge] = 0.0
        bary = _normalised(at_edge, bary)
        nxt = int(graph.across[face, edge])
        if nxt < 0 or t >= 1.0 or slid:
            return face, bary
        rest = (1.0 - t) * move
        a, b = tri[(edge + 1) % 3], tri[(edge + 2) % 3]
        axis = (b - a) / np.linalg.norm(b - a)
        if not cross:
            move, slid = (rest @ axis) * axis, True
            continue
        out_here = np.cross(axis, normal)
        if out_here @ (tri[edge] - a) > 0:
            out_here = -out_here
        here = bary @ tri
        new_normal = graph.normals[nxt]
        out_there = np.cross(axis, new_normal)
        new_tri = graph.triangles[nxt]
        inside = new_tri.mean(axis=0) - a
        if out_there @ inside < 0:
            out_there = -out_there
        move = (rest @ axis) * axis + (rest @ out_here) * out_there
        face, normal = nxt, new_normal
        bary = _normalised(barycentric(new_tri, here), np.full(3, 1.0 / 3.0))
    return face, bary


def _normalised(bary: FloatArray, fallback: FloatArray) -> FloatArray:
    """``bary`` clipped to the face (negative rounding to 0) and summing to 1, else ``fallback``."""
    clipped = np.maximum(bary, 0.0)
    total = clipped.sum()
    return clipped / total if total > 0 else np.asarray(fallback, dtype=float)


__all__ = ["MAX_CROSSINGS", "SurfaceGraph", "barycentric", "walk"]
