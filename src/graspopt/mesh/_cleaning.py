r"""Checking and cleaning a triangle mesh as it is loaded.

:func:`checked_arrays` refuses what cannot be a mesh — a vertex that is NaN or infinite (trimesh's
own processing would silently drop it with its faces), faces that refer to vertices that do not
exist, arrays of the wrong shape — naming how many entries are wrong and which.

:func:`cleaned` then makes the mesh one graspopt can trust, whatever its size and position (all
in the local, normalised frame of :mod:`._local_frame`, so the result does not depend on either):

1. vertices that agree to :data:`MERGE_DIGITS` decimals of the normalised coordinates are merged
   (an STL file stores each triangle's corners separately);
2. faces with a repeated vertex or zero area are dropped;
3. duplicated faces (the same three vertices, in any order) are kept once: a copy would change
   which edges look open and so the centre of mass, and the pad patches of face contacts;
4. vertices no face uses are dropped;
5. the winding is made consistent across every shared edge (:func:`consistent_winding`: a
   breadth-first search over the faces, with scipy's sparse graphs; trimesh's own repair needs
   networkx, which ``graspopt[mesh]`` does not install);
6. a closed mesh whose signed volume is negative is turned inside out, so normals point outward.
"""

from __future__ import annotations

import numpy as np

from ..core._arrays import FloatArray, IntArray, bounded_repr, numeric_array
from ..errors import InvalidGeometryError, InvalidGraspError
from ._local_frame import LocalFrame
from ._triangles import triangle_areas, volume_centroid

MERGE_DIGITS = 8
"""Vertices whose normalised coordinates (the object's largest extent in (1/2, 1]) agree to this
many decimals are one vertex (trimesh's merging tolerance, 1e-8, relative to the object)."""

MAX_VERTICES = 10**8
"""The most vertices (and faces) of a mesh graspopt takes."""

MAX_REPORTED = 5
"""An error lists at most this many of the offending entries."""


def _listed(indices: np.ndarray) -> str:
    shown = ", ".join(str(int(i)) for i in indices[:MAX_REPORTED])
    return shown + (", ..." if indices.size > MAX_REPORTED else "")


def checked_arrays(vertices: object, faces: object, where: str) -> tuple[FloatArray, IntArray]:
    """``vertices`` ``(m, 3)`` float and ``faces`` ``(k, 3)`` int of a mesh, or an error naming ``where``."""
    try:
        v = numeric_array(vertices, "vertices", max_size=3 * MAX_VERTICES)
        f = np.array(faces)
    except (InvalidGraspError, ValueError, TypeError, OverflowError, RecursionError) as exc:
        raise InvalidGeometryError(f"{where}: {exc}") from None
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] == 0:
        raise InvalidGeometryError(
            f"{where}: vertices must have shape (m, 3), m >= 1, got {v.shape}"
        )
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
        raise InvalidGeometryError(
            f"{where}: faces must be triangles, shape (k, 3) with k >= 1, got {f.shape}"
        )
    if f.size > 3 * MAX_VERTICES:
        raise InvalidGeometryError(f"{where}: more than {MAX_VERTICES:,} faces")
    if f.dtype.kind not in "iu":
        raise InvalidGeometryError(
            f"{where}: faces must be vertex indices (integers), got {f.dtype}"
        )
    out_of_range = np.flatnonzero(np.any((f < 0) | (f >= len(v)), axis=1))
    if out_of_range.size:
        first = f[out_of_range[0]].tolist()
        raise InvalidGeometryError(
            f"{where}: {out_of_range.size} face(s) refer to vertices that do not exist (there are "
            f"{len(v)}; face {out_of_range[0]} is {bounded_repr(first)}): a corrupt file, or a "
            "header that lies about its counts"
        )
    non_finite(v, where)
    return v, f.astype(np.int64)


def non_finite(vertices: FloatArray, where: str, after: str = "") -> None:
    """An error naming how many vertices have a NaN or an infinite coordinate, and which."""
    bad = np.flatnonzero(~np.all(np.isfinite(vertices), axis=1))
    if bad.size:
        raise InvalidGeometryError(
            f"{where}: {bad.size} of {len(vertices)} vertices are not finite{after} "
            f"(NaN, inf, or a number too large for a float): vertex {_listed(bad)} "
            f"(the first is {vertices[bad[0]].tolist()})"
        )


SINGLE_PRECISION_RTOL = 1e-3
"""Single-precision coordinates (an STL, a PLY of floats) whose spacing exceeds this fraction of
the object's size have lost its shape in the file."""


def coarse_single_precision(vertices: FloatArray, where: str) -> None:
    r"""Refuse a mesh whose file could not hold its shape where it lies.

    An STL (and most PLY files) stores each coordinate in single precision, whose spacing near
    :math:`x` is about :math:`6 \cdot 10^{-8} |x|`: a 4 cm box saved 100 km from the file's origin
    has its corners rounded to 7.8 mm, and 10,000 km away it is a flat sliver. When every
    coordinate is a single-precision number and that spacing at the largest coordinate exceeds
    :data:`SINGLE_PRECISION_RTOL` of the object's size, the shape in the file is not the object's,
    and no label of it could be right: the error says so instead.
    """
    size = float(np.max(np.ptp(vertices, axis=0), initial=0.0))
    if size == 0 or not np.array_equal(vertices.astype(np.float32), vertices):
        return
    largest = float(np.abs(vertices).max())
    spacing = float(np.spacing(np.float32(largest)))
    if spacing > SINGLE_PRECISION_RTOL * size:
        raise InvalidGeometryError(
            f"{where}: its coordinates are single-precision numbers, whose spacing near the "
            f"largest, {largest:.3g}, is {spacing:.3g}: {spacing / size:.2g} of the object's size "
            f"{size:.3g}, so the file has lost the shape (it lies too far from its origin). "
            "Save the mesh moved near its origin, or in a double-precision format such as OBJ"
        )


def cleaned(vertices: FloatArray, faces: IntArray) -> tuple[FloatArray, IntArray]:
    """The mesh after the steps of the module notes (vertex values are kept, never rounded)."""
    frame = LocalFrame.around(vertices)
    local = frame.to_local(vertices)
    _, first, inverse = np.unique(
        np.round(local, MERGE_DIGITS), axis=0, return_index=True, return_inverse=True
    )
    f = inverse.reshape(-1)[faces]
    v_local = local[first]
    distinct = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    f = f[distinct & (triangle_areas(v_local[f]) > 0)]
    if len(f):
        _, once = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
        f = f[np.sort(once)]
    used, f = np.unique(f, return_inverse=True)
    f = f.reshape(-1, 3)
    kept, v_local = first[used], v_local[used]
    f = consistent_winding(f)
    if len(f) and _closed(f) and volume_centroid(v_local[f])[0] < 0:
        f = f[:, ::-1].copy()
    return vertices[kept], f


def _edges(faces: IntArray) -> tuple[IntArray, IntArray, IntArray]:
    """The directed edges of the faces ``(3k, 2)``, their face, and an id per undirected edge."""
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    owner = np.repeat(np.arange(len(faces)), 3)
    _, edge_id = np.unique(np.sort(directed, axis=1), axis=0, return_inverse=True)
    return directed, owner, edge_id.reshape(-1)


def _closed(faces: IntArray) -> bool:
    """Whether every edge is shared by exactly two faces."""
    _, _, edge_id = _edges(faces)
    return bool(np.all(np.bincount(edge_id) == 2))


def consistent_winding(faces: IntArray) -> IntArray:
    """``faces`` with some reversed so that every edge shared by two faces runs opposite ways.

    The faces of each connected patch follow its lowest-numbered face across shared edges,
    breadth first; a patch then takes the winding most of its faces had (an open surface has no
    inside to tell which way is out). A non-orientable surface, a Möbius strip, cannot be made
    consistent: it keeps one seam.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    n = len(faces)
    if n == 0:
        return faces
    directed, owner, edge_id = _edges(faces)
    counts = np.bincount(edge_id)
    shared = np.flatnonzero(counts[edge_id] == 2)
    shared = shared[np.argsort(edge_id[shared], kind="stable")]
    a, b = shared[0::2], shared[1::2]
    # two faces that run through their shared edge the same way disagree
    disagree = np.all(directed[a] == directed[b], axis=1)
    if not disagree.any():
        return faces
    pairs = np.sort(np.stack([owner[a], owner[b]], axis=1), axis=1)
    key, once = np.unique(pairs[:, 0] * (n + 1) + pairs[:, 1], return_index=True)
    pairs, disagree = pairs[once], disagree[once]
    adjacency = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, patch = connected_components(adjacency, directed=False)
    _, roots = np.unique(patch, return_index=True)
    # a virtual face n joins the lowest face of every patch: one search reaches them all
    rows = np.concatenate([pairs[:, 0], roots])
    cols = np.concatenate([pairs[:, 1], np.full(roots.size, n)])
    graph = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n + 1, n + 1)).tocsr()
    _, parent = breadth_first_order(graph, n, directed=False, return_predecessors=True)
    parent = parent[:n].astype(np.int64)
    # whether each face disagrees with its parent in the search (the roots agree with n)
    lo, hi = np.minimum(np.arange(n), parent), np.maximum(np.arange(n), parent)
    where = np.minimum(np.searchsorted(key, lo * (n + 1) + hi), max(key.size - 1, 0))
    found = (parent < n) & (key[where] == lo * (n + 1) + hi)
    step = (found & disagree[where]).astype(np.int8)
    # the parity of flips up to the virtual face, by pointer doubling (log(depth) rounds)
    up = np.append(parent, n)
    parity = np.append(step, 0).astype(np.int8)
    while np.any(up != up[up]):
        parity = parity ^ parity[up]
        up = up[up]
    flip = parity[:n].astype(bool)
    # each patch keeps the winding most of its faces have
    flipped, size = np.bincount(patch, weights=flip), np.bincount(patch)
    flip ^= (2 * flipped > size)[patch]
    out = faces.copy()
    out[flip] = out[flip][:, ::-1]
    return out
