"""Direction programs, support programs, backends, force closure and resist (issue 3)."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt
import graspopt.examples
from graspopt import Grasp, SolverError, SolverNotFoundError, quality, resist
from graspopt.core import support
from graspopt.examples import random_grasp
from graspopt.programs import DirectionProgram, SupportProgram
from graspopt.solvers import get_backend
from tolerances import CLOSED_FORM, CONE_BRACKET, ORDERING, solver_tolerance

INSTALLED = graspopt.available_solvers()
LP_SOLVERS = [s for s in INSTALLED if s not in ("cvxpy:ECOS_BB", "cvxpy:SCS")]
SOC_SOLVERS = [s for s in LP_SOLVERS if get_backend(s).handles_soc]
NORMS = ["l1", "linf"]


def small_grasps(seed: int, dim: int, count: int = 3) -> list[Grasp]:
    rng = np.random.default_rng(seed)
    n = 3 if dim == 2 else 4
    return [random_grasp(rng, n, dim=dim, edges=4) for _ in range(count)]


@pytest.mark.parametrize("solver", LP_SOLVERS)
@pytest.mark.parametrize("norm", NORMS)
@pytest.mark.parametrize("dim", [2, 3])
def test_lq_along_the_nearest_facet_normal_equals_hull_q(solver: str, norm: str, dim: int) -> None:
    tol = solver_tolerance(solver)
    for g in small_grasps(1, dim):
        ref = quality(g, norm, method="hull")
        if not ref.force_closure:
            continue
        assert ref.worst_direction is not None
        # the point t u on the nearest facet's normal is at distance Q only when the foot of the
        # perpendicular lies on that facet, which it does for the nearest facet
        r = DirectionProgram(g, norm, solver).solve(ref.worst_direction)
        tol.assert_close(r.value, ref.value, f"LQ along the facet normal ({solver})")
        assert r.support_value <= r.value * (1 + tol.rtol) + tol.atol


@pytest.mark.filterwarnings("error")  # (an inaccurate solve is a status, not a warning)
@pytest.mark.parametrize("solver", LP_SOLVERS)
@pytest.mark.parametrize("norm", NORMS)
def test_sampled_is_an_upper_bound_on_hull(solver: str, norm: str) -> None:
    for g in small_grasps(2, 3, count=2) + small_grasps(3, 2, count=2):
        ref = quality(g, norm, method="hull")
        r = quality(g, norm, method="sampled", directions=24, solver=solver)
        assert r.method == "sampled" and r.iterations == 24 and len(r.details["table"]) == 24
        if ref.force_closure:
            assert r.upper >= ref.value * (1 - solver_tolerance(solver).rtol)
            assert r.lower <= ref.value * (1 + 1e-7)
        else:
            assert r.value <= 1e-7


@pytest.mark.parametrize("solver", LP_SOLVERS)
@pytest.mark.parametrize("norm", [*NORMS, graspopt.Weighted([1.0, 2.0, 0.5, 1.5])])
@pytest.mark.parametrize("cone", ["pyramid", "exact"])
def test_support_program_equals_closed_form(solver: str, norm: object, cone: str) -> None:
    if cone == "exact" and solver not in SOC_SOLVERS:
        pytest.skip(f"{solver} has no second-order cones")
    rng = np.random.default_rng(4)
    g = random_grasp(rng, 4, edges=6, cone=cone)
    tol = solver_tolerance(solver)
    U = rng.normal(size=(5, 6))
    closed = support(g, U, norm)  # type: ignore[arg-type]
    program = SupportProgram(g, norm, solver)  # type: ignore[arg-type]
    for u, h in zip(U, closed, strict=False):
        tol.assert_close(program.solve(u), float(h), f"support program ({solver}, {cone})")


@pytest.mark.parametrize("solver", SOC_SOLVERS)
@pytest.mark.parametrize("norm", NORMS)
def test_exact_cone_lies_between_inscribed_and_circumscribed_pyramids(
    solver: str, norm: str
) -> None:
    rng = np.random.default_rng(5)
    for _ in range(2):
        g = random_grasp(rng, 4, edges=6, cone="exact")
        inner = g.replace(cone="pyramid")
        outer = inner.replace(mu=g.mu / np.cos(np.pi / g.edges))
        q_cone = quality(g, norm, method="sampled", directions=16, solver=solver)
        q_in = quality(inner, norm, method="sampled", directions=16, solver=solver)
        q_out = quality(outer, norm, method="sampled", directions=16, solver=solver)
        # along each fixed direction, LQ is monotone in the cone: compare per direction
        slack = solver_tolerance(solver).rtol
        for a, b, c in zip(
            q_in.details["table"], q_cone.details["table"], q_out.details["table"], strict=False
        ):
            assert a["value"] <= b["value"] * (1 + CONE_BRACKET) + slack
            assert b["value"] <= c["value"] * (1 + CONE_BRACKET) + slack


@pytest.mark.parametrize("solver", SOC_SOLVERS)
def test_planar_exact_cone_equals_planar_pyramid(solver: str) -> None:
    for g in small_grasps(6, 2):
        for norm in NORMS:
            a = (
                DirectionProgram(g.replace(cone="exact"), norm, solver)
                .solve([0.3, -0.2, 1.0])
                .value
            )
            b = DirectionProgram(g, norm, "highs").solve([0.3, -0.2, 1.0]).value
            solver_tolerance(solver).assert_close(a, b)


def test_duals_give_a_supporting_hyperplane() -> None:
    g = graspopt.examples.sphere_tetrahedron(mu=0.6)
    prog = DirectionProgram(g, "l1")
    d = np.array([0.1, 0.4, -0.3, 0.2, 0.0, 0.5])
    r = prog.solve(d)
    assert r.support_normal is not None
    # h(u) from the dual equals the closed form, and the boundary point t d touches it
    CLOSED_FORM.assert_close(float(support(g, r.support_normal)[0]), r.support_value, "dual h(u)")
    assert np.isclose(r.support_normal @ (r.value * r.direction), r.support_value, rtol=1e-7)
    # the forces reach t d and respect the cones
    w = graspopt.core.contact_wrench_basis(g)
    np.testing.assert_allclose(
        np.einsum("ipk,ik->p", w, r.local_forces), r.value * r.direction, atol=1e-8
    )
    assert r.normal_forces.sum() <= 1 + 1e-8 and np.all(r.normal_forces >= -1e-9)


DECIDING_SOLVERS = [s for s in LP_SOLVERS if not s.startswith("cvxpy")]
"""The backends accurate enough to decide force closure at its tolerance of 1e-10 (cvxpy's
solvers run at cvxpy's tolerances, 1e-8, and may leave a verdict undecided)."""


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_force_closure_agrees_with_the_hull(solver: str) -> None:
    rng = np.random.default_rng(8)
    for k in range(12):
        dim = 2 if k % 2 else 3
        g = random_grasp(rng, int(rng.integers(2, 5)), dim=dim, edges=4, mu=(0.0, 0.8))
        verdict = graspopt.force_closure(g, solver)
        if verdict is None and solver not in DECIDING_SOLVERS:
            continue  # (undecided is honest; a wrong verdict is not)
        assert verdict == quality(g, method="hull").force_closure, k


def test_force_closure_of_exact_cones_and_frictionless() -> None:
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
    assert graspopt.force_closure(Grasp(v, -v, 0.3, cone="exact"))
    assert not graspopt.force_closure(Grasp(v, -v, 0.0, cone="exact"))  # normals through the centre
    assert not graspopt.force_closure(Grasp(v, -v, 0.0, contact="frictionless"))


@pytest.mark.parametrize("norm", ["l1", "linf", "l2"])
@pytest.mark.parametrize("cone", ["pyramid", "exact"])
def test_resist_balances_the_wrench_inside_the_cones(norm: str, cone: str) -> None:
    rng = np.random.default_rng(9)
    g = graspopt.examples.sphere_tetrahedron(mu=0.6).replace(cone=cone)
    w = rng.normal(size=6) * 0.3
    r = resist(g, w, norm)
    assert r.feasible and r.status == "optimal"
    B = graspopt.core.contact_wrench_basis(g)
    frame = np.concatenate([g.normals[:, None, :], g.tangents], axis=1)
    local = np.einsum("id,ikd->ik", r.forces, frame)  # (f_n, f_t1, f_t2)
    np.testing.assert_allclose(np.einsum("ipk,ik->p", B, local), -w, atol=1e-6)
    tangential = np.linalg.norm(local[:, 1:], axis=1)
    assert np.all(local[:, 0] >= -1e-8)
    assert np.all(tangential <= g.mu * local[:, 0] + 1e-6)
    expected = {
        "l1": r.normal_forces.sum(),
        "linf": r.normal_forces.max(),
        "l2": np.sqrt(np.sum(r.forces**2)),
    }[norm]
    assert np.isclose(r.magnitude, expected, rtol=1e-5, atol=1e-8)


def test_resist_magnitude_is_the_inverse_lq() -> None:
    g = graspopt.examples.sphere_tetrahedron()
    d = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    lq = DirectionProgram(g, "l1").solve(d).value
    assert np.isclose(resist(g, -d, "l1").magnitude, 1.0 / lq, rtol=1e-7)


def test_resist_reports_infeasible_wrenches() -> None:
    g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.0)
    for norm in ("l1", "linf", "l2"):
        r = resist(g, [0.0, -1.0, 0.0], norm)
        assert not r.feasible and r.magnitude == np.inf


def test_solver_registry_errors_are_typed_and_helpful() -> None:
    with pytest.raises(SolverNotFoundError, match="installed: clarabel"):
        get_backend("gurobi")
    with pytest.raises(SolverNotFoundError, match="cvxpy solver 'NOPE'"):
        get_backend("cvxpy:NOPE")
    g = random_grasp(np.random.default_rng(11), 4, cone="exact")
    with pytest.raises(SolverError, match="second-order cones"):
        DirectionProgram(g, "l1", "osqp")
    assert {"clarabel", "osqp", "highs", "cvxpy"} <= set(INSTALLED)


def test_solves_record_their_statistics() -> None:
    g = random_grasp(np.random.default_rng(12), 4)
    for solver in ("clarabel", "osqp", "highs"):
        r = DirectionProgram(g, "linf", solver).solve(np.eye(6)[0])
        assert r.status == "optimal" and r.iterations >= 0 and r.seconds > 0
        assert r.primal_residual < 1e-6 and r.solver == solver


def test_direction_program_rejects_bad_directions() -> None:
    prog = DirectionProgram(random_grasp(np.random.default_rng(13), 3, dim=2), "l1")
    with pytest.raises(graspopt.InvalidGraspError, match="non-zero finite 3-vector"):
        prog.solve([0, 0, 0])
    with pytest.raises(graspopt.InvalidGraspError, match="3-vector"):
        prog.solve([1, 0])


def test_qinf_sampled_at_least_q1_sampled() -> None:
    for g in small_grasps(14, 3):
        a = quality(g, "l1", method="sampled", directions=20)
        b = quality(g, "linf", method="sampled", directions=20)
        for ra, rb in zip(a.details["table"], b.details["table"], strict=False):
            assert rb["value"] >= ra["value"] * (1 - ORDERING) - 1e-9


@pytest.mark.parametrize("cone", ["exact", "pyramid"])
def test_soft_fingers_without_torsion_are_hard_fingers_to_force_closure(cone: str) -> None:
    """Torsion 0 is an equality (tau = 0) without interior, not a margin of 0."""
    from graspopt.programs import closure_margin

    soft = graspopt.examples.sphere_tetrahedron().replace(contact="soft", torsion=0.0, cone=cone)
    hard = soft.replace(contact="hard")
    assert graspopt.force_closure(soft) and closure_margin(soft) > 0
    if cone == "exact":  # (a soft pyramid doubles its generators: its margin is another number)
        assert closure_margin(soft) == pytest.approx(closure_margin(hard), rel=1e-6)
