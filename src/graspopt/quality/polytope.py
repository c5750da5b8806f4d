r"""A simplicial polytope grown one point at a time (beneath–beyond), for the exact method.

The polytope :math:`P` is stored as its facets: ``p`` vertex indices each, with the unit outward
normal :math:`a_f` and offset :math:`b_f` (:math:`a_f^\top x \le b_f` on :math:`P`). Adding a
point :math:`x` removes the facets that see it (:math:`a_f^\top x > b_f`) and cones the horizon —
the ridges between a seen and an unseen facet — to :math:`x`.

Facet normals are generalised cross products: with :math:`D` the :math:`(p-1)\times p` matrix of
edge vectors of a facet, :math:`a_j = (-1)^j \det D_{\setminus j}` (column j deleted), oriented
away from a fixed interior point.

When rounding makes the update ill-posed — a seen region whose horizon is not a closed ridge
cycle, or a new facet that is flat — the polytope is rebuilt from its vertices by qhull, which
merges nearly coplanar facets; that is rare, and keeps the structure a closed surface.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..contacts import FloatArray

VISIBLE_RTOL = 1e-12
"""A point sees a facet when it lies beyond the facet's plane by more than this times the scale."""

IntArray = np.ndarray

FLAT_RTOL = 1e-13
"""A facet whose plane passes closer than this (relative) to the interior point counts as flat."""


class PolytopeError(RuntimeError):
    """The polytope could not be updated or rebuilt (internal; the exact method handles it)."""


VISIBILITY_RETRIES = 2
VISIBILITY_RETRY_FACTOR = 1e3
"""When the seen region's horizon is not a closed cycle, try again counting as seen only facets
beyond the point by 1e3 (then 1e6) times more; the seed facet stays seen. A facet left out is
within that margin of coplanar with the point: the surface stays closed and star-shaped, so the
certificate holds. Only then is the polytope rebuilt by qhull."""

KEY_BITS = 12
"""Ridges are hashed into one int64 while vertex indices fit in this many bits each."""


def leave_one_out(size: int) -> IntArray:
    """Row j lists ``0..size-1`` without j: index array of the faces of a simplex's facets."""
    return np.array([[i for i in range(size) if i != j] for j in range(size)], dtype=np.int64)


def facet_planes(
    vertices: FloatArray, facets: IntArray, interior: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Unit outward normals and offsets of simplicial facets; zero normals for flat ones.

    The plane through a facet's vertices :math:`X` (rows) is :math:`a^\\top (x - c) = 1` with
    :math:`(X - c)\\,a = \\mathbf 1` and c the interior point, which is never on a facet plane;
    so :math:`a/\\|a\\|` points outward. A flat facet makes the system singular; then the
    generalised cross product (determinants of the edge matrix) is used for that batch.
    """
    X = vertices[facets]  # (F, p, p)
    try:
        a = np.linalg.solve(X - interior, np.ones((*X.shape[:2], 1)))[..., 0]
    except np.linalg.LinAlgError:
        return _facet_planes_by_determinants(X, interior)
    length = np.linalg.norm(a, axis=1)
    normals = a / length[:, None]
    offsets = (1.0 + a @ interior) / length
    span = float(np.max(np.abs(X - interior)))
    if not np.all(np.isfinite(offsets)) or np.any(length * span * FLAT_RTOL > 1.0):
        return _facet_planes_by_determinants(X, interior)
    return normals, offsets


def _facet_planes_by_determinants(
    X: FloatArray, interior: FloatArray
) -> tuple[FloatArray, FloatArray]:
    D = X[:, 1:, :] - X[:, :1, :]  # (F, p-1, p)
    p = X.shape[2]
    minors = np.swapaxes(D[:, :, leave_one_out(p)], 1, 2)  # (F, p, p-1, p-1)
    normals = np.linalg.det(minors) * (-1.0) ** np.arange(p)
    length = np.linalg.norm(normals, axis=1)
    flat = length <= 1e-300
    normals = normals / np.where(flat, 1.0, length)[:, None]
    offsets = np.einsum("fp,fp->f", normals, X[:, 0, :])
    flip = normals @ interior > offsets
    normals[flip] *= -1.0
    offsets[flip] *= -1.0
    normals[flat] = 0.0
    return normals, offsets


class InnerPolytope:
    """The convex hull of points added one by one, as a simplicial complex with facet planes.

    Facets are rows of sorted vertex indices; ``neighbors[f, j]`` is the facet across the ridge
    opposite vertex ``facets[f, j]``. Removed facets stay in the arrays as dead rows (offset
    ``+inf``) until :meth:`_compact`.

    Parameters
    ----------
    simplex : ndarray, (p + 1, p)
        Affinely independent starting points.
    """

    def __init__(self, simplex: FloatArray) -> None:
        self.p = p = simplex.shape[1]
        self.vertices = np.array(simplex, dtype=float)
        self.interior = self.vertices.mean(axis=0)
        self.drop = leave_one_out(p)
        self.subdrop = leave_one_out(p - 1)
        # facet f omits vertex p - f; the facet across from its vertex v is the one omitting v
        facets = np.array(list(combinations(range(p + 1), p)), dtype=np.int64)
        neighbors = p - facets
        self._set(facets, neighbors)
        self.rebuilds = 0
        if np.any(np.all(self.normals == 0, axis=1)):
            raise PolytopeError("the starting simplex is flat")

    def _set(self, facets: IntArray, neighbors: IntArray) -> None:
        self.facets, self.neighbors = facets, neighbors
        self.normals, self.offsets = facet_planes(self.vertices, facets, self.interior)
        self.alive = np.ones(facets.shape[0], dtype=bool)

    @property
    def scale(self) -> float:
        return float(np.max(np.abs(self.vertices)))

    @property
    def n_facets(self) -> int:
        return int(np.count_nonzero(self.alive))

    def nearest(self) -> int:
        """Index of the live facet whose plane passes closest to the origin (smallest offset)."""
        return int(np.argmin(self.offsets))

    def add(self, x: FloatArray, seed: int | None = None) -> bool:
        """Add ``x``; ``False`` (and no change) when no facet sees it.

        With ``seed`` (a facet known to see x), the seen region is grown from it through
        neighbouring facets only, as robust quickhull does: a far facet that rounding calls
        visible cannot then tear the surface.
        """
        eps = VISIBLE_RTOL * max(self.scale, float(np.max(np.abs(x))))
        beyond = self.normals @ x - self.offsets
        index = self.vertices.shape[0]
        for attempt in range(VISIBILITY_RETRIES + 1):
            seen = beyond > eps
            if seed is not None and seen[seed]:
                seen = self._connected(seen, seed)
            if not np.any(seen):
                return attempt > 0  # (after a first try the vertex is already in)
            if attempt == 0:
                self.vertices = np.vstack([self.vertices, x])
            if self._cone_horizon(np.flatnonzero(seen), seen, index):
                if np.count_nonzero(~self.alive) > 2 * self.n_facets + 64:
                    self._compact()
                return True
            if seed is None:
                break
            # nearly coplanar facets tore the horizon: count only clearly seen ones
            eps = min(eps * VISIBILITY_RETRY_FACTOR, 0.5 * float(beyond[seed]))
        self.rebuild()
        return True

    def _connected(self, visible: np.ndarray, seed: int) -> np.ndarray:
        """The facets of ``visible`` reachable from ``seed`` through visible neighbours."""
        ids = np.flatnonzero(visible)
        local = np.full(visible.size + 1, -1, dtype=np.int64)  # index -1 stays -1
        local[ids] = np.arange(ids.size)
        adjacency = local[self.neighbors[ids]]  # (S, p), -1 where the neighbour is unseen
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

    def _cone_horizon(self, seen_ids: IntArray, seen: np.ndarray, index: int) -> bool:
        """Replace the seen facets by the cone from vertex ``index`` over their horizon."""
        p = self.p
        nb = self.neighbors[seen_ids]  # (S, p)
        across = ~seen[nb]
        hs, hj = np.nonzero(across)
        if hs.size < p:
            return False
        inner = seen_ids[hs]
        outer = nb[hs, hj]
        ridges = self.facets[inner[:, None], self.drop[hj]]  # (H, p-1), sorted
        new = np.hstack([ridges, np.full((ridges.shape[0], 1), index)])
        planes = self._pencil_planes(inner, outer, self.vertices[index])
        if planes is None:
            return False
        normals, offsets = planes
        # pair the new facets across their ridges through the new vertex: each sub-ridge twice
        subs = ridges[:, self.subdrop].reshape(-1, p - 2)  # (H*(p-1), p-2), row h*(p-1)+k
        keys = subs @ (np.int64(1) << (KEY_BITS * np.arange(p - 2, dtype=np.int64)))
        if index >= 2**KEY_BITS:
            return False
        order = np.argsort(keys, kind="stable")
        sorted_keys = keys[order]
        if (
            sorted_keys.size % 2
            or np.any(sorted_keys[0::2] != sorted_keys[1::2])
            or np.any(sorted_keys[1:-1:2] == sorted_keys[2::2])
        ):
            return False
        first = self.facets.shape[0]
        owner = order // (p - 1) + first
        slot = order % (p - 1)
        new_nb = np.empty((new.shape[0], p), dtype=np.int64)
        new_nb[:, p - 1] = outer
        a, b = 0, 1
        new_nb[owner[a::2] - first, slot[a::2]] = owner[b::2]
        new_nb[owner[b::2] - first, slot[b::2]] = owner[a::2]
        # the outer facets now face the new ones
        outer_slot = np.argmax(self.neighbors[outer] == inner[:, None], axis=1)
        self.neighbors[outer, outer_slot] = np.arange(first, first + new.shape[0])
        self.facets = np.vstack([self.facets, new])
        self.neighbors = np.vstack([self.neighbors, new_nb])
        self.normals = np.vstack([self.normals, normals])
        self.offsets = np.concatenate([self.offsets, offsets])
        self.alive = np.concatenate([self.alive, np.ones(new.shape[0], dtype=bool)])
        self.alive[seen_ids] = False
        self.offsets[seen_ids] = np.inf
        self.normals[seen_ids] = 0.0
        return True

    def _pencil_planes(
        self, inner: IntArray, outer: IntArray, x: FloatArray
    ) -> tuple[FloatArray, FloatArray] | None:
        r"""Planes of the new facets from the two facets that meet at each horizon ridge.

        A plane through the ridge of a seen facet S and an unseen facet O is a combination of
        theirs; the one through x is :math:`d_S (a_O, b_O) - d_O (a_S, b_S)` with
        :math:`d = a^\top x - b` (:math:`d_S > 0 \ge d_O`), outward as a non-negative sum of
        outward normals. ``None`` when both distances vanish (x on the ridge): rebuild instead.
        """
        dS = self.normals[inner] @ x - self.offsets[inner]
        dO = self.normals[outer] @ x - self.offsets[outer]
        normals = dS[:, None] * self.normals[outer] - dO[:, None] * self.normals[inner]
        offsets = dS * self.offsets[outer] - dO * self.offsets[inner]
        length = np.linalg.norm(normals, axis=1)
        if np.any(length <= FLAT_RTOL * np.maximum(dS, 1e-300)) or np.any(dO > dS):
            return None
        return normals / length[:, None], offsets / length

    def refresh(self, facet: int) -> float:
        """Recompute one facet's plane from its vertices (the pencil updates accumulate
        rounding); returns its offset."""
        normals, offsets = facet_planes(
            self.vertices, self.facets[facet : facet + 1], self.interior
        )
        if np.any(normals[0] != 0):
            self.normals[facet], self.offsets[facet] = normals[0], offsets[0]
        return float(self.offsets[facet])

    def _compact(self) -> None:
        """Drop the dead facet rows and renumber the neighbours."""
        live = np.flatnonzero(self.alive)
        renumber = np.full(self.alive.size, -1, dtype=np.int64)
        renumber[live] = np.arange(live.size)
        self.facets = self.facets[live]
        self.neighbors = renumber[self.neighbors[live]]
        self.normals, self.offsets = self.normals[live], self.offsets[live]
        self.alive = np.ones(live.size, dtype=bool)

    def rebuild(self) -> None:
        """Rebuild the facets from the vertices with qhull (triangulated output)."""
        self.rebuilds += 1
        try:
            hull = ConvexHull(self.vertices, qhull_options="Qt Q12")
        except QhullError as exc:
            raise PolytopeError(f"qhull could not rebuild the inner polytope: {exc}") from exc
        order = np.argsort(hull.simplices, axis=1)
        facets = np.take_along_axis(hull.simplices.astype(np.int64), order, axis=1)
        neighbors = np.take_along_axis(hull.neighbors.astype(np.int64), order, axis=1)
        self._set(facets, neighbors)
        flat = np.all(self.normals == 0, axis=1)
        self.normals[flat] = hull.equations[flat, :-1]
        self.offsets[flat] = -hull.equations[flat, -1]
