"""Issue 22: fingertip grasps on a mesh, climbing the certified quality along the surface."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt import InvalidGraspError
from tolerances import EXACT_VS_HULL

trimesh = pytest.importorskip("trimesh")

from graspopt.mesh import ascend_fingertips, load_object  # noqa: E402
from graspopt.mesh._fingertips import _Fingers  # noqa: E402
from graspopt.mesh._surface_walk import SurfaceGraph, walk  # noqa: E402


def ellipsoid() -> Any:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    mesh.apply_transform(np.diag([1.0, 0.7, 1.3, 1.0]))
    return load_object(mesh)


@pytest.fixture(scope="module")
def climbed() -> Any:
    obj = ellipsoid()
    return obj, ascend_fingertips(obj, 3, 6, seed=1, rounds=15)


def test_the_ascent_never_lowers_the_certified_quality(climbed: Any) -> None:
    _, result = climbed
    before = np.array([r.value for r in result.seed_quality])
    after = np.array([r.value for r in result.quality])
    assert np.all(after >= before - 1e-12 * np.maximum(1.0, before))
    assert after.max() > 0 and np.sum(after > before * (1 + 1e-6)) >= len(before) // 2
    assert result.best == int(np.argmax(after))


def test_the_reported_quality_is_that_of_the_returned_contacts(climbed: Any) -> None:
    """Rebuilt from the returned points and normals, evaluated by the hull (another path)."""
    obj, result = climbed
    for i, reported in enumerate(result.quality):
        grasp = graspopt.Grasp(
            result.points[i] - obj.center,
            result.normals[i],
            0.5,
            edges=8,
            lam=obj.lam,
            center=np.zeros(3),
        )
        hull = graspopt.quality(grasp, "l1", method="hull")
        assert reported.certified and reported.status in ("optimal", "not_force_closure")
        EXACT_VS_HULL.assert_close(reported.value, hull.value, f"grasp {i}")


def test_contacts_lie_on_the_surface_with_their_faces_inward_normals(climbed: Any) -> None:
    obj, result = climbed
    points = result.points.reshape(-1, 3)
    _, distance, _ = trimesh.proximity.closest_point(obj.mesh, points)
    assert np.all(distance <= 1e-9 * obj.rho), distance.max()
    assert np.all(result.barycentric >= 0)
    np.testing.assert_allclose(result.barycentric.sum(axis=-1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(result.normals, -obj.face_normals[result.faces], atol=1e-15)


def test_the_same_seed_gives_the_same_grasps(climbed: Any) -> None:
    obj, result = climbed
    again = ascend_fingertips(obj, 3, 6, seed=1, rounds=15)
    np.testing.assert_array_equal(again.faces, result.faces)
    np.testing.assert_array_equal(again.barycentric, result.barycentric)
    other = ascend_fingertips(obj, 3, 6, seed=2, rounds=1)
    assert not np.array_equal(other.faces, result.faces)


def test_a_walk_across_a_box_edge_unfolds_the_path() -> None:
    """On the cube [-1, 1]^3, 1.5 along +x from the top's centre ends 0.5 down the side x = 1."""
    box = trimesh.creation.box([2.0, 2.0, 2.0])
    obj = load_object(box)
    graph = SurfaceGraph.build(obj.triangles, obj.faces, obj.face_normals)
    top = int(np.flatnonzero(obj.face_normals[:, 2] > 0.5)[0])
    start = np.array([0.0, 0.0, 1.0])
    tri = obj.triangles[top]
    # the top's centre in barycentric coordinates of its triangle (it lies on one of its edges)
    coords = np.linalg.lstsq(np.vstack([tri.T, np.ones(3)]), np.append(start, 1.0), rcond=None)[0]
    face, bary = walk(graph, top, np.clip(coords, 0, None), np.array([1.5, 0.0, 0.0]))
    end = bary @ obj.triangles[face]
    np.testing.assert_allclose(end, [1.0, 0.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(obj.face_normals[face], [1.0, 0.0, 0.0], atol=1e-12)


def test_the_surrogate_gradient_matches_finite_differences() -> None:
    obj = ellipsoid()
    graph = SurfaceGraph.build(obj.local_triangles, obj.faces, obj.face_normals)
    setup = _Fingers(obj, graph, "l1", "hard", 0.5, 0.0, 8, "surrogate")
    rng = np.random.default_rng(0)
    faces = rng.integers(0, obj.n_faces, (2, 4))
    bary = rng.dirichlet(np.ones(3), (2, 4))
    value, d_points = setup.evaluate(faces, bary)
    points = graph.points(faces, bary)
    normals = -graph.normals[faces]
    root = np.sqrt(obj.lam)

    def energy(p: np.ndarray) -> np.ndarray:
        force = normals.sum(axis=1)
        torque = root * np.cross(p, normals).sum(axis=1)
        return -(np.sum(force**2, axis=1) + np.sum(torque**2, axis=1))

    np.testing.assert_allclose(value, energy(points), rtol=1e-14)
    h = 1e-6 * obj.rho
    for j in range(4):
        for k in range(3):
            step = np.zeros_like(points)
            step[:, j, k] = h
            fd = (energy(points + step) - energy(points - step)) / (2 * h)
            np.testing.assert_allclose(d_points[:, j, k], fd, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize(("contact", "norm"), [("soft", "l1"), ("hard", "linf")])
def test_soft_fingers_and_q_infinity_climb_too(contact: str, norm: str) -> None:
    obj = ellipsoid()
    result = ascend_fingertips(
        obj, 4, 3, seed=0, norm=norm, contact=contact, torsion=0.002, rounds=5
    )
    before = np.array([r.value for r in result.seed_quality])
    after = np.array([r.value for r in result.quality])
    assert np.all(after >= before - 1e-12) and all(r.norm == norm for r in result.quality)
    assert all(len(g.points) == 4 for g in result.grasps)


def test_the_pool_keeps_the_best_seeds() -> None:
    obj = ellipsoid()
    plain = ascend_fingertips(obj, 3, 30, seed=3, rounds=1)
    picked = ascend_fingertips(obj, 3, 3, seed=3, rounds=1, pool=30)
    best = sorted((r.value for r in plain.seed_quality), reverse=True)[:3]
    np.testing.assert_allclose(sorted((r.value for r in picked.seed_quality), reverse=True), best)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"fingers": 6}, "fingers"),
        ({"fingers": 1}, "fingers"),
        ({"count": 0}, "count"),
        ({"pool": 1, "count": 2}, "pool"),
        ({"objective": "energy"}, "objective"),
        ({"contact": "sticky"}, "contact"),
        ({"torsion": -1.0}, "torsion"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_arguments_are_refused_by_name(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(InvalidGraspError, match=match):
        ascend_fingertips(ellipsoid(), **kwargs)


def test_a_failed_evaluation_of_a_miss_does_not_stop_the_ascent(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """As when OSQP alone cannot solve a miss's distance program (the extras not installed):
    such a grasp's derivative is recorded as failed, and the ascent steps around it."""
    import graspopt.mesh._fingertips as fingertips
    from graspopt.errors import SolverError
    from graspopt.methods._pipeline import failed_result

    real = fingertips.quality_many

    def flaky(grasps: Any, norm: str, **options: Any) -> Any:
        if not options.get("gradient"):
            return real(grasps, norm, **options)
        if options.get("errors") != "record":
            raise SolverError("osqp could not solve the distance-to-force-closure program")
        batch = real(grasps, norm, **options)
        for i, r in enumerate(batch):
            if not r.force_closure:
                batch[i] = failed_result(norm, "exact", "osqp could not solve it")
        return batch

    monkeypatch.setattr(fingertips, "quality_many", flaky)
    obj = ellipsoid()
    result = ascend_fingertips(obj, 3, 6, seed=1, rounds=6)
    before = np.array([r.value for r in result.seed_quality])
    after = np.array([r.value for r in result.quality])
    assert np.all(after >= before - 1e-12) and all(r.certified for r in result.quality)
