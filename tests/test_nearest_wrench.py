"""The distance to force closure (graspopt.programs._nearest_wrench) and the signed quality, against
an independent facet computation (graspopt.research.hull_reference) and across solvers."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt
from graspopt import Grasp, InvalidGraspError, SolverError
from graspopt.core._wrench import primitive_wrenches
from graspopt.examples import random_grasp
from graspopt.methods._hull import minkowski_points
from graspopt.programs._nearest_wrench import closure_distance
from graspopt.research import study
from graspopt.research.hull_reference import hull_distance
from tolerances import CLOSURE_DISTANCE, DISTANCE_BRACKET

SOLVERS = [s for s in graspopt.available_solvers() if s in ("osqp", "clarabel")]


def zero_less_points(g: Grasp, norm: object) -> np.ndarray:
    """The points whose hull is S: the primitive wrenches (L1), the Minkowski sum of each contact's
    (scaled) generator wrenches (L∞, Weighted)."""
    W = primitive_wrenches(g)
    if norm == "l1":
        return W.reshape(-1, W.shape[2])
    limits = np.ones(g.n_contacts) if norm == "linf" else np.asarray(norm.limits)  # type: ignore[attr-defined]
    return minkowski_points([b * w for b, w in zip(limits, W, strict=True)])


def small_grasps(seed: int, count: int = 8) -> list[tuple[Grasp, object]]:
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(count):
        n = int(rng.integers(2, 4))
        g = random_grasp(rng, n, dim=3 if k % 2 else 2, edges=4, mu=(0.0, 0.6))
        for norm in ("l1", "linf", graspopt.Weighted(rng.uniform(0.3, 2.0, size=n))):
            cases.append((g, norm))
    return cases


def check_certificate(g: Grasp, norm: object, r: graspopt.programs.ClosureDistance) -> None:
    """The bracket holds by construction; check it with the primitive wrenches themselves."""
    assert 0.0 <= r.lower <= r.distance
    scale = float(np.max(np.linalg.norm(primitive_wrenches(g), axis=2)))
    if r.status == "optimal":
        assert r.gap <= DISTANCE_BRACKET * scale
    if r.separating_normal is not None:
        # every point of S is at least `lower` along u
        points = zero_less_points(g, norm)
        assert np.min(points @ r.separating_normal) >= r.lower - 1e-12 * scale
    np.testing.assert_allclose(
        primitive_wrenches(g).reshape(-1, g.wrench_dim).T @ r.weights.ravel(),  # type: ignore[union-attr]
        r.nearest_wrench,
        atol=1e-12,
    )
    assert np.all(r.weights >= 0)  # type: ignore[operator]


@pytest.mark.parametrize("solver", SOLVERS)
def test_distance_agrees_with_the_facet_computation(solver: str) -> None:
    positive = 0
    for g, norm in small_grasps(5):
        ref = hull_distance(zero_less_points(g, norm))
        r = closure_distance(g, norm, solver)  # type: ignore[arg-type]
        CLOSURE_DISTANCE.assert_close(r.distance, ref, f"{norm} distance on {solver}")
        check_certificate(g, norm, r)
        positive += ref > 1e-6
    assert positive >= 10  # the cases are not all force closure


@pytest.mark.parametrize("solver", SOLVERS)
def test_distance_on_the_spatial_suite(solver: str) -> None:
    """4 contacts x 8 edges, L1: the grasps of spatial-4x8 that miss force closure."""
    missing = 0
    for _, g in study.suite("spatial-4x8", count=4):
        closure = graspopt.quality(g, "l1").force_closure
        r = closure_distance(g, "l1", solver)
        if closure:  # the origin is inside the hull of the primitive wrenches
            assert r.distance <= 1e-9 and r.separating_normal is None
            continue
        missing += 1
        ref = hull_distance(zero_less_points(g, "l1"))
        CLOSURE_DISTANCE.assert_close(r.distance, ref, f"spatial-4x8 distance on {solver}")
        check_certificate(g, "l1", r)
        assert r.status == "optimal"  # the bracket closed
    assert missing >= 3


def test_osqp_and_clarabel_agree() -> None:
    if len(SOLVERS) < 2:
        pytest.skip("needs OSQP and Clarabel")
    for g, norm in small_grasps(6, count=6):
        a, b = (closure_distance(g, norm, s) for s in SOLVERS)  # type: ignore[arg-type]
        CLOSURE_DISTANCE.assert_close(a.distance, b.distance, f"{norm}: OSQP vs Clarabel")
        # the nearest point is unique: a point of S at norm r lies within sqrt(r^2 - D^2) of it,
        # here with D >= lower, and 1e-9 more for the solvers' feasibility
        lower = max(a.lower, b.lower)
        radius = sum(np.sqrt(2 * r.distance * (r.distance - lower + 1e-9)) for r in (a, b))
        assert np.linalg.norm(a.nearest_wrench - b.nearest_wrench) <= radius


def test_frictionless_pushes_from_one_side_miss_by_their_push() -> None:
    g = Grasp([[1, 0], [1, 0.5]], [[-1, 0], [-1, 0]], mu=0.0, contact="frictionless")
    for norm, expected in (("l1", 1.0), ("linf", np.hypot(2.0, 0.5))):
        r = closure_distance(g, norm)
        CLOSURE_DISTANCE.assert_close(r.distance, expected, norm)
        assert r.status == "optimal" and np.isclose(r.lower, r.distance, rtol=1e-12)


def test_exact_cones_lie_between_their_pyramids() -> None:
    """Inscribed pyramid ⊂ cone ⊂ circumscribed pyramid, so their S nest and the distances order."""
    rng = np.random.default_rng(8)
    for _ in range(4):
        g = random_grasp(rng, 3, edges=8, mu=(0.1, 0.4))
        outer = g.replace(mu=g.mu / np.cos(np.pi / g.edges))
        for norm in ("l1", "linf"):
            d_in = closure_distance(g, norm).distance
            d_cone = closure_distance(g.replace(cone="exact"), norm).distance
            d_out = closure_distance(outer, norm).distance
            assert d_out - 1e-9 <= d_cone <= d_in + 1e-9, (d_out, d_cone, d_in)


def test_bad_inputs_are_typed_errors() -> None:
    g = random_grasp(np.random.default_rng(9), 3)
    with pytest.raises(InvalidGraspError, match="L1, L∞ and Weighted"):
        closure_distance(g, graspopt.Polyhedral([[1, 1, 1]], [1.0]))
    with pytest.raises(InvalidGraspError, match="limits"):
        closure_distance(g, graspopt.Weighted([1.0, 2.0]))
    with pytest.raises(SolverError, match="second-order cones"):
        closure_distance(g.replace(cone="exact"), "l1", "osqp")


# -- the signed quality -------------------------------------------------------------------------


def test_signed_quality_is_q_or_minus_the_distance() -> None:
    seen = {True: 0, False: 0}
    for _, g in study.suite("spatial-4x8", count=3):
        for norm in ("l1", "linf"):
            plain = graspopt.quality(g, norm)
            r = graspopt.quality(g, norm, signed=True)
            assert r.lower <= r.value <= r.upper  # (check() wants Q = 0 when not force closure)
            seen[plain.force_closure] += 1
            if plain.force_closure:
                assert (r.value, r.lower, r.upper, r.status) == (
                    plain.value,
                    plain.lower,
                    plain.upper,
                    plain.status,
                )  # unchanged
                continue
            ref = hull_distance(zero_less_points(g, norm)) if norm == "l1" else None
            d = closure_distance(g, norm)
            assert r.value == -d.distance and r.upper == -d.lower and r.force_closure is False
            if ref is not None:
                CLOSURE_DISTANCE.assert_close(-r.value, ref, "signed quality against the facets")
            assert r.details["closure_distance"].distance == d.distance
            if r.worst_direction is not None and d.separating_normal is not None:
                # no achievable wrench has a positive component along the worst direction
                assert np.max(primitive_wrenches(g).reshape(-1, 6) @ r.worst_direction) < 0
    assert seen[True] and seen[False]


def test_quality_signed_keyword_on_every_method() -> None:
    g = Grasp([[1, 0], [0.8, 0.6]], [[-1, 0], [-0.8, -0.6]], mu=0.2)  # two fingers on one side
    ref = hull_distance(zero_less_points(g, "l1"))
    for method in ("exact", "hull", "sampled"):
        r = graspopt.quality(g, "l1", method=method, signed=True)
        CLOSURE_DISTANCE.assert_close(-r.value, ref, f"signed {method}")
        r.check()  # a signed result's bracket [-D, -lower(D)] holds its value
        assert graspopt.quality(g, "l1", method=method).value == 0.0
    fc = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    a, b = graspopt.quality(fc, signed=True), graspopt.quality(fc)
    assert (a.value, a.force_closure) == (b.value, b.force_closure) and a.value > 0


def test_a_grasp_that_touches_the_origin_has_signed_quality_plus_zero() -> None:
    g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.0)  # frictionless pair: balances, no FC
    r = graspopt.quality(g, "l1", signed=True)
    assert r.value == 0.0 and np.copysign(1.0, r.value) == 1.0 and not r.force_closure


def test_an_undecided_result_keeps_its_zero() -> None:
    from graspopt.methods._signed import signed_result

    g = Grasp([[1, 0], [0.8, 0.6]], [[-1, 0], [-0.8, -0.6]], mu=0.2)
    undecided = graspopt.QualityResult(0.0, 0.0, 0.1, False, "l1", "exact", status="max_iterations")
    assert signed_result(undecided, g, graspopt.L1()) is undecided


def test_signed_quality_needs_a_set_with_a_distance() -> None:
    g = Grasp([[1, 0], [0.8, 0.6]], [[-1, 0], [-0.8, -0.6]], mu=0.2)
    with pytest.raises(InvalidGraspError, match="L1, L∞ and Weighted"):
        graspopt.quality(g, graspopt.Polyhedral([[1, 1]], [1.0]), signed=True)


def test_distance_agrees_with_the_validation_nnls_reference() -> None:
    """A third method: the nearest point by non-negative least squares (research.conventions)."""
    from graspopt.research.conventions._point_sets import outside_distance

    for _, g in study.suite("spatial-4x8", count=2):
        d, _ = outside_distance(zero_less_points(g, "l1"))
        CLOSURE_DISTANCE.assert_close(closure_distance(g, "l1").distance, d, "against NNLS")


def test_quality_many_signed_equals_quality_signed_grasp_by_grasp() -> None:
    one_side = Grasp([[1, 0], [0.8, 0.6]], [[-1, 0], [-0.8, -0.6]], mu=0.2)
    grasps = [one_side, Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5), one_side]
    batch = graspopt.quality_many(grasps, "l1", signed=True)
    assert [r.value for r in batch] == [
        graspopt.quality(g, "l1", signed=True).value for g in grasps
    ]
    assert batch[0].value < 0 < batch[1].value
    with pytest.raises(InvalidGraspError, match="L1, L∞ and Weighted"):
        graspopt.quality_many(grasps, graspopt.Polyhedral([[1, 1]], [1.0]), signed=True)
