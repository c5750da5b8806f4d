r"""One beneath–beyond step of the inner polytope: its contract, a NumPy kernel and its compiled twin.

The polytope of :mod:`._polytope` lives in arrays with spare rows, so a step writes in place. A
step is a few dozen operations on arrays of a few dozen rows, where NumPy's per-call overhead is
all the cost; the same step compiled from C (``_kernel.c``, built at install when a C compiler is
there) is many times faster. The two kernels share one contract:

``kernel(vertices, facets, neighbors, normals, offsets, distances, errors, interior, metric,
n_slots, index, seed, eps, scale)``
    adds ``vertices[index]`` in place and returns ``(status, seen, new, nearest)``; see
    :func:`step_numpy`. ``vertices``, ``normals`` (capacity, p), ``offsets``, ``distances`` and
    ``errors`` (capacity,), ``interior`` and ``metric`` (p,) are float64, ``facets`` and
    ``neighbors`` (capacity, p) int64, all C-contiguous (the facet arrays writable).

The constants of the contract (:data:`FLAT_RTOL`, :data:`PLANE_RTOL`, :data:`SOLVE_RTOL`,
:data:`ROUNDING`, the statuses, :func:`vertex_limit`) are exported by the compiled module too, and a test asserts that both kernels agree on them.
:func:`checked_step` validates the arrays before either kernel runs.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from types import ModuleType

import numpy as np

from ...core._arrays import FloatArray, IntArray

FLAT_RTOL = 1e-13
"""A facet whose plane passes closer than this (relative) to the interior point counts as flat
(and a new facet whose pencil plane has a normal this much shorter than the point's distance)."""

MAX_DIMENSION = 64
"""The largest wrench-space dimension p the kernels accept."""

ROUNDING = 2 * float(np.finfo(float).eps)
"""Rounding of one pencil plane, relative to the distances and the scale it combines."""

PLANE_RTOL = 1e-13
"""A new facet keeps its pencil plane while the error bound it inherits stays within this
fraction of the scale; past it, the plane is computed from the facet's own vertices."""

SOLVE_RTOL = 64 * float(np.finfo(float).eps)
"""The error bound given to a plane computed from its vertices (relative to the scale)."""

OK, NOT_SEEN, TORN, FULL, TOO_MANY_VERTICES = range(5)
"""Kernel statuses: done; no facet sees the point; the horizon is not a closed ridge cycle or a
new plane is flat; not enough spare rows; vertex indices no longer fit the ridge keys."""

Kernel = Callable[
    [
        FloatArray,
        IntArray,
        IntArray,
        FloatArray,
        FloatArray,
        FloatArray,
        FloatArray,
        FloatArray,
        FloatArray,
        int,
        int,
        int,
        float,
        float,
    ],
    tuple[int, int, int, int],
]


@cache
def leave_one_out(size: int) -> IntArray:
    """Row j lists ``0..size-1`` without j: index array of the faces of a simplex's facets."""
    return np.array([[i for i in range(size) if i != j] for j in range(size)], dtype=np.int64)


def key_bits(p: int) -> int:
    """Bits per vertex index in a sub-ridge key (p - 2 indices packed into 64 bits)."""
    return 64 // max(p - 2, 1)


def vertex_limit(p: int) -> int:
    """Vertex indices ``0 .. vertex_limit(p) - 1`` fit a sub-ridge key (0: no limit below 2^63)."""
    bits = key_bits(p)
    return 1 << bits if bits < 63 else 0


def step_numpy(
    vertices: FloatArray,
    facets: IntArray,
    neighbors: IntArray,
    normals: FloatArray,
    offsets: FloatArray,
    distances: FloatArray,
    errors: FloatArray,
    interior: FloatArray,
    metric: FloatArray,
    n_slots: int,
    index: int,
    seed: int,
    eps: float,
    scale: float,
) -> tuple[int, int, int, int]:
    r"""One beneath–beyond step, in place: cone the horizon of the facets seen from a point.

    Rows ``[:n_slots]`` of the facet arrays are in use (dead rows have offset and distance
    ``+inf`` and a zero normal); the rest is spare capacity. The point is ``x = vertices[index]``,
    newer than every vertex of a facet. Facet f is :math:`a_f^\top y \le b_f` with unit
    :math:`a_f`, in the polytope's coordinates :math:`y = D x` (``metric`` is the diagonal of D);
    its distance from the origin in the original coordinates x is
    :math:`b_f / \lVert D a_f \rVert`, and ``errors[f]`` bounds how far its vertices may lie off
    its plane.

    * Seen region: the facets with :math:`a_f^\top x - b_f >` ``eps`` connected to ``seed``
      through seen neighbours (every such facet when ``seed < 0``), as robust quickhull does: a
      far facet that rounding calls visible cannot then tear the surface.
    * New facets: one per horizon ridge (seen facet S, unseen facet O), the ridge plus x, written
      from row ``n_slots`` on. Its plane is the one of the pencil through the ridge that passes
      through x, :math:`d_S (a_O, b_O) - d_O (a_S, b_S)` with :math:`d = a^\top x - b`, when the
      error bound it inherits, :math:`(|d_S| e_O + |d_O| e_S + 2\epsilon (|d_S| + |d_O|)\,s) /
      \lVert\cdot\rVert` (s the ``scale``), stays within :data:`PLANE_RTOL` s; otherwise it is
      computed from the facet's own vertices (:func:`planes_through`). A flat new facet tears the
      step.
    * Convexity: every ridge of the new cone must be convex to within ``eps`` — the far vertex of
      O inside the new facet's plane, and across each ridge between two new facets the other's
      far vertex — so the surface stays the boundary of a convex polytope.
    * Pairing: the new facets meet across the sub-ridges through x, each of which must occur
      exactly twice.

    Nothing is written unless the whole step is consistent. Returns ``(status, seen, new,
    nearest)``: status :data:`OK`, :data:`NOT_SEEN`, :data:`TORN`, :data:`FULL` or
    :data:`TOO_MANY_VERTICES`, the numbers of facets seen and made, and (after :data:`OK`, else
    -1) the first row of least distance — the facet the exact method asks about next.
    """
    p = facets.shape[1]
    in_use = neighbors[:n_slots]
    if n_slots and (in_use.min() < 0 or in_use.max() >= n_slots):
        raise ValueError("neighbors: a facet index is outside [0, n_slots)")
    x = vertices[index]
    beyond = normals[:n_slots] @ x - offsets[:n_slots]
    seen = beyond > eps
    if seed >= 0:
        if not seen[seed]:
            return NOT_SEEN, 0, 0, -1
        seen = _connected(neighbors[:n_slots], seen, seed)
    seen_ids = np.flatnonzero(seen)
    if seen_ids.size == 0:
        return NOT_SEEN, 0, 0, -1
    nb = neighbors[seen_ids]  # (S, p)
    hs, hj = np.nonzero(~seen[nb])
    n_new = hs.size
    if n_new < p:
        return TORN, seen_ids.size, n_new, -1
    if n_slots + n_new > offsets.size:
        return FULL, seen_ids.size, n_new, -1
    inner, outer = seen_ids[hs], nb[hs, hj]
    outer_slot = np.argmax(neighbors[outer] == inner[:, None], axis=1)
    if np.any(neighbors[outer, outer_slot] != inner):
        return TORN, seen_ids.size, n_new, -1
    ridges = facets[inner[:, None], leave_one_out(p)[hj]]  # (H, p-1), sorted
    planes = _new_planes(
        vertices, ridges, x, interior, normals, offsets, errors, beyond, inner, outer, scale
    )
    if planes is None:
        return TORN, seen_ids.size, n_new, -1
    new_normals, new_offsets, new_errors = planes
    far = vertices[facets[outer, outer_slot]]  # the vertex of O opposite the ridge
    if np.any(np.einsum("hp,hp->h", new_normals, far) - new_offsets > eps):
        return TORN, seen_ids.size, n_new, -1
    limit = vertex_limit(p)
    if limit and index + 1 > limit:
        return TOO_MANY_VERTICES, seen_ids.size, n_new, -1
    bits = key_bits(p)
    # each sub-ridge through x is the ridge without one vertex: row h*(p-1)+k drops vertex k
    subs = ridges[:, leave_one_out(p - 1)].reshape(-1, p - 2).astype(np.uint64)
    shifts = np.uint64(bits) * np.arange(p - 3, -1, -1, dtype=np.uint64)
    keys = np.bitwise_or.reduce(subs << shifts, axis=1) if p > 3 else subs[:, 0]
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    if (
        sorted_keys.size % 2
        or np.any(sorted_keys[0::2] != sorted_keys[1::2])
        or np.any(sorted_keys[1:-1:2] == sorted_keys[2::2])
    ):
        return TORN, seen_ids.size, n_new, -1
    owner, slot = order // (p - 1), order % (p - 1)
    first, second = owner[0::2], owner[1::2]
    # across the ridge shared by two new facets, each one's dropped vertex is the other's far one
    far_of_second = vertices[ridges[second, slot[1::2]]]
    far_of_first = vertices[ridges[first, slot[0::2]]]
    bend = np.maximum(
        np.einsum("hp,hp->h", new_normals[first], far_of_second) - new_offsets[first],
        np.einsum("hp,hp->h", new_normals[second], far_of_first) - new_offsets[second],
    )
    if np.any(bend > eps):
        return TORN, seen_ids.size, n_new, -1
    rows = np.arange(n_slots, n_slots + n_new)
    facets[rows, : p - 1] = ridges
    facets[rows, p - 1] = index
    normals[rows], offsets[rows], errors[rows] = new_normals, new_offsets, new_errors
    scaled = new_normals * metric
    distances[rows] = new_offsets / np.sqrt(np.einsum("hp,hp->h", scaled, scaled))
    neighbors[rows, p - 1] = outer
    neighbors[outer, outer_slot] = rows
    neighbors[first + n_slots, slot[0::2]] = second + n_slots
    neighbors[second + n_slots, slot[1::2]] = first + n_slots
    offsets[seen_ids] = np.inf
    distances[seen_ids] = np.inf
    normals[seen_ids] = 0.0
    return OK, seen_ids.size, n_new, int(distances[: n_slots + n_new].argmin())


def _new_planes(
    vertices: FloatArray,
    ridges: IntArray,
    x: FloatArray,
    interior: FloatArray,
    normals: FloatArray,
    offsets: FloatArray,
    errors: FloatArray,
    beyond: FloatArray,
    inner: IntArray,
    outer: IntArray,
    scale: float,
) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """The new facets' planes and error bounds; ``None`` if flat.

    The plane is the pencil plane where it is accurate enough, else the plane through the facet's
    vertices (see :func:`step_numpy`).
    """
    dS, dO = beyond[inner], beyond[outer]
    pencil = dS[:, None] * normals[outer] - dO[:, None] * normals[inner]
    length = np.sqrt(np.einsum("hp,hp->h", pencil, pencil))
    weight = np.abs(dS) + np.abs(dO)
    error = (np.abs(dS) * errors[outer] + np.abs(dO) * errors[inner]) + ROUNDING * weight * scale
    error = error / np.where(length > 0, length, 1.0)
    exact = ~((length > 0) & (error <= PLANE_RTOL * scale))
    safe = np.where(length > 0, length, 1.0)
    new_normals = pencil / safe[:, None]
    new_offsets = (dS * offsets[outer] - dO * offsets[inner]) / safe
    new_errors = error
    if np.any(exact):
        solved = vertex_planes(vertices, ridges[exact], x, interior)
        if solved is None:
            return None
        new_normals[exact], new_offsets[exact] = solved
        new_errors[exact] = SOLVE_RTOL * scale
    return new_normals, new_offsets, new_errors


def _connected(neighbors: IntArray, visible: np.ndarray, seed: int) -> np.ndarray:
    """The facets of ``visible`` reachable from ``seed`` through visible neighbours."""
    ids = np.flatnonzero(visible)
    local = np.full(visible.size + 1, -1, dtype=np.int64)  # index -1 stays -1
    local[ids] = np.arange(ids.size)
    adjacency = local[neighbors[ids]]  # (S, p), -1 where the neighbour is unseen
    reached = np.zeros(ids.size + 1, dtype=bool)  # slot -1 is never reached
    reached[local[seed]] = True
    count = 1
    while True:
        reached[:-1] |= np.any(reached[adjacency], axis=1)
        grown = int(np.count_nonzero(reached))
        if grown == count:
            break
        count = grown
    region = np.zeros_like(visible)
    region[ids[reached[:-1]]] = True
    return region


def vertex_planes(
    vertices: FloatArray, ridges: IntArray, x: FloatArray, interior: FloatArray
) -> tuple[FloatArray, FloatArray] | None:
    """The planes of the facets ``ridge + x`` from their vertices (see :func:`planes_through`)."""
    Y = np.concatenate([vertices[ridges], np.broadcast_to(x, (ridges.shape[0], 1, x.size))], axis=1)
    return planes_through(Y, interior)


def planes_through(Y: FloatArray, interior: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    r"""Unit outward normals and offsets of the hyperplanes through each facet's vertices ``Y``.

    ``Y`` is (F, p, p); the planes are oriented away from the ``interior`` point c. The result is
    ``None`` if one of them is flat.

    The plane is :math:`a'^\top (y - c) = 1` with :math:`(Y - c)\,a' = \mathbf 1`, so
    :math:`a = a'/\lVert a'\rVert` and :math:`b = (1 + a'^\top c)/\lVert a'\rVert`. A facet is
    flat — its vertices nearly affinely dependent, or its plane nearly through c — when
    :math:`\lVert a'\rVert \max|Y - c|` exceeds :math:`1/` :data:`FLAT_RTOL`; the compiled twin
    decides the same way.
    """
    centred = Y - interior
    try:
        a = np.linalg.solve(centred, np.ones((*Y.shape[:2], 1)))[..., 0]
    except np.linalg.LinAlgError:
        return None
    length = np.sqrt(np.einsum("hp,hp->h", a, a))
    if not np.all(length * np.abs(centred).max(axis=(1, 2)) * FLAT_RTOL <= 1.0):
        return None
    return a / length[:, None], (1.0 + a @ interior) / length


compiled_module: ModuleType | None
try:
    from . import _kernel as compiled_module
except ImportError:  # pragma: no cover - built at install wherever there is a C compiler
    compiled_module = None

KERNELS: dict[str, Kernel] = {"numpy": step_numpy}
if compiled_module is not None:
    KERNELS["compiled"] = compiled_module.step
DEFAULT_KERNEL = "compiled" if "compiled" in KERNELS else "numpy"
"""The kernel the exact method uses unless told: the compiled one when it was built."""


def checked_step(
    kernel: Kernel,
    vertices: FloatArray,
    facets: IntArray,
    neighbors: IntArray,
    normals: FloatArray,
    offsets: FloatArray,
    distances: FloatArray,
    errors: FloatArray,
    interior: FloatArray,
    metric: FloatArray,
    n_slots: int,
    index: int,
    seed: int,
    eps: float,
    scale: float,
) -> tuple[int, int, int, int]:
    """Run ``kernel`` after checking dtypes, layout and shapes (``ValueError`` if they are off).

    The compiled kernel checks them too; this holds the NumPy twin to the same contract.
    """
    capacity, p = normals.shape
    for name, array, dtype, shape in (
        ("vertices", vertices, np.float64, (vertices.shape[0], p)),
        ("facets", facets, np.int64, (capacity, p)),
        ("neighbors", neighbors, np.int64, (capacity, p)),
        ("normals", normals, np.float64, (capacity, p)),
        ("offsets", offsets, np.float64, (capacity,)),
        ("distances", distances, np.float64, (capacity,)),
        ("errors", errors, np.float64, (capacity,)),
        ("interior", interior, np.float64, (p,)),
        ("metric", metric, np.float64, (p,)),
    ):
        flags = array.flags
        if array.dtype != dtype or array.shape != shape or not flags.c_contiguous:
            raise ValueError(f"{name}: expected a C-contiguous {np.dtype(dtype)} array {shape}")
        if not flags.writeable and name not in ("interior", "metric", "vertices"):
            raise ValueError(f"{name}: the array is read-only")
    if not (2 <= p <= MAX_DIMENSION and 0 <= n_slots <= capacity and -1 <= seed < n_slots):
        raise ValueError(f"inconsistent polytope arguments: p={p}, n_slots={n_slots}, seed={seed}")
    if not 0 <= index < vertices.shape[0] or not eps >= 0.0 or not scale > 0.0:
        raise ValueError(
            f"inconsistent polytope arguments: index={index}, eps={eps}, scale={scale}"
        )
    return kernel(
        vertices,
        facets,
        neighbors,
        normals,
        offsets,
        distances,
        errors,
        interior,
        metric,
        n_slots,
        index,
        seed,
        eps,
        scale,
    )
