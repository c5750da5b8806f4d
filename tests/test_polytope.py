"""The inner polytope of the exact method, and its two kernels (NumPy and compiled)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from graspopt.methods.exact import _polytope as polytope
from graspopt.methods.exact._polytope import InnerPolytope
from graspopt.methods.exact._step import KERNELS, NOT_SEEN, planes_through, step_numpy
from tolerances import PLANE

KERNEL_NAMES = sorted(KERNELS)


def grown(points: np.ndarray, kernel: str, seeded: bool) -> InnerPolytope:
    """The polytope of ``points``: a simplex of the first p + 1, then the rest one by one,
    seeded (as the exact method does) at a facet that sees the point when ``seeded``."""
    p = points.shape[1]
    poly = InnerPolytope(points[: p + 1], kernel=kernel)
    for x in points[p + 1 :]:
        seed = None
        if seeded:
            beyond = poly.normals @ x - poly.offsets
            seed = int(np.argmax(beyond)) if beyond.max() > 0 else None
        poly.add(x, seed=seed)
    return poly


def live_facets(poly: InnerPolytope) -> set[frozenset[tuple[float, ...]]]:
    """The live facets as sets of vertex coordinates (points inside are never numbered)."""
    return facets_of(poly.vertices, poly.facets[poly.alive])


def facets_of(points: np.ndarray, simplices: np.ndarray) -> set[frozenset[tuple[float, ...]]]:
    return {frozenset(tuple(points[v]) for v in row) for row in simplices}


def assert_closed_surface(poly: InnerPolytope) -> None:
    """Every live facet meets a live facet across each ridge, which points back, and the two
    share exactly the ridge's p - 1 vertices."""
    alive = poly.alive
    assert poly.n_facets == np.count_nonzero(alive)
    for f in np.flatnonzero(alive):
        for j, g in enumerate(poly.neighbors[f]):
            assert alive[g], (f, j, g)
            assert f in poly.neighbors[g], (f, g)
            ridge = set(np.delete(poly.facets[f], j))
            assert ridge <= set(poly.facets[g]) and poly.facets[f, j] not in poly.facets[g]


def assert_planes_support_the_vertices(poly: InnerPolytope) -> None:
    alive = poly.alive
    normals, offsets = poly.normals[alive], poly.offsets[alive]
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    slack = normals @ poly.vertices.T - offsets[:, None]
    assert slack.max() <= PLANE * poly.scale
    on_plane = np.take_along_axis(slack, poly.facets[alive], axis=1)  # each facet's own vertices
    assert np.abs(on_plane).max() <= PLANE * poly.scale


@pytest.mark.parametrize("kernel", KERNEL_NAMES)
@pytest.mark.parametrize(("dim", "count"), [(3, 40), (6, 30)])
@pytest.mark.parametrize("seeded", [False, True])
def test_grown_polytope_is_the_convex_hull(kernel: str, dim: int, count: int, seeded: bool) -> None:
    rng = np.random.default_rng(dim * 100 + count)
    points = rng.normal(size=(count, dim))
    poly = grown(points, kernel, seeded)
    assert_closed_surface(poly)
    assert_planes_support_the_vertices(poly)
    hull = ConvexHull(points)  # random points: the triangulated hull is unique
    assert live_facets(poly) == facets_of(points, hull.simplices)


def test_the_kernels_build_the_same_polytope(monkeypatch: pytest.MonkeyPatch) -> None:
    if "compiled" not in KERNELS:
        pytest.skip("the compiled kernel was not built")
    monkeypatch.setattr(polytope, "INITIAL_ROWS", 8)  # and make both grow their arrays
    rng = np.random.default_rng(11)
    points = rng.normal(size=(60, 6)) * rng.uniform(0.1, 10.0, size=6)
    a, b = grown(points, "numpy", True), grown(points, "compiled", True)
    assert_closed_surface(a)
    assert_closed_surface(b)
    assert live_facets(a) == live_facets(b)
    order_a = np.lexsort(a.facets[a.alive].T)
    order_b = np.lexsort(b.facets[b.alive].T)
    assert np.allclose(a.offsets[a.alive][order_a], b.offsets[b.alive][order_b], rtol=1e-12)
    assert np.allclose(a.normals[a.alive][order_a], b.normals[b.alive][order_b], atol=1e-12)


@pytest.mark.parametrize("kernel", KERNEL_NAMES)
def test_a_point_inside_changes_nothing(kernel: str) -> None:
    rng = np.random.default_rng(3)
    poly = grown(rng.normal(size=(20, 6)), kernel, True)
    before = (poly.n_vertices, poly.n_slots, poly.offsets.copy())
    assert not poly.add(poly.interior, seed=poly.nearest())
    assert not poly.add(poly.interior)
    assert (poly.n_vertices, poly.n_slots) == before[:2]
    assert np.array_equal(poly.offsets, before[2])


@pytest.mark.parametrize("kernel", KERNEL_NAMES)
def test_the_seen_region_grows_only_from_the_seed(kernel: str) -> None:
    """A facet beyond which x lies, but not connected to the seed through seen facets, is not
    removed: the kernel reports the size of the connected region only."""
    poly = InnerPolytope(np.vstack([np.zeros(3), np.eye(3)]), kernel=kernel)
    x = np.array([1.0, 1.0, 1.0])  # sees only the facet x + y + z = 1
    beyond = poly.normals @ x - poly.offsets
    seed = int(np.argmax(beyond))
    poly._vertices[poly.n_vertices] = x
    status, seen, new, nearest = KERNELS[kernel](
        *poly.step_arrays, poly.n_slots, poly.n_vertices, seed, 0.0, 1.0
    )
    assert (status, seen, new) == (0, 1, 3)
    assert nearest == int(np.argmin(poly._distances[: poly.n_slots + new]))


def test_numpy_kernel_reports_an_unseen_seed() -> None:
    poly = InnerPolytope(np.vstack([np.zeros(3), np.eye(3)]), kernel="numpy")
    poly._vertices[poly.n_vertices] = poly.interior
    status = step_numpy(*poly.step_arrays, poly.n_slots, poly.n_vertices, 0, 0.0, 1.0)
    assert status == (NOT_SEEN, 0, 0, -1)


@pytest.mark.skipif(
    os.environ.get("GRASPOPT_REQUIRE_COMPILED") != "1",
    reason="set GRASPOPT_REQUIRE_COMPILED=1 (make test does) to require the compiled kernel",
)
def test_the_compiled_kernel_was_built() -> None:
    assert "compiled" in KERNELS and polytope.DEFAULT_KERNEL == "compiled"


def test_planes_through_pass_through_their_vertices_and_face_outwards() -> None:
    rng = np.random.default_rng(5)
    for p in (3, 6):
        simplex = rng.normal(size=(p + 1, p))
        interior = simplex.mean(axis=0)
        facets = polytope.simplex_facets(p)
        planes = planes_through(simplex[facets], interior)
        assert planes is not None
        normals, offsets = planes
        on_plane = np.einsum("fkp,fp->fk", simplex[facets], normals) - offsets[:, None]
        assert np.abs(on_plane).max() <= PLANE
        assert np.all(normals @ interior < offsets)  # the interior point is inside every facet
        flat = simplex.copy()
        flat[-1] = flat[0] + 1e-15  # two vertices in one place
        assert planes_through(flat[facets], flat.mean(axis=0)) is None
