"""The convex-hull reference against closed forms, invariances and orderings."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import graspopt
from closed_forms import (
    antipodal_grasp,
    antipodal_q1,
    antipodal_qinf,
    disc_three_grasp,
    disc_three_q1,
)
from conftest import random_rotation
from graspopt import Grasp, InvalidGraspError, ProblemTooLargeError, quality
from graspopt.examples import random_grasp
from tolerances import CLOSED_FORM, EXACT_VS_HULL, INVARIANCE, ORDERING

CASES = [(0.2, 1.0, 1.0), (0.5, 1.0, 1.0), (1.3, 2.0, 0.5), (0.7, 0.3, 4.0)]


@pytest.mark.parametrize(("mu", "radius", "lam"), CASES)
def test_antipodal_pair_matches_closed_forms(mu: float, radius: float, lam: float) -> None:
    g = antipodal_grasp(mu, radius, lam)
    s = np.sqrt(lam) * radius
    CLOSED_FORM.assert_close(quality(g, "l1", method="hull").value, antipodal_q1(mu, s), "Q1")
    CLOSED_FORM.assert_close(quality(g, "linf", method="hull").value, antipodal_qinf(mu, s), "Qinf")


@pytest.mark.parametrize(("mu", "radius", "lam"), CASES)
def test_three_contacts_on_a_disc_match_the_closed_form(
    mu: float, radius: float, lam: float
) -> None:
    g = disc_three_grasp(mu, radius, lam)
    s = np.sqrt(lam) * radius
    CLOSED_FORM.assert_close(quality(g, "l1", method="hull").value, disc_three_q1(mu, s))


def test_hull_result_is_a_consistent_certificate() -> None:
    g = disc_three_grasp(0.4, 1.0, 1.0)
    r = quality(g, "l1", method="hull")
    r.check()
    assert r.lower == r.value == r.upper and r.force_closure and r.method == "hull"
    u = r.worst_direction
    assert u is not None and np.isclose(np.linalg.norm(u), 1.0)
    # the facet normal supports the wrench set at distance Q: max u.w over all generators is Q
    w = graspopt.core.primitive_wrenches(g).reshape(-1, 3)
    assert np.isclose(max(0.0, float(np.max(w @ u))), r.value)


@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_motion_and_rescaling_leave_q_unchanged(
    rng: np.random.Generator, norm: str, dim: int
) -> None:
    for _ in range(3):
        g = random_grasp(rng, 3, dim=dim, edges=4, center=rng.normal(size=dim))
        q = quality(g, norm, method="hull").value
        moved = g.transformed(random_rotation(rng, dim), rng.normal(size=dim))
        INVARIANCE.assert_close(quality(moved, norm, method="hull").value, q, "rigid motion")
        scale = 3.7
        scaled = g.replace(points=g.points * scale, center=g.center * scale, lam=g.lam / scale**2)
        INVARIANCE.assert_close(quality(scaled, norm, method="hull").value, q, "rescaling")


@pytest.mark.parametrize("dim", [2, 3])
def test_qinf_at_least_q1_and_monotone_in_mu(rng: np.random.Generator, dim: int) -> None:
    for _ in range(4):
        g = random_grasp(rng, 3, dim=dim, edges=4)
        q1 = quality(g, "l1", method="hull").value
        qinf = quality(g, "linf", method="hull").value
        assert qinf >= q1 - ORDERING * max(1.0, qinf)
        values = [
            quality(g.replace(mu=mu), "l1", method="hull").value for mu in (0.1, 0.3, 0.6, 1.2)
        ]
        assert all(b >= a - ORDERING for a, b in itertools.pairwise(values)), values


@pytest.mark.parametrize(("dim", "p"), [(2, 3), (3, 6)])
def test_frictionless_grasps_need_p_plus_one_contacts(
    rng: np.random.Generator, dim: int, p: int
) -> None:
    for _ in range(10):
        g = random_grasp(rng, p, dim=dim, contact="frictionless", mu=0.0)
        r = quality(g, "l1", method="hull")
        assert r.value == 0.0 and not r.force_closure
    # p + 1 contacts can be force closure: a planar box with one contact per side, offset
    box = Grasp(
        [[1, 0.3], [-1, -0.3], [0.3, 1], [-0.3, -1]],
        [[-1, 0], [1, 0], [0, -1], [0, 1]],
        contact="frictionless",
    )
    assert quality(box, "l1", method="hull").force_closure


def test_degenerate_grasps_give_zero_without_a_qhull_error() -> None:
    # coplanar spatial contacts with normals in their plane: the wrench set is lower-dimensional
    pts = [[1, 0, 0], [-1, 0, 0], [0, 1, 0]]
    g = Grasp(pts, [[-1, 0, 0], [1, 0, 0], [0, -1, 0]], mu=0.0)
    for norm in ("l1", "linf"):
        r = quality(g, norm, method="hull")
        assert r.value == 0.0 and not r.force_closure and "dimensions" in r.details["reason"]
        u = r.worst_direction
        assert u is not None
        assert np.allclose(graspopt.core.grasp_matrix(g).T @ u, 0.0, atol=1e-9)
    one = Grasp([[0, 0, 1]], [[0, 0, -1]], mu=0.5)
    assert not quality(one, "l1", method="hull").force_closure


def test_not_force_closure_gives_a_separating_direction() -> None:
    g = Grasp([[1, 0], [0, 1]], [[-1, 0], [0, -1]], mu=0.2)  # both push towards -x, -y
    r = quality(g, "linf", method="hull")
    assert not r.force_closure and r.value == 0.0
    w = graspopt.core.primitive_wrenches(g).reshape(-1, 3)
    assert r.worst_direction is not None and np.all(w @ r.worst_direction <= 1e-12)


def test_minkowski_hull_refuses_past_its_limit(rng: np.random.Generator) -> None:
    g = random_grasp(rng, 8, edges=8)
    with pytest.raises(ProblemTooLargeError, match="method='exact'"):
        quality(g, "linf", method="hull", limit=500)


def test_hull_refuses_exact_cones_and_unknown_options(rng: np.random.Generator) -> None:
    g = random_grasp(rng, 4, cone="exact")
    with pytest.raises(InvalidGraspError, match="polyhedral friction cones"):
        quality(g, method="hull")
    planar = random_grasp(rng, 3, dim=2, cone="exact")
    assert (
        quality(planar, method="hull").value
        == quality(planar.replace(cone="pyramid"), method="hull").value
    )
    with pytest.raises(InvalidGraspError, match="'l1', 'linf'"):
        quality(planar, "l2", method="hull")
    with pytest.raises(InvalidGraspError, match="method='magic' is not a valid option"):
        quality(planar, method="magic")


def test_weighted_limits_scale_each_contact(rng: np.random.Generator) -> None:
    g = random_grasp(rng, 3, dim=2)
    linf = quality(g, "linf", method="hull").value
    assert np.isclose(quality(g, graspopt.Weighted([2, 2, 2]), method="hull").value, 2 * linf)
    with pytest.raises(InvalidGraspError, match="3 contacts"):
        quality(g, graspopt.Weighted([1, 1]), method="hull")


def test_coincident_points_are_merged_without_a_pair_per_two_of_them() -> None:
    import tracemalloc

    from graspopt.methods._hull import merge_near_duplicates

    rng = np.random.default_rng(4)
    spread = rng.random((40, 3))
    points = np.vstack([np.tile(spread[:1], (6000, 1)), spread, spread[5:9] * (1 + 1e-15)])
    tracemalloc.start()
    kept = merge_near_duplicates(points)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    np.testing.assert_array_equal(kept, spread)  # (first occurrences, in their order)
    assert peak < 50 * points.nbytes  # (the pair search of 6,000 coincident rows took 630 MB)


@pytest.mark.parametrize("dim", [3, 6])
def test_a_joggled_hull_is_refitted_to_the_points_it_was_given(dim: int) -> None:
    # a cube [-1, 1]^dim with many points on its faces: the nearest facet is at distance 1
    rng = np.random.default_rng(dim)
    corners = np.array(list(itertools.product([-1.0, 1.0], repeat=dim)))
    faces = rng.uniform(-1, 1, size=(40 * dim, dim))
    axis = rng.integers(dim, size=len(faces))
    faces[np.arange(len(faces)), axis] = rng.choice([-1.0, 1.0], size=len(faces))
    points = np.vstack([corners, faces])
    from scipy.spatial import ConvexHull

    from graspopt.methods._hull import refitted_facets

    joggled = ConvexHull(points, qhull_options="QJ1e-6")  # a joggle far above rounding
    moved = float((-joggled.equations[:, -1]).min())
    assert abs(moved - 1.0) > 1e-9  # (the joggle is visible: the test can fail)
    refitted = refitted_facets(points, joggled.simplices, joggled.equations)
    np.testing.assert_allclose(np.linalg.norm(refitted[:, :-1], axis=1), 1.0, rtol=1e-12)
    CLOSED_FORM.assert_close(float((-refitted[:, -1]).min()), 1.0, "refitted inradius")
    support = (refitted[:, :-1] @ points.T).max(axis=1)  # each is a support plane of the points
    np.testing.assert_allclose(support, -refitted[:, -1], rtol=0, atol=1e-12)


def test_a_thin_set_with_an_inradius_above_the_tolerance_is_not_called_flat() -> None:
    # (found by make fuzz) two antipodal planar contacts with mu = 1e-8, the centre far off: the
    # torque direction is 1e-10 thin in scaled units, and the singular-value ratio called the set
    # rank 2 (degenerate, not force closure) while the exact method certified force closure
    g = Grasp([[0.03125, 0.0], [0.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 1e-8, center=[0.75, 0.75])
    exact, hull = quality(g, "l1"), quality(g, "l1", method="hull")
    assert exact.force_closure and exact.scaled_lower > exact.details["tau"]
    assert hull.status == "optimal" and hull.force_closure
    scale = float(np.max(np.linalg.norm(graspopt.core.primitive_wrenches(g), axis=2)))
    EXACT_VS_HULL.assert_close(hull.value / scale, exact.value / scale, "hull / exact")
