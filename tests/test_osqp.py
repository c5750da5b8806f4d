"""OSQP as graspopt runs it: certified proximal steps on LPs and QPs, the KKT certificate, resist."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import graspopt
from graspopt import SolverError
from graspopt.core import support
from graspopt.examples import random_grasp
from graspopt.methods._sampled import direction_set
from graspopt.programs import DirectionProgram, ResistProgram, resist
from graspopt.research import study
from graspopt.solvers import Cone, ConicProgram, get_backend
from graspopt.solvers._kkt import certify
from tolerances import CERTIFIED, LP_VALUE, OSQP_LP_SUCCESS, solver_tolerance

QP_SOLVERS = [s for s in graspopt.available_solvers() if s in ("clarabel", "osqp")]


def small_lp() -> tuple[sp.csc_matrix, np.ndarray, np.ndarray, np.ndarray]:
    """min -x1 - x2 s.t. x1 + 2 x2 <= 4, 3 x1 + x2 <= 6, x >= 0 (OSQP form); optimum (1.6, 1.2)."""
    A = sp.csc_matrix(np.array([[1.0, 2.0], [3.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]))
    lower = np.full(4, -np.inf)
    upper = np.array([4.0, 6.0, 0.0, 0.0])
    return A, lower, upper, np.array([-1.0, -1.0])


def test_certificate_proves_the_optimum_with_exact_multipliers() -> None:
    A, lower, upper, c = small_lp()
    cert = certify(A, lower, upper, c, np.array([1.6, 1.2]))
    assert cert.residual < 1e-14
    np.testing.assert_allclose(cert.y, [0.4, 0.2, 0.0, 0.0], atol=1e-14)  # c + A^T y = 0


def test_certificate_rejects_a_feasible_point_that_is_not_optimal() -> None:
    A, lower, upper, c = small_lp()
    assert certify(A, lower, upper, c, np.array([1.0, 1.0])).stationarity > 0.1  # interior
    assert certify(A, lower, upper, c, np.array([0.0, 2.0])).stationarity > 0.1  # wrong vertex
    assert certify(A, lower, upper, c, np.array([2.0, 2.0])).primal > 0.1  # infeasible


def test_certificate_of_a_qp() -> None:
    # min (x1 - 2)^2 + (x2 - 2)^2 s.t. x1 + x2 <= 2: the optimum (1, 1), multiplier 2
    A = sp.csc_matrix(np.array([[1.0, 1.0]]))
    P = sp.csc_matrix(2.0 * np.eye(2))
    c = np.array([-4.0, -4.0])
    cert = certify(A, np.array([-np.inf]), np.array([2.0]), c, np.array([1.0, 1.0]), P)
    assert cert.residual < 1e-14 and np.isclose(cert.y[0], 2.0)
    assert (
        certify(A, np.array([-np.inf]), np.array([2.0]), c, np.array([0.5, 1.5]), P).residual > 0.1
    )


def test_osqp_solves_a_small_lp_exactly_and_flags_infeasibility() -> None:
    A, _, upper, c = small_lp()
    program = ConicProgram(c, A, upper, (Cone("nonneg", 4),))
    sol = get_backend("osqp").open(program).solve()
    assert sol.status == "optimal"
    np.testing.assert_allclose(sol.x, [1.6, 1.2], atol=1e-12)
    np.testing.assert_allclose(sol.duals, [-0.4, -0.2, 0.0, 0.0], atol=1e-12)  # d(opt)/d(b)
    infeasible = ConicProgram(c, A, np.array([4.0, 6.0, -5.0, 0.0]), (Cone("nonneg", 4),))
    assert get_backend("osqp").open(infeasible).solve(b=infeasible.b).status == "infeasible"


@pytest.fixture(scope="module")
def lp_suite() -> list[tuple[graspopt.Grasp, str, np.ndarray, list[float]]]:
    """A slice of spatial-4x8 (2 grasps per μ), 24 directions each, with HiGHS's simplex values."""
    cases = []
    directions = direction_set(6, 24)
    for _, g in study.suite("spatial-4x8", count=2):
        for norm in ("l1", "linf"):
            exact = DirectionProgram(g, norm, "highs")
            cases.append((g, norm, directions, [exact.solve(d).value for d in directions]))
    return cases


def test_osqp_direction_lps_meet_the_target_and_optimal_means_exact(
    lp_suite: list[tuple[graspopt.Grasp, str, np.ndarray, list[float]]],
) -> None:
    solved = total = 0
    for g, norm, directions, values in lp_suite:
        program = DirectionProgram(g, norm, "osqp")
        for d, exact in zip(directions, values, strict=True):
            r = program.solve(d)
            total += 1
            solved += bool(np.isfinite(r.value) and LP_VALUE.close(r.value, exact))
            if r.status == "optimal":  # the certificate's word: exact to rounding
                CERTIFIED.assert_close(r.value, exact, f"certified LQ ({norm})")
    assert solved >= OSQP_LP_SUCCESS * total, f"{solved} of {total} direction LPs solved"


def test_osqp_duals_are_supporting_hyperplanes(
    lp_suite: list[tuple[graspopt.Grasp, str, np.ndarray, list[float]]],
) -> None:
    checked = 0
    for g, norm, directions, _ in lp_suite[:4]:
        program = DirectionProgram(g, norm, "osqp")
        for d in directions:
            r = program.solve(d)
            if r.status == "optimal" and r.support_normal is not None:
                h = float(support(g, r.support_normal, norm)[0])
                CERTIFIED.assert_close(h, r.support_value, "h(u) of OSQP's dual")
                checked += 1
    assert checked >= 20


def test_osqp_support_programs_drive_the_exact_method() -> None:
    g = random_grasp(np.random.default_rng(3), 4)
    for norm in ("l1", "linf"):
        ref = graspopt.quality(g, norm)
        r = graspopt.quality(g, norm, solver="osqp")
        assert r.status == ref.status
        solver_tolerance("osqp").assert_close(r.value, ref.value, f"exact on OSQP ({norm})")


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_l2_resist_agrees_across_solvers(solver: str) -> None:
    rng = np.random.default_rng(21)
    g = graspopt.examples.sphere_tetrahedron(mu=0.6)
    program = ResistProgram(g, "l2", solver)
    reference = ResistProgram(g, "l2", "qpsolvers:clarabel")
    for _ in range(5):
        w = rng.normal(size=6) * 0.3
        r, ref = program.solve(w), reference.solve(w)
        assert r.feasible and r.solver == solver
        solver_tolerance(solver).assert_close(r.magnitude, ref.magnitude, f"l2 resist ({solver})")
        assert np.isclose(r.magnitude, np.sqrt(np.sum(r.forces**2)), rtol=1e-9)


@pytest.mark.filterwarnings("error")
def test_l2_resist_defaults_to_osqp_for_pyramids_and_clarabel_for_cones() -> None:
    g = graspopt.examples.sphere_tetrahedron(mu=0.6)
    w = graspopt.wrench_from([0, 0, -1.0], [0, 0, 0])
    assert resist(g, w, "l2").solver == "osqp"
    assert resist(g.replace(cone="exact"), w, "l2").solver == "clarabel"
    assert resist(g, w, "l2", "qpsolvers:osqp").solver == "qpsolvers:osqp"


def test_resist_program_reuses_its_session_for_many_wrenches() -> None:
    g = graspopt.examples.sphere_tetrahedron(mu=0.6)
    program = ResistProgram(g, "l2")
    session = program.session
    for s in (0.5, 1.0, 2.0):  # the least-squares forces scale with the wrench
        r = program.solve(graspopt.wrench_from([0, 0, -s], [0, 0, 0]))
        assert r.status == "optimal"
        assert np.isclose(r.magnitude, s * program.solve([0, 0, -1.0, 0, 0, 0]).magnitude)
    assert program.session is session


def test_resist_qpsolvers_route_is_for_pyramid_l2_only() -> None:
    g = graspopt.examples.sphere_tetrahedron()
    with pytest.raises(graspopt.SolverNotFoundError, match="qpsolvers solves the 'l2' program"):
        ResistProgram(g, "l1", "qpsolvers:osqp")
    with pytest.raises(graspopt.SolverNotFoundError, match="qpsolvers has no solver"):
        resist(g, np.zeros(6), "l2", "qpsolvers:nope")


def test_osqp_has_no_second_order_cones() -> None:
    with pytest.raises(SolverError, match="second-order cones"):
        resist(
            graspopt.examples.sphere_tetrahedron().replace(cone="exact"), np.ones(6), "l2", "osqp"
        )


def test_direction_study_rates_each_backend_on_the_lps_themselves() -> None:
    s = study.suite("spatial-4x8-mu0.5", count=2)
    table = study.run_direction_study(s, norms="l1,linf", solvers="clarabel,osqp", directions=12)
    assert list(table.columns) == list(study.LP_COLUMNS)
    assert len(table) == 2 * 2 * 2 * 12 and set(table["method"]) == {"lq"}
    summary = study.summarize(table)
    for norm in ("l1", "linf"):
        assert summary.loc[(norm, "lq", "osqp", "-"), "success_rate"] >= 100 * OSQP_LP_SUCCESS
    # every row's value is compared with HiGHS's, and the duals with the closed form
    assert np.allclose(table["error"], table["value"] - table["reference"], equal_nan=True)
    assert (table["support_error"].dropna() <= 1e-6).all()


def test_direction_study_refuses_unknown_solvers_before_running() -> None:
    with pytest.raises(graspopt.SolverNotFoundError, match="not available"):
        study.run_direction_study("spatial-4x8", solvers="clarabel,gurobi")
