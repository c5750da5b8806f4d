r"""A simplicial polytope grown one point at a time (beneath–beyond), for the exact method.

The polytope :math:`P` is stored as its facets: ``p`` vertex indices each, with the unit outward
normal :math:`a_f` and offset :math:`b_f` (:math:`a_f^\top x \le b_f` on :math:`P`). Adding a
point :math:`x` removes the facets that see it (:math:`a_f^\top x > b_f`) and cones the horizon —
the ridges between a seen and an unseen facet — to :math:`x`.

The arrays keep spare rows, so a step writes in place. The step itself — seen region, horizon,
new planes, pairing of the new facets — is a *kernel* with one contract and two implementations,
NumPy and compiled C (:mod:`._step`), tested against each other.

Every facet's plane is computed from its own vertices, so the distances the exact method
certifies its lower bound with carry no accumulated rounding. When rounding makes an update
ill-posed — a seen region whose horizon is not a closed ridge cycle, a new facet that is flat or
that would bend the surface inwards — the step is retried with stricter visibility, and then the
polytope is rebuilt from its vertices by qhull, which merges nearly coplanar facets and gives
their planes.
"""

from __future__ import annotations

import time
from functools import cache
from itertools import combinations

import numpy as np

from ...core._arrays import FloatArray, IntArray
from ._step import (
    DEFAULT_KERNEL,
    FULL,
    KERNELS,
    NOT_SEEN,
    OK,
    SOLVE_RTOL,
    TOO_MANY_VERTICES,
    checked_step,
    planes_through,
    vertex_limit,
)

VISIBLE_RTOL = 1e-12
"""A point sees a facet when it lies beyond the facet's plane by more than this times the scale."""

NOISE_RTOL = 10 * VISIBLE_RTOL
"""The exact method's resolution: a support point that lies beyond the nearest facet by less than
this, in the scaled coordinates, shows that the facet supports W to rounding. The run then ends
``"optimal"`` with the gap it has, which is below ``tol`` unless Q itself is tiny against the
set's scale."""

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


StepArrays = tuple[
    FloatArray,
    IntArray,
    IntArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
]
"""vertices, facets, neighbors, normals, offsets, distances, errors, interior, metric: what a
kernel step reads and writes (:func:`~._step.checked_step`'s array arguments)."""


class InnerPolytope:
    r"""The convex hull of points added one by one, as a simplicial complex with facet planes.

    Facets are rows of sorted vertex indices; ``neighbors[f, j]`` is the facet across the ridge
    opposite vertex ``facets[f, j]``. Removed facets stay as dead rows (offset ``+inf``) until
    they are compacted away.

    The polytope lives in scaled coordinates :math:`y = D x` (``metric`` is the diagonal of D),
    where its geometry is well conditioned however unequal the scales of x (forces against
    torques); each facet also keeps its distance from the origin in the original coordinates,
    :math:`b_f / \lVert D a_f \rVert`, which is what the exact method bounds Q with.

    Parameters
    ----------
    simplex : ndarray, (p + 1, p)
        Affinely independent starting points, in scaled coordinates.
    metric : ndarray, (p,), optional
        The diagonal of D (default ones).
    kernel : str, optional
        ``"compiled"`` or ``"numpy"`` (see :data:`KERNELS`); default :data:`DEFAULT_KERNEL`.
    """

    def __init__(
        self, simplex: FloatArray, metric: FloatArray | None = None, kernel: str | None = None
    ) -> None:
        self.p = p = simplex.shape[1]
        self.kernel_name = kernel or DEFAULT_KERNEL
        self._kernel = KERNELS[self.kernel_name]
        self.metric = np.ones(p) if metric is None else np.ascontiguousarray(metric, dtype=float)
        self._vertices = np.zeros((max(INITIAL_ROWS // 8, 2 * (p + 1)), p))
        self._vertices[: p + 1] = simplex
        self.n_vertices = p + 1
        self.interior = simplex.mean(axis=0)
        self.scale = float(np.abs(simplex).max())
        # facet f omits vertex p - f; the facet across from its vertex v is the one omitting v
        facets = simplex_facets(p)
        planes = planes_through(simplex[facets], self.interior)
        if planes is None:
            raise PolytopeError("the starting simplex is flat")
        self._set(facets, p - facets, *planes)
        self.rebuilds = 0
        self.rebuild_seconds = 0.0  # (how long the last rebuild took)

    @classmethod
    def rebuilt(
        cls, vertices: FloatArray, metric: FloatArray | None = None, kernel: str | None = None
    ) -> InnerPolytope:
        """The polytope of ``vertices`` (scaled coordinates), built by qhull (:meth:`rebuild`).

        The first p + 1 rows must be affinely independent (a starting simplex). This is where the
        Python loop goes on from a polytope the compiled loop could not update.
        """
        p = vertices.shape[1]
        poly = cls(vertices[: p + 1], metric, kernel)
        poly._vertices = np.zeros((max(2 * vertices.shape[0], poly._vertices.shape[0]), p))
        poly._vertices[: vertices.shape[0]] = vertices
        poly.n_vertices = vertices.shape[0]
        poly.scale = float(np.abs(vertices).max())
        poly.rebuild()
        return poly

    def _set(
        self, facets: IntArray, neighbors: IntArray, normals: FloatArray, offsets: FloatArray
    ) -> None:
        size = facets.shape[0]
        capacity = max(INITIAL_ROWS, 4 * size)
        self._facets = np.zeros((capacity, self.p), dtype=np.int64)
        self._neighbors = np.zeros((capacity, self.p), dtype=np.int64)
        self._normals = np.zeros((capacity, self.p))
        self._offsets = np.full(capacity, np.inf)
        self._distances = np.full(capacity, np.inf)
        self._errors = np.zeros(capacity)
        self._facets[:size], self._neighbors[:size] = facets, neighbors
        self._normals[:size], self._offsets[:size] = normals, offsets
        self._distances[:size] = offsets / np.linalg.norm(normals * self.metric, axis=1)
        self._errors[:size] = SOLVE_RTOL * max(self.scale, 1e-300)
        self.n_slots = self.n_facets = size
        self._find_nearest()

    def _find_nearest(self) -> None:
        self._nearest = int(self._distances[: self.n_slots].argmin())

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
    def distances(self) -> FloatArray:
        """Each facet's distance from the origin in the original coordinates."""
        return self._distances[: self.n_slots]

    @property
    def alive(self) -> np.ndarray:
        return np.isfinite(self.offsets)

    def nearest(self) -> int:
        """Index of the live facet nearest the origin in the original coordinates."""
        return self._nearest

    def direction(self, facet: int) -> tuple[FloatArray, float]:
        r"""A facet's unit outward normal in the original coordinates, and its distance there.

        The normal is :math:`D a/\lVert D a\rVert`, and the distance is from the origin.
        """
        n = self._normals[facet] * self.metric
        return n / np.linalg.norm(n), float(self._distances[facet])

    def beyond(self, facet: int, y: FloatArray) -> float:
        """How far the scaled point ``y`` lies beyond a facet's plane (scaled coordinates)."""
        return float(self._normals[facet] @ y - self._offsets[facet])

    def add(self, y: FloatArray, seed: int | None = None, deadline: float | None = None) -> bool:
        """Add the scaled point ``y``; ``False`` (and no change) when no facet sees it.

        ``seed`` is a facet known to see y; the seen region is grown from it (see
        :func:`~._step.step_numpy`). A torn horizon is retried with stricter visibility,
        then the polytope is rebuilt — unless a ``deadline`` (``time.perf_counter()``) would pass
        before a rebuild as long as the last one ended: then :class:`PolytopeTimeout`, and no
        change.
        """
        size = float(np.abs(y).max())
        eps = VISIBLE_RTOL * max(self.scale, size)
        index = self.n_vertices
        if index == self._vertices.shape[0]:
            self._vertices = _grown(self._vertices, 0.0)
        self._vertices[index] = y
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
            eps = min(eps * VISIBILITY_RETRY_FACTOR, 0.5 * self.beyond(seed, y))
        if deadline is not None and time.perf_counter() + self.rebuild_seconds > deadline:
            raise PolytopeTimeout("no time left for a rebuild of the inner polytope")
        self.n_vertices += 1
        self.scale = max(self.scale, size)
        self.rebuild()
        return True

    @property
    def step_arrays(self) -> StepArrays:
        """The arrays a kernel step reads and writes, in the kernel's argument order."""
        return (
            self._vertices,
            self._facets,
            self._neighbors,
            self._normals,
            self._offsets,
            self._distances,
            self._errors,
            self.interior,
            self.metric,
        )

    def _step(self, index: int, seed: int, eps: float) -> tuple[int, int, int, int]:
        while True:
            result = checked_step(
                self._kernel,
                *self.step_arrays,
                self.n_slots,
                index,
                seed,
                eps,
                max(self.scale, float(np.abs(self._vertices[index]).max()), 1e-300),
            )
            if result[0] != FULL:
                return result
            self._facets = _grown(self._facets, 0)
            self._neighbors = _grown(self._neighbors, 0)
            self._normals = _grown(self._normals, 0.0)
            self._offsets = _grown(self._offsets, np.inf)
            self._distances = _grown(self._distances, np.inf)
            self._errors = _grown(self._errors, 0.0)

    def _compact(self) -> None:
        """Drop the dead facet rows and renumber the neighbours."""
        live = np.flatnonzero(self.alive)
        renumber = np.full(self.n_slots, -1, dtype=np.int64)
        renumber[live] = np.arange(live.size)
        size = live.size
        self._facets[:size] = self._facets[live]
        self._neighbors[:size] = renumber[self._neighbors[live]]
        self._normals[:size], self._offsets[:size] = self._normals[live], self._offsets[live]
        self._distances[:size] = self._distances[live]
        self._errors[:size] = self._errors[live]
        self._normals[size : self.n_slots] = 0.0
        self._offsets[size : self.n_slots] = np.inf
        self._distances[size : self.n_slots] = np.inf
        self.n_slots = self.n_facets = size
        self._find_nearest()

    def rebuild(self) -> None:
        """Rebuild the facets from the vertices with qhull (triangulated output, qhull's planes).

        Each triangulated simplex keeps the hyperplane of the qhull facet it came from: qhull
        merges nearly coplanar facets, so those planes are sound where a sliver simplex's own
        plane would not be.
        """
        from scipy.spatial import ConvexHull, QhullError  # (on first use: seldom needed)

        self.rebuilds += 1
        started = time.perf_counter()
        try:
            hull = ConvexHull(self.vertices, qhull_options="Qt Q12")
        except QhullError as exc:
            raise PolytopeError(f"qhull could not rebuild the inner polytope: {exc}") from exc
        finally:
            self.rebuild_seconds = time.perf_counter() - started
        order = np.argsort(hull.simplices, axis=1)
        facets = np.take_along_axis(hull.simplices.astype(np.int64), order, axis=1)
        neighbors = np.take_along_axis(hull.neighbors.astype(np.int64), order, axis=1)
        normals = np.ascontiguousarray(hull.equations[:, :-1])
        offsets = -hull.equations[:, -1]
        self._set(facets, neighbors, normals, offsets)
        # (a merged plane may miss its simplices' vertices by qhull's merge tolerance: say so)
        residual = np.einsum("fkp,fp->fk", self.vertices[facets], normals) - offsets[:, None]
        miss = np.abs(residual).max(axis=1)
        size = facets.shape[0]
        self._errors[:size] += miss
        # a simplex's vertices, so all its points, lie within `miss` of the plane: it is at least
        # (b - miss) / |D a| from the origin, the distance its facet certifies (qhull's merges
        # on near-duplicate points were seen to miss by 1.5e-2 of the scale)
        self._distances[:size] = (offsets - miss) / np.linalg.norm(normals * self.metric, axis=1)
        self._find_nearest()

    def scaled_inradius(self) -> float:
        """A certified inradius bound in the scaled coordinates (0 if none).

        It is the least live facet offset, each less its error bound (how far the facet's
        vertices may lie off its plane).
        """
        live = self.alive
        bound = self.offsets[live] - self._errors[: self.n_slots][live]
        return max(0.0, float(bound.min()))


def _grown(array: np.ndarray, fill: float) -> np.ndarray:
    """``array`` with twice the rows, the new ones set to ``fill``."""
    extra = np.full_like(array, fill)
    return np.concatenate([array, extra])


class PolytopeError(RuntimeError):
    """The polytope could not be updated or rebuilt (internal; the exact method handles it)."""


class PolytopeTimeout(PolytopeError):
    """A rebuild was not started: it would not have ended before the deadline."""
