"""The exact method against the hull reference, closed forms and properties (issue 4)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspopt
from closed_forms import (
    antipodal_grasp,
    antipodal_q1,
    antipodal_qinf,
    disc_three_grasp,
    disc_three_q1,
)
from conftest import random_rotation
from graspopt import Grasp, Polyhedral, Weighted, quality, quality_many
from graspopt.core._forcesets import as_force_set
from graspopt.core._tolerances import FORCE_CLOSURE_RTOL
from graspopt.examples import random_grasp, sphere_tetrahedron
from graspopt.methods import exact
from graspopt.methods.exact._step import KERNELS
from suites import accuracy_suite
from tolerances import (
    CLOSED_FORM,
    CONE_BRACKET,
    EXACT_VS_HULL,
    INVARIANCE,
    ORDERING,
    solver_tolerance,
)

SUITE_SIZE = 1000
BORDERLINE = 10.0


def same_closure(got: graspopt.QualityResult, ref: graspopt.QualityResult, grasp: Grasp) -> bool:
    """Force closure agrees, or Q is so close to the threshold that rounding decides (a grasp with
    mu ~ 1e-7 has Q ~ 1e-10: qhull, merging nearly coplanar facets, may report the origin on the
    boundary where the certified polytope still finds it inside)."""
    if got.force_closure == ref.force_closure:
        return True
    scale = float(np.max(np.linalg.norm(graspopt.core.primitive_wrenches(grasp), axis=2)))
    return max(got.value, ref.value) < BORDERLINE * FORCE_CLOSURE_RTOL * scale


def assert_brackets(result: graspopt.QualityResult, reference: float, what: str) -> None:
    slack = EXACT_VS_HULL.rtol * max(1.0, reference) + EXACT_VS_HULL.atol
    assert result.lower <= reference + slack, (what, result.lower, reference)
    assert result.upper >= reference - slack, (what, result.upper, reference)


def test_exact_matches_the_hull_on_a_seeded_suite_of_1000_grasps() -> None:
    worst, closure_cases = 0.0, 0
    for label, grasp, norm in accuracy_suite(seed=2026, count=SUITE_SIZE):
        ref = quality(grasp, norm, method="hull")
        got = quality(grasp, norm)
        got.check()
        assert same_closure(got, ref, grasp), label
        assert_brackets(got, ref.value, label)
        EXACT_VS_HULL.assert_close(got.value, ref.value, label)
        worst = max(
            worst, abs(got.value - ref.value) / max(ref.value, 1e-300) if ref.value else 0.0
        )
        closure_cases += ref.force_closure
    assert 200 < closure_cases < SUITE_SIZE  # the suite has both kinds
    print(f"worst relative error over {SUITE_SIZE} grasps: {worst:.2e}")


def test_the_polytope_loop_also_matches_the_hull_on_planar_l1(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from graspopt.methods.exact import _loop

    monkeypatch.setattr(_loop, "SMALL_PLANAR_POINTS", 0)  # small planar L1 sets go to the hull
    planar = [
        (label, g, norm) for label, g, norm in accuracy_suite(seed=7, count=400) if g.dim == 2
    ]
    for label, grasp, norm in planar:
        got = exact.exact_quality(grasp, as_force_set(norm))  # (the Python loop)
        ref = quality(grasp, norm, method="hull")
        assert "via" not in got.details and same_closure(got, ref, grasp), label
        EXACT_VS_HULL.assert_close(got.value, ref.value, label)


@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_each_polytope_kernel_matches_the_hull(
    kernel: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    for label, grasp, norm in accuracy_suite(seed=5, count=150):
        got = exact.exact_quality(grasp, as_force_set(norm), kernel=kernel)  # (the Python loop)
        ref = quality(grasp, norm, method="hull")
        assert same_closure(got, ref, grasp), label
        EXACT_VS_HULL.assert_close(got.value, ref.value, label)


@pytest.mark.parametrize(("mu", "radius", "lam"), [(0.3, 1.0, 1.0), (1.2, 0.5, 2.0)])
def test_exact_matches_closed_forms(mu: float, radius: float, lam: float) -> None:
    s = np.sqrt(lam) * radius
    g = antipodal_grasp(mu, radius, lam)
    CLOSED_FORM.assert_close(quality(g, "l1").value, antipodal_q1(mu, s))
    CLOSED_FORM.assert_close(quality(g, "linf").value, antipodal_qinf(mu, s))
    CLOSED_FORM.assert_close(
        quality(disc_three_grasp(mu, radius, lam), "l1").value, disc_three_q1(mu, s)
    )


contacts = st.integers(2, 5)
frictions = st.floats(0.0, 1.5)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    n=contacts,
    dim=st.sampled_from([2, 3]),
    mu=frictions,
    norm=st.sampled_from(["l1", "linf"]),
)
def test_bracket_contains_the_hull_value(seed: int, n: int, dim: int, mu: float, norm: str) -> None:
    g = random_grasp(
        np.random.default_rng(seed),
        n if dim == 2 or norm == "l1" else min(n, 3),
        dim=dim,
        edges=4,
        mu=mu,
    )
    ref = quality(g, norm, method="hull")
    got = quality(g, norm)
    assert same_closure(got, ref, g)
    assert_brackets(got, ref.value, f"seed {seed}")


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1), n=st.integers(2, 8), dim=st.sampled_from([2, 3]), mu=frictions
)
def test_qinf_is_at_least_q1(seed: int, n: int, dim: int, mu: float) -> None:
    g = random_grasp(np.random.default_rng(seed), n, dim=dim, edges=6, mu=mu)
    q1, qinf = quality(g, "l1"), quality(g, "linf")
    assert qinf.upper >= q1.lower * (1 - ORDERING)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 8),
    dim=st.sampled_from([2, 3]),
    norm=st.sampled_from(["l1", "linf"]),
)
def test_invariant_under_rigid_motion_of_grasp_and_centre(
    seed: int, n: int, dim: int, norm: str
) -> None:
    rng = np.random.default_rng(seed)
    g = random_grasp(rng, n, dim=dim, edges=6, center=rng.normal(size=dim))
    moved = g.transformed(random_rotation(rng, dim), 3 * rng.normal(size=dim))
    INVARIANCE.assert_close(quality(moved, norm).value, quality(g, norm).value)


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_exact_cone_between_inscribed_and_circumscribed_pyramids(norm: str) -> None:
    rng = np.random.default_rng(21)
    for _ in range(4):
        cone = random_grasp(rng, 4, edges=8, cone="exact")
        got = quality(cone, norm, tol=1e-7)
        assert got.status == "optimal" and got.gap <= 1e-7 * got.upper + 1e-15
        inner = quality(cone.replace(cone="pyramid"), norm)
        outer = quality(cone.replace(cone="pyramid", mu=cone.mu / np.cos(np.pi / cone.edges)), norm)
        assert inner.value <= got.upper * (1 + 1e-9)
        assert got.lower <= outer.value * (1 + 1e-9)


def test_finer_pyramids_converge_to_the_exact_cone() -> None:
    g = sphere_tetrahedron(mu=0.5).replace(cone="exact")
    exact = quality(g, "l1", tol=1e-8).value
    gaps = [exact - quality(g.replace(cone="pyramid", edges=m), "l1").value for m in (4, 8, 16, 32)]
    assert all(gap >= -1e-9 for gap in gaps)
    assert gaps[-1] < gaps[0] / 10


def test_soft_fingers() -> None:
    hard = sphere_tetrahedron(mu=0.4)
    soft0 = hard.replace(contact="soft", torsion=0.0)
    assert np.isclose(quality(soft0, "l1").value, quality(hard, "l1").value, rtol=1e-9)
    soft = hard.replace(contact="soft", torsion=0.2, edges=6)
    ref = quality(soft, "l1", method="hull")  # the soft pyramid is polyhedral
    EXACT_VS_HULL.assert_close(quality(soft, "l1").value, ref.value)
    assert ref.value > quality(hard.replace(edges=6), "l1").value  # torsion can only help
    cone = quality(soft.replace(cone="exact"), "linf")
    assert cone.status == "optimal" and cone.value >= quality(soft, "linf").value * (1 - 1e-9)


def test_custom_force_sets_agree_with_their_closed_form_twins() -> None:
    g = random_grasp(np.random.default_rng(22), 3, dim=2, mu=(0.4, 0.9))
    limits = [1.0, 0.5, 2.0]
    weighted = quality(g, Weighted(limits))
    EXACT_VS_HULL.assert_close(weighted.value, quality(g, Weighted(limits), method="hull").value)
    EXACT_VS_HULL.assert_close(quality(g, Polyhedral(np.eye(3), limits)).value, weighted.value)
    EXACT_VS_HULL.assert_close(
        quality(g, Polyhedral(np.ones((1, 3)), [1.0])).value, quality(g, "l1").value
    )
    # a coupled bound lies between L1 (sum <= 1) and Linf (each <= 1)
    coupled = quality(
        g, Polyhedral([[1, 1, 1], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [1.5, 1, 1, 1])
    ).value
    assert quality(g, "l1").value <= coupled * (1 + 1e-9) <= quality(g, "linf").value * (1 + 1e-9)


@pytest.mark.parametrize("solver", ["clarabel", "highs"])
def test_exact_with_a_support_program_matches_the_closed_form(solver: str) -> None:
    g = sphere_tetrahedron(edges=6)
    for norm in ("l1", "linf"):
        via_program = quality(g, norm, solver=solver)
        assert via_program.solver == solver
        solver_tolerance(solver).assert_close(via_program.value, quality(g, norm).value)


def test_not_force_closure_returns_a_separating_certificate() -> None:
    g = Grasp([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[-1, 0, 0], [0, -1, 0], [0, 0, -1]], mu=0.3)
    r = quality(g, "l1")
    assert not r.force_closure and r.value == 0.0 and r.status == "not_force_closure"
    u = r.worst_direction
    assert u is not None and np.isclose(np.linalg.norm(u), 1.0)
    assert np.all(graspopt.core.primitive_wrenches(g).reshape(-1, 6) @ u <= 1e-9)
    assert r.iterations < 50


@pytest.mark.parametrize("force_set", [graspopt.LInf(), Weighted([0.5, 2.0, 0.0, 1.0])])
def test_one_contact_subset_pushes_with_one_contact_inside_w(force_set: object) -> None:
    """W1 = conv(0, b_i w_ij): its support point along u is the best single scaled generator (0
    when none is positive), it lies in W (u.w1 <= h_W(u)), and its span is W's."""
    g = random_grasp(np.random.default_rng(8), 4, edges=6)
    oracle = graspopt.core._support_function.SupportOracle.of(g, force_set)
    subset = oracle.one_contact_subset()
    assert subset is not None and isinstance(subset.force_set, graspopt.L1)
    U = np.random.default_rng(9).normal(size=(200, 6))
    points = subset.support_points(U)
    limits = np.asarray(force_set.contact_limits(4))
    scaled = graspopt.core.primitive_wrenches(g) * limits[:, None, None]  # (n, m, p)
    best = np.maximum((scaled.reshape(-1, 6) @ U.T).max(axis=0), 0.0)
    assert np.allclose(np.einsum("kp,kp->k", U, points), best, rtol=1e-12, atol=1e-12)
    assert np.all(np.einsum("kp,kp->k", U, points) <= oracle.support(U) * (1 + 1e-12) + 1e-12)
    assert np.linalg.matrix_rank(subset.span()) == np.linalg.matrix_rank(oracle.span())


def test_one_contact_subset_of_l1_is_w_and_other_sets_have_none() -> None:
    g = random_grasp(np.random.default_rng(8), 4, edges=6)
    l1 = graspopt.core._support_function.SupportOracle.of(g, "l1")
    assert l1.one_contact_subset() is l1
    coupled = Polyhedral(np.ones((1, 4)), [1.0])
    assert graspopt.core._support_function.SupportOracle.of(g, coupled).one_contact_subset() is None
    cones = graspopt.core._support_function.SupportOracle.of(g.replace(cone="exact"), "linf")
    assert cones.one_contact_subset() is None


def test_linf_decides_a_miss_in_few_more_steps_than_l1() -> None:
    """Not force closure: the L-infinity loops start from the simplex of the one-contact subset,
    which for L-infinity is L1's W, and decide a miss in about 1.5 times L1's steps (5.9 and 6.2
    against 3.8 on these grasps; from W's own extreme points along the axes, 11.4), with the same
    verdict."""
    rng = np.random.default_rng(5)
    steps: dict[str, list[int]] = {"l1": [], "compiled": [], "numpy": []}
    for _ in range(60):
        g = random_grasp(rng, 4, 3, 0.4, 8, tilt=0.6)
        l1 = quality(g, "l1")
        if l1.status != "not_force_closure":
            continue
        steps["l1"].append(l1.iterations)
        for kernel in ("compiled", "numpy"):
            linf = quality(g, "linf", kernel=kernel)
            assert linf.status == "not_force_closure" and linf.force_closure is False
            steps[kernel].append(linf.iterations)
    assert len(steps["l1"]) >= 30
    for kernel in ("compiled", "numpy"):
        assert np.mean(steps[kernel]) <= 2.0 * np.mean(steps["l1"])


def test_not_force_closure_with_curved_cones_ends_at_once() -> None:
    """Exact cones, not force closure: 0 is on W's curved boundary, where support values only creep
    towards 0 (this grasp, from a stress run, took minutes and thousands of iterations before the
    force-closure program was asked); the program's dual separates exactly."""
    g = Grasp(
        [
            [-0.0939455861074051, -0.9850716757372525, -0.14424985445794225],
            [-0.9786087603241499, 0.013344746526694453, -0.20529688735333682],
            [0.8476599617855126, 0.5293876952941404, -0.03494649133949698],
        ],
        [
            [0.3938406566616461, 0.8893521987447546, -0.23225460974584336],
            [0.05146529655703329, 0.7627762428304042, 0.6446112988645398],
            [-0.9567352785284423, -0.15279956480741747, 0.24760835974128095],
        ],
        mu=[0.7269792042276528, 0.8959383651465218, 0.7914517544522752],
        cone="exact",
    )
    assert not graspopt.force_closure(g)
    for norm in ("l1", "linf"):
        r = quality(g, norm)
        assert r.status == "not_force_closure" and not r.force_closure and r.value == 0.0
        assert r.iterations <= exact.CLOSURE_CHECK_AFTER
        u = r.worst_direction
        assert u is not None and np.isclose(np.linalg.norm(u), 1.0)
        h = graspopt.core.support(g, u, norm)[0]
        assert r.scaled_upper <= r.details["tau"]
        assert r.upper == pytest.approx(max(h, 0.0), abs=1e-12)


def test_degenerate_grasps_give_zero_without_errors() -> None:
    coplanar = Grasp(
        [[1, 0, 0], [-1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [1, 0, 0], [0, -1, 0]], mu=0.0
    )
    r = quality(coplanar, "linf")
    assert r.value == 0.0 and r.status == "degenerate"
    assert np.allclose(graspopt.core.grasp_matrix(coplanar).T @ r.worst_direction, 0.0, atol=1e-9)
    single = Grasp([[0, 0, 1]], [[0, 0, -1]], mu=0.8, cone="exact")
    assert quality(single).value == 0.0
    planar_frictionless = Grasp([[1, 0], [-1, 0], [0, 1]], [[-1, 0], [1, 0], [0, -1]], mu=0.0)
    assert not quality(planar_frictionless, "linf").force_closure


def test_iteration_cap_keeps_a_valid_bracket() -> None:
    g = random_grasp(np.random.default_rng(23), 4, edges=8)
    ref = quality(g, "linf", method="exact").value
    capped = quality(g, "linf", max_iterations=3)
    assert capped.status == "max_iterations" and capped.iterations == 3
    assert capped.lower <= ref * (1 + 1e-9) and capped.upper >= ref * (1 - 1e-9)


def test_unknown_options_are_rejected() -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="takes no option directions"):
        quality(sphere_tetrahedron(), "l1", method="exact", directions=10)


def test_quality_many_matches_one_by_one() -> None:
    rng = np.random.default_rng(24)
    grasps = [random_grasp(rng, 4, edges=6) for _ in range(10)]
    batch = quality_many(grasps, "linf")
    assert [r.value for r in batch] == [quality(g, "linf").value for g in grasps]
    assert batch.throughput > 0 and batch.seconds > 0
    pooled = quality_many(grasps, "linf", processes=2)
    assert [r.value for r in pooled] == [r.value for r in batch]


@pytest.mark.parametrize("scale", [1e300, 1e200, 1e-200, 1e-310])
def test_weighted_limits_far_from_one_scale_q_in_every_method(scale: float) -> None:
    """W, and so Q, scales with the limits: limits of 1e300 or 1e-310 give the Q of limits of 1
    times that, from both loops, the hull, a batch and exact cones, without a warning (the sets
    are solved at the scale of 1: their squares overflowed or underflowed, giving "degenerate",
    inf or a raw scipy error)."""
    g = random_grasp(np.random.default_rng(2), 4, edges=6, mu=0.6)
    unit, far = Weighted([1.0, 2.0, 0.5, 1.0]), Weighted(np.array([1.0, 2.0, 0.5, 1.0]) * scale)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        runs = {
            "compiled": lambda fs: quality(g, fs),
            "numpy": lambda fs: quality(g, fs, kernel="numpy"),
            "hull": lambda fs: quality(g, fs, method="hull"),
            "batch": lambda fs: quality_many([g, g], fs)[1],
            "cone": lambda fs: quality(g.replace(cone="exact"), fs),
        }
        for name, run in runs.items():
            reference, result = run(unit), run(far)
            assert result.status == reference.status == "optimal", name
            rtol = 2 * CONE_BRACKET if name == "cone" else EXACT_VS_HULL.rtol
            assert result.value == pytest.approx(reference.value * scale, rel=rtol), name
            assert result.lower <= result.value <= result.upper, name
