r"""Signed distance grids of meshes in Dex-Net's layout (what GraspNet-1Billion's evaluator reads).

:func:`signed_distance_grid` samples a mesh's signed distance on the grid Dex-Net's and
GraspNet's SDFGen files use: ``dims`` cells a side (100), the object's largest extent spanning
``dims - 2 padding`` of them (padding 5: :math:`\Delta x = \text{extent} / 90`), the grid
centred on the bounding box (its centre at cell ``dims / 2``), values in metres, **negative
inside**. :func:`graspopt.io.write_sdf` writes it as SDFGen text.

distance
    exact (the distance to the nearest triangle) in every cell within ``band`` cells of the
    surface — everything Dex-Net's contact search and normal estimate read lies within 3 cells —
    and beyond, the distance to the nearest cell of the band plus that cell's distance (an upper
    bound, a little above the true distance).
sign
    inside where at least 2 of 3 rays, along x, y and z through the cell's column, have crossed
    the surface an odd number of times before the cell (the rays are shifted by a thousandth of
    a cell off the cell centres, so that they do not run along a grid-aligned mesh's edges). The
    mesh should be closed: for an open scan the sign is only what the rays say.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core._arrays import FloatArray, whole_number
from ..errors import InvalidGeometryError
from ..io._sdf_files import MAX_SDF_CELLS, SdfGrid
from ._checks import instance, optional_instance
from ._objects import MeshObject
from ._raycast import RayCaster

SDF_DIMS = 100
"""Cells a side of Dex-Net's SDF grids."""

SDF_PADDING = 5
"""Cells between the object's bounding box and the grid's faces along its largest extent."""

SDF_BAND = 3
"""Cells from the surface within which distances are exact."""

PAIRS_PER_CHUNK = 2_000_000
"""Cell-triangle pairs measured at once."""

MAX_EDGE_CELLS = 4
"""Triangles are split until no edge is longer than this many cells (a large triangle's box of
cells would be mostly far from it)."""

RAY_JITTER = (1.234e-3, 2.345e-3)
"""Offsets of the sign rays from the cell centres, in cells (off any grid-aligned edge)."""

MAX_CROSSINGS = 100_000
"""Crossings followed along one ray before giving up (a mesh of that many layers)."""


@dataclass(frozen=True)
class _Triangles:
    """What the distance of a point to each triangle needs, computed once per triangle."""

    a: FloatArray
    ab: FloatArray
    ac: FloatArray
    normal: FloatArray
    d00: FloatArray
    d01: FloatArray
    d11: FloatArray
    center: FloatArray
    reach: FloatArray

    @classmethod
    def of(cls, tri: FloatArray) -> _Triangles:
        a, ab, ac = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        normal = np.cross(ab, ac)
        normal /= np.linalg.norm(normal, axis=1)[:, None]
        center = tri.mean(axis=1)
        reach = np.max(np.linalg.norm(tri - center[:, None, :], axis=2), axis=1)
        d00, d01, d11 = (np.einsum("ij,ij->i", u, v) for u, v in ((ab, ab), (ab, ac), (ac, ac)))
        return cls(a, ab, ac, normal, d00, d01, d11, center, reach)


def _closest_distances(points: FloatArray, t: _Triangles, which: np.ndarray) -> FloatArray:
    r"""The distance from each point to its triangle ``which``.

    It is the distance to the plane inside the triangle, else to the nearest of its edges
    (squared distances expanded in the dot products :math:`v \cdot ab`, :math:`v \cdot ac` of
    :math:`v = p - a`).
    """
    v = points - t.a[which]
    d20 = np.einsum("ij,ij->i", v, t.ab[which])
    d21 = np.einsum("ij,ij->i", v, t.ac[which])
    vv = np.einsum("ij,ij->i", v, v)
    height = np.einsum("ij,ij->i", v, t.normal[which])
    d00, d01, d11 = t.d00[which], t.d01[which], t.d11[which]
    denom = d00 * d11 - d01 * d01
    beta = (d11 * d20 - d01 * d21) / denom
    gamma = (d00 * d21 - d01 * d20) / denom
    inside = (beta >= 0) & (gamma >= 0) & (beta + gamma <= 1)
    s = np.clip(d20 / d00, 0, 1)
    on_ab = vv - 2 * s * d20 + s * s * d00
    s = np.clip(d21 / d11, 0, 1)
    on_ac = vv - 2 * s * d21 + s * s * d11
    bc = d00 - 2 * d01 + d11
    s = np.clip((d21 - d20 - d01 + d00) / bc, 0, 1)
    on_bc = (
        vv
        + (1 - s) ** 2 * d00
        + s * s * d11
        - 2 * (1 - s) * d20
        - 2 * s * d21
        + 2 * s * (1 - s) * d01
    )
    edge = np.sqrt(np.maximum(np.minimum(np.minimum(on_ab, on_ac), on_bc), 0.0))
    return np.asarray(np.where(inside, np.abs(height), edge))


def _band_distances(
    tri: FloatArray, origin: FloatArray, dx: float, dims: int, band: int
) -> FloatArray:
    """Distances to the surface of every cell within ``band`` cells of a triangle (inf elsewhere).

    Each triangle is measured against the cells of its bounding box grown by ``band`` cells
    (those farther from its centre than its reach plus the band are skipped); triangles with
    boxes of one size are taken together.
    """
    reach = band + 1  # (a cell more: those exactly band cells away are measured too)
    low = np.clip(np.floor((tri.min(axis=1) - origin) / dx).astype(np.int64) - reach, 0, dims - 1)
    high = np.clip(np.ceil((tri.max(axis=1) - origin) / dx).astype(np.int64) + reach, 0, dims - 1)
    sizes = high - low + 1
    geometry = _Triangles.of(tri)
    out = np.full(dims**3, np.inf)
    kinds, kind_of = np.unique(sizes, axis=0, return_inverse=True)
    for k, size in enumerate(kinds):
        offsets = np.indices(tuple(size)).reshape(3, -1).T
        members = np.flatnonzero(kind_of.ravel() == k)
        step = max(1, PAIRS_PER_CHUNK // len(offsets))
        for start in range(0, len(members), step):
            chunk = members[start : start + step]
            cell = (low[chunk][:, None, :] + offsets[None, :, :]).reshape(-1, 3)
            which = np.repeat(chunk, len(offsets))
            points = origin + dx * cell
            gap = points - geometry.center[which]
            keep = np.einsum("ij,ij->i", gap, gap) <= (geometry.reach[which] + reach * dx) ** 2
            cell, which, points = cell[keep], which[keep], points[keep]
            d = _closest_distances(points, geometry, which)
            np.minimum.at(out, (cell[:, 0] * dims + cell[:, 1]) * dims + cell[:, 2], d)
    return out.reshape(dims, dims, dims)


def _far_distances(distance: FloatArray, dx: float, band: int) -> FloatArray:
    """Fill the cells beyond the band through their nearest band cell (an upper bound)."""
    from scipy.ndimage import distance_transform_edt

    inside_band = distance <= (band + 0.5) * dx  # (all measured: boxes reach a cell farther)
    if not inside_band.any():
        raise InvalidGeometryError("no grid cell lies near the mesh's surface")
    gap, nearest = distance_transform_edt(~inside_band, return_indices=True)
    through = distance[nearest[0], nearest[1], nearest[2]] + gap * dx
    return np.asarray(np.where(inside_band, distance, through))


def _parities(caster: RayCaster, origin: FloatArray, dx: float, dims: int, axis: int) -> np.ndarray:
    """Per cell, whether a ray along ``axis`` through its column crossed the surface oddly often."""
    others = [k for k in range(3) if k != axis]
    j, k = np.meshgrid(np.arange(dims), np.arange(dims), indexing="ij")
    starts = np.zeros((dims * dims, 3))
    starts[:, axis] = origin[axis] - dx
    starts[:, others[0]] = origin[others[0]] + dx * (j.ravel() + RAY_JITTER[0])
    starts[:, others[1]] = origin[others[1]] + dx * (k.ravel() + RAY_JITTER[1])
    direction = np.zeros((dims * dims, 3))
    direction[:, axis] = 1.0
    counts = np.zeros((dims * dims, dims + 1), dtype=np.int64)
    column = np.arange(dims * dims)
    at, skip = starts.copy(), np.full(dims * dims, -1)
    length = np.full(dims * dims, (dims + 1) * dx)
    for _ in range(MAX_CROSSINGS):
        if column.size == 0:
            break
        face, t = caster.first_hits(at, direction[column], length, exclude=skip)
        hit = face >= 0
        column, at, skip, length, t = column[hit], at[hit], face[hit], length[hit], t[hit]
        at = at.copy()
        at[:, axis] += t
        length = length - t
        index = np.clip(np.floor((at[:, axis] - origin[axis]) / dx).astype(np.int64) + 1, 0, dims)
        np.add.at(counts, (column, index), 1)
    odd = (np.cumsum(counts, axis=1)[:, :dims] % 2).astype(bool)
    grid = odd.reshape(dims, dims, dims)  # (column (j, k), then the cell along the axis)
    moved = [0, 0, 0]
    moved[axis] = 2
    moved[others[0]], moved[others[1]] = 0, 1
    return np.asarray(np.transpose(grid, moved))


def _small_triangles(obj: MeshObject, dx: float) -> FloatArray:
    """The object's triangles, split until every edge is at most :data:`MAX_EDGE_CELLS` cells."""
    from trimesh.remesh import subdivide_to_size

    vertices, faces = subdivide_to_size(obj.vertices, obj.faces, MAX_EDGE_CELLS * dx, max_iter=30)
    return np.asarray(vertices, dtype=float)[np.asarray(faces)]


def signed_distance_grid(
    obj: MeshObject,
    *,
    dims: int = SDF_DIMS,
    padding: int = SDF_PADDING,
    band: int = SDF_BAND,
    caster: Any = None,
) -> SdfGrid:
    """The signed distance grid of ``obj`` in Dex-Net's layout (see the module docstring).

    Parameters
    ----------
    obj : MeshObject
        The object (its frame is the grid's: metres).
    dims : int
        Cells a side (default 100).
    padding : int
        Cells between the bounding box and the grid's faces along the largest extent (default 5).
    band : int
        Cells from the surface within which distances are exact (default 3).
    caster : RayCaster, optional
        A ray caster built on ``obj`` (default: one is built).

    Returns
    -------
    SdfGrid
        The grid, in metres, negative inside (:func:`graspopt.io.write_sdf` writes it).

    Raises
    ------
    InvalidGraspError
        If ``dims``, ``padding`` or ``band`` is not a whole number in its range (``dims`` 8 to
        512, ``padding`` 1 to ``dims / 2 - 1``, ``band`` 2 to 10), or ``caster`` is not a
        :class:`RayCaster`.

    Examples
    --------
    >>> import trimesh
    >>> from graspopt.mesh import load_object
    >>> box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]))
    >>> grid = signed_distance_grid(box, dims=24, padding=2)
    >>> grid.dims, round(grid.dx, 6), bool(grid.values[12, 12, 12] < 0)
    ((24, 24, 24), 0.003, True)
    """
    instance(obj, MeshObject, "obj")
    n = whole_number(dims, "dims", minimum=8, maximum=round(MAX_SDF_CELLS ** (1 / 3)))
    pad = whole_number(padding, "padding", minimum=1, maximum=n // 2 - 1)
    width = whole_number(band, "band", minimum=2, maximum=10)
    tool = optional_instance(caster, RayCaster, "caster") or RayCaster(obj.vertices, obj.faces)
    lo, hi = obj.vertices.min(axis=0), obj.vertices.max(axis=0)
    dx = float(np.max(hi - lo)) / (n - 2 * pad)
    origin = (lo + hi) / 2 - (n / 2) * dx
    distance = _far_distances(
        _band_distances(_small_triangles(obj, dx), origin, dx, n, width), dx, width
    )
    votes = sum(_parities(tool, origin, dx, n, axis).astype(np.int64) for axis in range(3))
    return SdfGrid(np.where(votes >= 2, -distance, distance), origin, dx)


__all__ = ["SDF_BAND", "SDF_DIMS", "SDF_PADDING", "signed_distance_grid"]
