r"""Geometry of triangles at any scale: unit normals, areas, and the centroids of a mesh.

trimesh zeroes a face normal whose cross product is below its absolute tolerance
(:math:`\approx 10^{-12}`), which is every face of an object smaller than about a micrometre. Here
each triangle's edges are divided by their largest entry before the cross product is taken, so
the normal :math:`n = (e_1 \times e_2) / \|e_1 \times e_2\|` of a triangle (right-handed: outward
for a counter-clockwise winding seen from outside) is the same at any size; only a triangle whose
edges are parallel (zero area) has the zero normal.

The volume centroid of a closed surface is the divergence theorem over the tetrahedra
:math:`(0, a, b, c)` of its triangles,

.. math:: V = \sum_i \tfrac16\, a_i^\top (b_i \times c_i), \qquad
          \bar x = \frac{1}{V} \sum_i \tfrac16\, a_i^\top (b_i \times c_i)\,
          \frac{a_i + b_i + c_i}{4},

evaluated in the object's local frame (:mod:`._local_frame`): in world coordinates far from the
origin the terms are huge and cancel.
"""

from __future__ import annotations

import numpy as np

from ..core._arrays import FloatArray, unit_rows


def _scaled_edges(triangles: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The two edges from each triangle's first vertex, divided by their largest entry, and it."""
    e1 = triangles[:, 1] - triangles[:, 0]
    e2 = triangles[:, 2] - triangles[:, 0]
    peak = np.maximum(np.max(np.abs(e1), axis=1), np.max(np.abs(e2), axis=1))
    safe = np.where(peak > 0, peak, 1.0)[:, None]
    return e1 / safe, e2 / safe, peak


def triangle_normals(triangles: FloatArray) -> FloatArray:
    """Unit normals ``(n, 3)`` of triangles ``(n, 3, 3)`` by the right-hand rule (zero if flat)."""
    e1, e2, _ = _scaled_edges(triangles)
    normals, _ = unit_rows(np.cross(e1, e2))
    return normals


def triangle_areas(triangles: FloatArray) -> FloatArray:
    """Areas ``(n,)`` of triangles ``(n, 3, 3)``."""
    e1, e2, peak = _scaled_edges(triangles)
    cross = np.cross(e1, e2)
    biggest = np.max(np.abs(cross), axis=1)
    _, relative = unit_rows(cross)
    with np.errstate(over="ignore", under="ignore"):
        return 0.5 * (peak * peak) * (biggest * relative)


def volume_centroid(triangles: FloatArray) -> tuple[float, FloatArray]:
    """The signed volume enclosed by triangles and its centroid (both in the triangles' frame).

    Meant for local coordinates of unit size (:mod:`._local_frame`). The volume is positive when
    the triangles are wound counter-clockwise seen from outside; it means nothing, and the
    centroid neither, for a surface that is not closed.
    """
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    six_volumes = np.einsum("ij,ij->i", a, np.cross(b, c))
    total = float(six_volumes.sum())
    if total == 0.0:
        return 0.0, np.zeros(3)
    centroid = (six_volumes @ (a + b + c)) / (4.0 * total)
    return total / 6.0, np.asarray(centroid, dtype=float)


def surface_centroid(triangles: FloatArray) -> FloatArray:
    """The area-weighted centroid of triangles: the centre of mass of a uniform shell."""
    areas = triangle_areas(triangles)
    return np.asarray(areas @ triangles.mean(axis=1) / areas.sum(), dtype=float)
