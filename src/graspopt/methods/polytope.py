r"""A simplicial polytope grown one point at a time (beneath–beyond), for the exact method.

The polytope :math:`P` is stored as its facets: ``p`` vertex indices each, with the unit outward
normal :math:`a_f` and offset :math:`b_f` (:math:`a_f^\top x \le b_f` on :math:`P`). Adding a
point :math:`x` removes the facets that see it (:math:`a_f^\top x > b_f`) and cones the horizon —
the ridges between a seen and an unseen facet — to :math:`x`.

The arrays keep spare rows, so a step writes in place. The step itself — seen region, horizon,
new planes, pairing of the new facets — is a *kernel* with one contract and two implementations,
NumPy and compiled C (:mod:`.polytope_step`), tested against each other.

When rounding makes the update ill-posed — a seen region whose horizon is not a closed ridge
cycle, or a new facet that is flat — the polytope is rebuilt from its vertices by qhull, which
merges nearly coplanar facets; that is rare, and keeps the structure a closed surface.
"""

from __future__ import annotations

from functools import cache
from itertools import combinations

import numpy as np
from scipy.linalg.lapack import dgesv
from scipy.spatial import ConvexHull, QhullError

from ..core.arrays import FloatArray, IntArray
from .polytope_step import (
    DEFAULT_KERNEL,
    FLAT_RTOL,
    FULL,
    KERNELS,
    NOT_SEEN,
    OK,
    TOO_MANY_VERTICES,
    checked_step,
    leave_one_out,
    vertex_limit,
)

VISIBLE_RTOL = 1e-12
"""A point sees a facet when it lies beyond the facet's plane by more than this times the scale."""

VISIBILITY_RETRIES = 2
VISIBILITY_RETRY_FACTOR = 1e3
"""When the seen region's horizon is not a closed cycle, try again counting as seen only facets
beyond the point by 1e3 (then 1e6) times more; the seed facet stays seen. A facet left out is
within that margin of coplanar with the point: the surface stays closed and star-shaped, so the
certificate holds. Only then is the polytope rebuilt by qhull."""

INITIAL_ROWS = 512
"""Facet rows allocated at first (doubled when full): enough for a 6-D polytope of ~20 vertices."""


@cache
def simplex_facets(p: int) -> IntArray:
    """The p + 1 facets of a p-simplex on vertices 0..p, facet f omitting vertex p - f."""
    return np.array(list(combinations(range(p + 1), p)), dtype=np.int64)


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
    centred = X - interior
    if X.shape[0] == 1:  # (one facet: LAPACK directly, np.linalg's checks cost more than this)
        _, _, solution, info = dgesv(centred[0], np.ones((X.shape[1], 1)))
        if info != 0:
            return _facet_planes_by_determinants(X, interior)
        a = solution.T
    else:
        try:
            a = np.linalg.solve(centred, np.ones((*X.shape[:2], 1)))[..., 0]
        except np.linalg.LinAlgError:
            return _facet_planes_by_determinants(X, interior)
    length = np.sqrt(np.einsum("fp,fp->f", a, a))
    offsets = (1.0 + a @ interior) / length
    # a flat facet shows as a huge |a| (or inf/nan): its plane passes near the interior point
    if not length.max() * np.abs(centred).max() * FLAT_RTOL <= 1.0:
        return _facet_planes_by_determinants(X, interior)
    return a / length[:, None], offsets


def simplex_planes(simplex: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    r"""Unit outward normals and offsets of the facets of a simplex, in the order of
    :func:`simplex_facets`; ``None`` if it is flat.

    With :math:`M = [V\;\mathbf 1]` (a row per vertex), the barycentric coordinates of x are
    :math:`[x^\top\;1]\,M^{-1}`; the facet opposite vertex v is where coordinate v vanishes,
    and it is positive inside. One inverse gives every plane.
    """
    p = simplex.shape[1]
    M = np.ones((p + 1, p + 1))
    M[:, :p] = simplex
    _, _, inverse, info = dgesv(M, identity(p + 1))
    c, d = inverse[:p, ::-1], inverse[p, ::-1]  # column f: facet f, which omits vertex p - f
    length = np.sqrt(np.einsum("pf,pf->f", c, c))
    span = float(np.abs(simplex - simplex[0]).max())
    if info != 0 or not length.max() * span * FLAT_RTOL <= 1.0:
        return None
    return -(c / length).T, d / length


@cache
def identity(size: int) -> FloatArray:
    return np.eye(size)


def _facet_planes_by_determinants(
    X: FloatArray, interior: FloatArray
) -> tuple[FloatArray, FloatArray]:
    r"""Generalised cross products: with D the (p-1)×p edge matrix, :math:`a_j = (-1)^j \det
    D_{\setminus j}` (column j deleted), oriented away from the interior point."""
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
    opposite vertex ``facets[f, j]``. Removed facets stay as dead rows (offset ``+inf``) until
    they are compacted away.

    Parameters
    ----------
    simplex : ndarray, (p + 1, p)
        Affinely independent starting points.
    kernel : str, optional
        ``"compiled"`` or ``"numpy"`` (see :data:`KERNELS`); default :data:`DEFAULT_KERNEL`.
    """

    def __init__(self, simplex: FloatArray, kernel: str | None = None) -> None:
        self.p = p = simplex.shape[1]
        self.kernel_name = kernel or DEFAULT_KERNEL
        self._kernel = KERNELS[self.kernel_name]
        self._vertices = np.zeros((max(INITIAL_ROWS // 8, 2 * (p + 1)), p))
        self._vertices[: p + 1] = simplex
        self.n_vertices = p + 1
        self.interior = simplex.mean(axis=0)
        self.scale = float(np.abs(simplex).max())
        planes = simplex_planes(simplex)
        if planes is None:
            raise PolytopeError("the starting simplex is flat")
        # facet f omits vertex p - f; the facet across from its vertex v is the one omitting v
        facets = simplex_facets(p)
        self._set(facets, p - facets, *planes)
        self.rebuilds = 0

    def _set(
        self, facets: IntArray, neighbors: IntArray, normals: FloatArray, offsets: FloatArray
    ) -> None:
        size = facets.shape[0]
        capacity = max(INITIAL_ROWS, 4 * size)
        self._facets = np.zeros((capacity, self.p), dtype=np.int64)
        self._neighbors = np.zeros((capacity, self.p), dtype=np.int64)
        self._normals = np.zeros((capacity, self.p))
        self._offsets = np.full(capacity, np.inf)
        self._facets[:size], self._neighbors[:size] = facets, neighbors
        self._normals[:size], self._offsets[:size] = normals, offsets
        self.n_slots = self.n_facets = size
        self._find_nearest()

    def _find_nearest(self) -> None:
        self._nearest = int(self._offsets[: self.n_slots].argmin())

    @property
    def vertices(self) -> FloatArray:
        return self._vertices[: self.n_vertices]

    @property
    def facets(self) -> IntArray:
        """Rows in use (dead ones included: see :attr:`alive`)."""
        return self._facets[: self.n_slots]

    @property
    def neighbors(self) -> IntArray:
        return self._neighbors[: self.n_slots]

    @property
    def normals(self) -> FloatArray:
        return self._normals[: self.n_slots]

    @property
    def offsets(self) -> FloatArray:
        return self._offsets[: self.n_slots]

    @property
    def alive(self) -> np.ndarray:
        return np.isfinite(self.offsets)

    def nearest(self) -> int:
        """Index of the live facet whose plane passes closest to the origin (smallest offset)."""
        return self._nearest

    def plane(self, facet: int) -> tuple[FloatArray, float]:
        """A facet's unit outward normal (a copy) and offset."""
        return self._normals[facet].copy(), float(self._offsets[facet])

    def add(self, x: FloatArray, seed: int | None = None) -> bool:
        """Add ``x``; ``False`` (and no change) when no facet sees it.

        ``seed`` is a facet known to see x; the seen region is grown from it (see
        :func:`~.polytope_step.step_numpy`). A torn horizon is retried with stricter visibility, then rebuilt.
        """
        size = float(np.abs(x).max())
        eps = VISIBLE_RTOL * max(self.scale, size)
        index = self.n_vertices
        if index == self._vertices.shape[0]:
            self._vertices = _grown(self._vertices, 0.0)
        self._vertices[index] = x
        for _ in range(VISIBILITY_RETRIES + 1):
            status, seen, new, nearest = self._step(index, -1 if seed is None else seed, eps)
            if status == OK:
                self.n_vertices += 1
                self.scale = max(self.scale, size)
                self.n_slots += new
                self.n_facets += new - seen
                self._nearest = nearest
                if self.n_slots - self.n_facets > 2 * self.n_facets + 64:
                    self._compact()
                return True
            if status == NOT_SEEN:
                return False
            if status == TOO_MANY_VERTICES:
                raise PolytopeError(f"more than {vertex_limit(self.p):,} vertices")
            if seed is None:
                break
            # nearly coplanar facets tore the horizon: count only clearly seen ones
            beyond_seed = float(self._normals[seed] @ x - self._offsets[seed])
            eps = min(eps * VISIBILITY_RETRY_FACTOR, 0.5 * beyond_seed)
        self.n_vertices += 1
        self.scale = max(self.scale, size)
        self.rebuild()
        return True

    def _step(self, index: int, seed: int, eps: float) -> tuple[int, int, int, int]:
        while True:
            result = checked_step(
                self._kernel,
                self._vertices,
                self._facets,
                self._neighbors,
                self._normals,
                self._offsets,
                self.n_slots,
                index,
                seed,
                eps,
            )
            if result[0] != FULL:
                return result
            self._facets = _grown(self._facets, 0)
            self._neighbors = _grown(self._neighbors, 0)
            self._normals = _grown(self._normals, 0.0)
            self._offsets = _grown(self._offsets, np.inf)

    def refresh(self, facet: int) -> float:
        """Recompute one facet's plane from its vertices (the pencil updates accumulate
        rounding); returns its offset."""
        normals, offsets = facet_planes(
            self.vertices, self._facets[facet : facet + 1], self.interior
        )
        if np.any(normals[0] != 0):
            self._normals[facet], self._offsets[facet] = normals[0], offsets[0]
            self._find_nearest()
        return float(self._offsets[facet])

    def _compact(self) -> None:
        """Drop the dead facet rows and renumber the neighbours."""
        live = np.flatnonzero(self.alive)
        renumber = np.full(self.n_slots, -1, dtype=np.int64)
        renumber[live] = np.arange(live.size)
        size = live.size
        self._facets[:size] = self._facets[live]
        self._neighbors[:size] = renumber[self._neighbors[live]]
        self._normals[:size], self._offsets[:size] = self._normals[live], self._offsets[live]
        self._normals[size : self.n_slots] = 0.0
        self._offsets[size : self.n_slots] = np.inf
        self.n_slots = self.n_facets = size
        self._find_nearest()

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
        normals, offsets = facet_planes(self.vertices, facets, self.interior)
        flat = ~normals.any(axis=1)  # (qhull's merged plane for those)
        normals[flat], offsets[flat] = hull.equations[flat, :-1], -hull.equations[flat, -1]
        self._set(facets, neighbors, normals, offsets)


def _grown(array: np.ndarray, fill: float) -> np.ndarray:
    """``array`` with twice the rows, the new ones set to ``fill``."""
    extra = np.full_like(array, fill)
    return np.concatenate([array, extra])


class PolytopeError(RuntimeError):
    """The polytope could not be updated or rebuilt (internal; the exact method handles it)."""
