r"""One beneath–beyond step of the inner polytope: its contract, a NumPy kernel and its compiled twin.

The polytope of :mod:`.polytope` lives in arrays with spare rows, so a step writes in place. A
step is a few dozen operations on arrays of a few dozen rows, where NumPy's per-call overhead is
all the cost; the same step compiled from C (``_polytope_step.c``, built at install when a C
compiler is there) makes the exact method 4–6× faster. The two kernels share one contract:

``kernel(vertices, facets, neighbors, normals, offsets, n_slots, index, seed, eps)``
    adds ``vertices[index]`` in place and returns ``(status, seen, new, nearest)``; see
    :func:`step_numpy`. ``vertices``, ``normals`` (capacity, p) and ``offsets`` (capacity,) are
    float64, ``facets`` and ``neighbors`` (capacity, p) int64, all C-contiguous and writable.

The constants of the contract (:data:`FLAT_RTOL`, the statuses, :func:`vertex_limit`) are
exported by the compiled module too, and a test asserts that both kernels agree on them.
:func:`checked_step` validates the arrays before either kernel runs.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from types import ModuleType

import numpy as np

from ..core.arrays import FloatArray, IntArray

FLAT_RTOL = 1e-13
"""A facet whose plane passes closer than this (relative) to the interior point counts as flat
(and a new facet whose pencil plane has a normal this much shorter than the point's distance)."""

MAX_DIMENSION = 64
"""The largest wrench-space dimension p the kernels accept."""

OK, NOT_SEEN, TORN, FULL, TOO_MANY_VERTICES = range(5)
"""Kernel statuses: done; no facet sees the point; the horizon is not a closed ridge cycle or a
new plane is flat; not enough spare rows; vertex indices no longer fit the ridge keys."""

Kernel = Callable[
    [FloatArray, IntArray, IntArray, FloatArray, FloatArray, int, int, int, float],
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
    n_slots: int,
    index: int,
    seed: int,
    eps: float,
) -> tuple[int, int, int, int]:
    r"""One beneath–beyond step, in place: cone the horizon of the facets seen from a point.

    Rows ``[:n_slots]`` of the facet arrays are in use (dead rows have offset ``+inf`` and a zero
    normal); the rest is spare capacity. The point is ``x = vertices[index]``, newer than every
    vertex of a facet.

    * Seen region: the facets with :math:`a_f^\top x - b_f >` ``eps`` connected to ``seed``
      through seen neighbours (every such facet when ``seed < 0``), as robust quickhull does: a
      far facet that rounding calls visible cannot then tear the surface.
    * New facets: one per horizon ridge (seen facet S, unseen facet O), the ridge plus x, written
      from row ``n_slots`` on. Its plane is the one of the pencil through the ridge that passes
      through x, :math:`d_S (a_O, b_O) - d_O (a_S, b_S)` with :math:`d = a^\top x - b`
      (:math:`d_S > 0 \ge d_O`), outward as a non-negative sum of outward normals.
    * Pairing: the new facets meet across the sub-ridges through x, each of which must occur
      exactly twice.

    Nothing is written unless the whole step is consistent. Returns ``(status, seen, new,
    nearest)``: status :data:`OK`, :data:`NOT_SEEN`, :data:`TORN`, :data:`FULL` or
    :data:`TOO_MANY_VERTICES`, the numbers of facets seen and made, and (after :data:`OK`, else
    -1) the first row of least offset — the facet the exact method asks about next.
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
    dS, dO = beyond[inner], beyond[outer]
    new_normals = dS[:, None] * normals[outer] - dO[:, None] * normals[inner]
    length = np.linalg.norm(new_normals, axis=1)
    if np.any(length <= FLAT_RTOL * np.maximum(dS, 1e-300)) or np.any(dO > dS):
        return TORN, seen_ids.size, n_new, -1
    new_normals /= length[:, None]
    new_offsets = (dS * offsets[outer] - dO * offsets[inner]) / length
    outer_slot = np.argmax(neighbors[outer] == inner[:, None], axis=1)
    if np.any(neighbors[outer, outer_slot] != inner):
        return TORN, seen_ids.size, n_new, -1
    ridges = facets[inner[:, None], leave_one_out(p)[hj]]  # (H, p-1), sorted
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
    rows = np.arange(n_slots, n_slots + n_new)
    facets[rows, : p - 1] = ridges
    facets[rows, p - 1] = index
    normals[rows], offsets[rows] = new_normals, new_offsets
    neighbors[rows, p - 1] = outer
    neighbors[outer, outer_slot] = rows
    owner, slot = order // (p - 1) + n_slots, order % (p - 1)
    neighbors[owner[0::2], slot[0::2]] = owner[1::2]
    neighbors[owner[1::2], slot[1::2]] = owner[0::2]
    offsets[seen_ids] = np.inf
    normals[seen_ids] = 0.0
    return OK, seen_ids.size, n_new, int(offsets[: n_slots + n_new].argmin())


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


compiled_module: ModuleType | None
try:
    from . import _polytope_step as compiled_module
except ImportError:  # pragma: no cover - built at install wherever there is a C compiler
    compiled_module = None

KERNELS: dict[str, Kernel] = {"numpy": step_numpy}
if compiled_module is not None:
    KERNELS["compiled"] = compiled_module.step
DEFAULT_KERNEL = "compiled" if compiled_module is not None else "numpy"
"""The kernel the exact method uses unless told: the compiled one when it was built."""


def checked_step(
    kernel: Kernel,
    vertices: FloatArray,
    facets: IntArray,
    neighbors: IntArray,
    normals: FloatArray,
    offsets: FloatArray,
    n_slots: int,
    index: int,
    seed: int,
    eps: float,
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
    ):
        flags = array.flags
        if array.dtype != dtype or array.shape != shape or not flags.c_contiguous:
            raise ValueError(f"{name}: expected a C-contiguous {np.dtype(dtype)} array {shape}")
        if not flags.writeable:
            raise ValueError(f"{name}: the array is read-only")
    if not (2 <= p <= MAX_DIMENSION and 0 <= n_slots <= capacity and -1 <= seed < n_slots):
        raise ValueError(f"inconsistent polytope arguments: p={p}, n_slots={n_slots}, seed={seed}")
    if not 0 <= index < vertices.shape[0] or not eps >= 0.0:
        raise ValueError(f"inconsistent polytope arguments: index={index}, eps={eps}")
    return kernel(vertices, facets, neighbors, normals, offsets, n_slots, index, seed, eps)
