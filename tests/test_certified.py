"""Certified means certified: the exact method's bracket, verdicts and statuses under hostile input
(the examples of issue 11 are regression tests here), and the compiled loop against the Python one."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import graspopt
from graspopt import Grasp, InvalidGraspError, quality
from graspopt.core import L1, LInf
from graspopt.core._support_function import SupportOracle
from graspopt.methods import STATUSES, exact
from graspopt.methods._pipeline import IN_PROCESS, Evaluation
from graspopt.methods.exact import _loop
from graspopt.methods.exact._compiled import handles
from graspopt.methods.exact._step import TORN
from graspopt.programs import _closure as closure
from suites import accuracy_suite
from tolerances import CLOSED_FORM, EXACT_VS_HULL, INVARIANCE, ORDERING, ROUNDING

V = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
"""The sphere-tetrahedron contacts of the issue's examples."""


def tetrahedron(**options: object) -> Grasp:
    return Grasp(V, -V, **options)  # type: ignore[arg-type]


def assert_sound(r: graspopt.QualityResult) -> None:
    assert r.lower <= r.value <= r.upper, r
    assert r.status in STATUSES or r.method != "exact", r.status
    if r.force_closure is True:
        assert r.lower > 0 and r.scaled_lower > r.details["tau"]
    if r.force_closure is False:
        assert r.value == 0.0 and r.lower == 0.0


def test_a_near_duplicate_contact_keeps_the_bracket() -> None:
    duplicate = Grasp(np.vstack([V, V[2] + 1e-12]), np.vstack([-V, -V[2]]))
    r = quality(duplicate, "l1")
    assert_sound(r)
    assert r.status == "optimal" and r.force_closure is True
    EXACT_VS_HULL.assert_close(r.value, quality(tetrahedron(), "l1").value, "Q1 with a duplicate")
    EXACT_VS_HULL.assert_close(r.value, quality(duplicate, "l1", "hull").value, "against the hull")


def test_the_hull_reference_survives_near_duplicates() -> None:
    duplicate = Grasp(np.vstack([V, V[0] + 1e-13]), np.vstack([-V, -V[0]]))
    r = quality(duplicate, "l1", "hull")
    assert r.status == "optimal" and r.force_closure is True
    EXACT_VS_HULL.assert_close(r.value, quality(duplicate, "l1").value, "hull with a duplicate")


def test_a_tighter_tolerance_never_loses_a_bound() -> None:
    cones = tetrahedron(cone="exact")
    loose, tight = quality(cones, "l1", tol=1e-11), quality(cones, "l1", tol=1e-12)
    for r in (loose, tight):
        assert_sound(r)
        assert r.force_closure is True and r.seconds < exact.TIME_LIMIT + 1.0
    assert tight.lower >= loose.lower and tight.upper <= loose.upper


def test_a_tiny_but_certain_quality_is_force_closure_and_fast() -> None:
    r = quality(tetrahedron(mu=1e-10), "linf")
    assert_sound(r)
    assert r.status == "optimal" and r.force_closure is True and r.lower > 2e-10
    assert r.iterations < 1_000


@pytest.mark.parametrize("solver", ["cvxpy:SCS", "osqp", "cvxpy:ECOS", "cvxpy:OSQP"])
def test_an_inexact_solver_still_gives_a_certified_bracket(solver: str) -> None:
    if solver not in graspopt.available_solvers():
        pytest.skip(f"{solver} is not installed")
    r, exact = quality(tetrahedron(), "l1", solver=solver), quality(tetrahedron(), "l1")
    assert r.certified and exact.certified
    assert r.lower <= exact.value * (1 + ORDERING) and r.upper >= exact.value * (1 - ORDERING)


def test_contacts_far_out_with_the_same_weight_cannot_lower_q() -> None:
    values = [quality(Grasp(V * s, -V, lam=1.0), "l1") for s in (1e10, 1e12)]
    for r in values:
        assert_sound(r)
        assert r.status == "optimal" and r.force_closure is True
    assert values[1].value >= values[0].value * (1 - 1e-9)


@pytest.mark.parametrize("scale", [1e-12, 1e-6, 1e6, 1e12])
@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_q_is_invariant_under_scaling_with_lambda_scaled_to_match(scale: float, norm: str) -> None:
    rng = np.random.default_rng(3)
    base = Grasp(rng.normal(size=(5, 3)), rng.normal(size=(5, 3)) - 0.5, mu=0.7, lam=0.8)
    scaled = base.replace(points=base.points * scale, lam=base.lam / scale**2)
    INVARIANCE.assert_close(quality(scaled, norm).value, quality(base, norm).value, "scaled")


def test_huge_friction_and_torsion_do_not_make_a_set_degenerate() -> None:
    pair = Grasp([[1, 0], [-1, 0]], [[-1, 0.3], [1, 0.3]])
    q = [quality(pair.replace(mu=mu), "l1") for mu in (1e8, 1e10)]
    assert all(r.force_closure is True for r in q) and q[1].value >= q[0].value * (1 - 1e-9)
    soft = tetrahedron(contact="soft", cone="exact", mu=0.5, torsion=1.0)
    s = [quality(soft.replace(torsion=t), "l1") for t in (1e8, 1e10)]
    assert all(r.force_closure is True for r in s) and s[1].value >= s[0].value * (1 - 1e-6)


def test_huge_normals_are_normalised_not_zeroed() -> None:
    CLOSED_FORM.assert_close(
        quality(Grasp(V, -V * 1e155), "l1").value, quality(tetrahedron(), "l1").value, "1e155"
    )


def near_boundary_pair(gap: float, mu: float = 0.5) -> Grasp:
    """A planar antipodal pair whose normals sit ``gap`` (in tan) inside the friction cones."""
    theta = np.arctan(mu - gap)
    normals = [[-np.cos(theta), np.sin(theta)], [np.cos(theta), np.sin(theta)]]
    return Grasp([[1, 0], [-1, 0]], normals, mu=mu)


@pytest.mark.parametrize("gap", [1e-12, 1e-10, 5e-10, 1e-8, 1e-6])
def test_every_entry_point_gives_one_verdict_near_the_boundary(gap: float) -> None:
    g = near_boundary_pair(gap)
    l1, linf = quality(g, "l1"), quality(g, "linf")
    for r in (l1, linf):
        assert_sound(r)
    assert l1.force_closure == linf.force_closure == graspopt.force_closure(g)
    assert quality(g, "l1", "hull").force_closure == l1.force_closure


@pytest.mark.parametrize(
    "options",
    [
        {"tol": 1.5},
        {"tol": math.inf},
        {"tol": math.nan},
        {"tol": -1e-3},
        {"tol": "x"},
        {"max_iterations": 0},
        {"max_iterations": None},
        {"max_iterations": 2.5},
        {"max_iterations": True},
        {"time_limit": 0},
        {"time_limit": "soon"},
        {"kernel": "fortran"},
    ],
)
def test_bad_options_are_refused_by_name(options: dict[str, object]) -> None:
    name = next(iter(options))
    with pytest.raises(InvalidGraspError, match=name):
        quality(tetrahedron(), "l1", **options)


@pytest.mark.parametrize("limit", [0, -5, 2.5, None])
def test_the_hull_limit_is_validated(limit: object) -> None:
    with pytest.raises(InvalidGraspError, match="limit"):
        quality(tetrahedron(), "l1", "hull", limit=limit)


def test_the_hull_limit_applies_to_l1_too() -> None:
    with pytest.raises(graspopt.ProblemTooLargeError, match="HULL_POINT_LIMIT"):
        quality(tetrahedron(), "l1", "hull", limit=10)


def test_a_time_limit_ends_the_run_with_a_certified_bracket() -> None:
    rng = np.random.default_rng(4)
    g = Grasp(rng.normal(size=(12, 3)), rng.normal(size=(12, 3)), mu=0.6, edges=16)
    full = quality(g, "linf")
    for kernel in ("compiled", "numpy"):
        cut = quality(g, "linf", time_limit=1e-4, kernel=kernel)
        assert cut.status == "time_limit" and cut.iterations < full.iterations
        assert cut.lower <= full.value * (1 + 1e-12) and cut.upper >= full.value * (1 - 1e-12)


def test_statuses_are_all_listed_and_the_bracket_is_sound_on_the_suite() -> None:
    seen = set()
    for _, g, norm in accuracy_suite(31, 200):
        r = quality(g, norm)
        assert_sound(r)
        seen.add(r.status)
    assert seen <= set(STATUSES) and {"optimal", "not_force_closure", "degenerate"} <= seen


@pytest.mark.skipif(not handles(tetrahedron(), L1()), reason="the compiled loop was not built")
def test_the_compiled_loop_agrees_with_the_python_loop() -> None:
    """Same values to rounding, same statuses and verdicts, on the accuracy suite."""
    grasps = list(accuracy_suite(37, 300))
    for norm, force_set in (("l1", L1()), ("linf", LInf())):
        chosen = [g for _, g, n in grasps if n == norm]
        batch = Evaluation.of(force_set).compiled_batch(chosen, IN_PROCESS)
        for g, c in zip(chosen, batch, strict=True):
            py = exact.exact_quality(g, force_set, kernel="numpy")
            assert c.status == py.status and c.force_closure == py.force_closure, (c, py)
            assert c.value == pytest.approx(py.value, rel=1e3 * ROUNDING, abs=1e-14)
            assert c.details["loop"] == "compiled"


@pytest.mark.skipif(not handles(tetrahedron(), L1()), reason="the compiled loop was not built")
def test_a_batch_of_mixed_shapes_comes_back_in_order() -> None:
    rng = np.random.default_rng(8)
    grasps = [
        Grasp(rng.normal(size=(n, d)), rng.normal(size=(n, d)), mu=0.6, edges=m)
        for n, d, m in [(4, 3, 8), (3, 2, 8), (5, 3, 6), (4, 3, 8), (3, 2, 8)]
    ]
    batch = Evaluation.of(L1()).compiled_batch(grasps, IN_PROCESS)
    for g, r in zip(grasps, batch, strict=True):
        assert r.value == pytest.approx(
            quality(g, "l1", kernel="numpy").value, rel=1e-12, abs=1e-14
        )


@pytest.mark.parametrize("seed", range(5))
def test_too_few_generators_are_decided_up_front_with_a_certificate(seed: int) -> None:
    """p frictionless contacts in 3-D (p = 6 generators) cannot positively span R^6."""
    rng = np.random.default_rng(seed)
    g = Grasp(rng.normal(size=(6, 3)), rng.normal(size=(6, 3)), contact="frictionless")
    r = quality(g, "l1")
    assert r.force_closure is False and r.iterations == 0 and r.details["loop"] is None
    assert graspopt.core.support(g, r.worst_direction, "l1")[0] <= 1e-12
    assert quality(g, "l1", "hull").force_closure is False


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_a_thin_wrench_set_is_full_dimensional_not_degenerate(kernel: str) -> None:
    """Found by the fuzz suite: contacts and normals in one plane with mu = 1e-8 give a wrench set
    of extent 1e-8 in three of its six directions. One pass of Gram-Schmidt left rounding of the
    large directions in those basis vectors, so the compiled loop's starting simplex found rank 5
    and called the grasp degenerate; the basis is now orthogonalised twice, in both loops."""
    g = Grasp(
        [[1.25, 2.5, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
        [
            [-0.2873478855663454, -0.9578262852211513, 0.0],
            [-0.2873478855663454, 0.9578262852211513, 0.0],
            [0.6689647316224497, 0.7432941462471664, 0.0],
        ],
        1e-8,
        edges=3,
    )
    r = quality(g, "l1", kernel=kernel)
    h = quality(g, "l1", "hull")
    assert r.status == "optimal" and r.force_closure is True, r
    EXACT_VS_HULL.assert_close(r.value, h.value, "exact / hull on a thin set")


def test_no_rebuild_is_started_that_would_end_after_the_deadline(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Found by the robustness sweep: a rebuild of a 300-vertex polytope takes 0.4 s, and one
    started just before the deadline overran ``time_limit=10`` by 0.8 s."""
    from graspopt.methods.exact import _polytope as polytope

    poly = polytope.InnerPolytope(np.vstack([np.zeros(3), np.eye(3)]), kernel="numpy")
    poly.rebuild_seconds = 5.0  # (the last rebuild took 5 s)
    monkeypatch.setattr(poly, "_step", lambda *args: (TORN, 0, 0, -1))
    before = poly.n_vertices
    with pytest.raises(polytope.PolytopeTimeout):
        poly.add(np.array([1.0, 1.0, 1.0]), seed=0, deadline=time.perf_counter() + 1.0)
    assert poly.n_vertices == before  # (no change)
    poly.add(np.array([1.0, 1.0, 1.0]), seed=0, deadline=time.perf_counter() + 60.0)
    assert poly.n_vertices == before + 1 and poly.rebuilds == 1


def pad_against_a_point(mu: float) -> Grasp:
    """A five-contact pad on a face tilted 15° against one point contact (from a mesh table of
    ``angle_block.STL``): with exact cones below its μ* ≈ 0.1317 the origin sits on W's curved
    boundary, where the polytope only creeps towards a separating direction."""
    points = [
        [0.0033829115331172888, 0.032874235510826105, -0.05485866665840149],
        [0.023230800487030447, 0.032860884574376005, -0.05490849129091672],
        [0.0272145688533783, 0.035850153053781884, -0.0437523893887573],
        [0.0272145688533783, 0.03763556210449294, -0.03708915227215755],
        [0.01531914049421695, 0.03869750659933438, -0.03312592260790378],
        [0.013366064541313696, 0.0, -0.043962150768783986],
    ]
    pad = [-2.2681375104131905e-08, -0.965925824609628, 0.25881905137027666]
    normals = [pad] * 5 + [[3.528972480433008e-17, 1.0, 1.554321444732239e-17]]
    center = [1.546888544513847e-07, 0.021802944261774666, -0.02994769735060263]
    return Grasp(points, normals, mu, cone="exact", lam=355.64075118907607, center=center)


def test_a_curved_miss_is_certified_where_the_polytope_only_creeps() -> None:
    """This grasp ran into the 10 s time limit (undecided) before the verdict asked the
    force-closure program as soon as the scaled inradius was not above tau."""
    r = graspopt.quality(pad_against_a_point(0.12), "l1", time_limit=5.0)
    assert (r.status, r.force_closure, r.value) == ("not_force_closure", False, 0.0)
    assert r.iterations <= exact.CLOSURE_CHECK_AFTER


def test_an_outer_pyramid_certifies_a_miss_when_the_dual_cannot(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(closure, "closure_certificate", lambda grasp, solver: (0.0, None))
    r = graspopt.quality(pad_against_a_point(0.12), "l1", time_limit=5.0)
    assert (r.status, r.force_closure) == ("not_force_closure", False)
    assert "pyramid around the cones" in r.details["certificate"]
    u = r.worst_direction
    assert float(u @ SupportOracle.of(pad_against_a_point(0.12), L1()).support_point(u)) <= 1e-12
    monkeypatch.setattr(_loop, "OUTER_PYRAMID_EDGES", ())
    alone = graspopt.quality(pad_against_a_point(0.12), "l1", time_limit=1.0)
    # (with neither: the loop finds the miss from the facets through the origin, or runs out of
    # time; never another verdict)
    assert alone.status in ("not_force_closure", "time_limit") and alone.force_closure is not True


def test_a_small_planar_set_that_qhull_must_joggle_runs_the_loop() -> None:
    """The Python loop hands small planar sets to the hull; a contact 1e-14 from another made qhull
    joggle, and the answer was off by 1e-8 (found by make fuzz). Now the loop decides there."""
    pair = Grasp(
        [[-2.0, 0.0], [0.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]], mu=2**-8, lam=1.0, center=[0.0, 0.0]
    )
    near_duplicate = Grasp(
        [[-2.0, 0.0], [0.0, 0.0], [-2.0, 1e-14]],
        [[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0]],
        mu=2**-8,
        edges=3,
        lam=1.0,
        center=[0.0, 0.0],
    )
    python = quality(near_duplicate, "l1", kernel="numpy")
    assert "qhull" in quality(near_duplicate, "l1", "hull").details
    assert python.details["loop"] == "python"
    assert python.value == pytest.approx(quality(pair, "l1").value, rel=ROUNDING)


def test_a_set_at_the_rank_threshold_gets_one_status_from_both_loops() -> None:
    """Three frictionless contacts, nearly collinear, normals 1e-9 off parallel: the hull's SVD
    calls the scaled set rank 2, the starting simplex rank 3 (found by make fuzz). The Python loop
    no longer takes the hull's word for small planar sets it calls degenerate."""
    g = Grasp(
        [[-6.0, 7.37910512e-09], [1.0, 0.0], [-5.99999999, 1.73791051e-08]],
        [[1.0, -1.13524694e-09], [-1.0, 9.22388140e-10], [1.0, -1.13524694e-09]],
        mu=0.0,
        lam=1.0,
        center=[0.0, 0.0],
    )
    compiled, python = quality(g, "l1"), quality(g, "l1", kernel="numpy")
    assert (compiled.status, compiled.force_closure) == (python.status, python.force_closure)
    assert compiled.value == python.value == 0.0
