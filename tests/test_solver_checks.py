"""Solver results checked, not trusted (issue 21): graspopt's own optimality check of every answer,
brackets that stay theorems whatever a solver returns, and studies that say which answers held."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt import Grasp, examples, quality
from graspopt.examples import random_grasp
from graspopt.programs import SupportProgram
from graspopt.research import study
from graspopt.solvers import Backend, ConicProgram, Session, Solution, get_backend
from graspopt.solvers._base import INACCURATE, OPTIMAL
from graspopt.solvers._optimality import CERTIFY_RTOL, check_optimality
from tolerances import ORDERING

INSTALLED = graspopt.available_solvers()
SOC_SOLVERS = [s for s in INSTALLED if get_backend(s).handles_soc and s != "cvxpy:ECOS_BB"]


class LyingSession(Session):
    """A real backend's session whose answers are pushed outward: forces times ``push`` (out of
    W), multipliers times ``shrink`` (support values too small), every status "optimal"."""

    def __init__(self, inner: Session, push: float, shrink: float) -> None:
        self.inner, self.push, self.shrink = inner, push, shrink
        self.program, self.A, self.b = inner.program, inner.A, inner.b

    def _update(self, b: Any, c: Any, a_values: Any) -> None:
        self.args = {"b": b, "c": c, "a_values": a_values}

    def _run(self, start: float) -> Solution:
        true = self.inner.solve(**self.args)
        x, duals = true.x * self.push, true.duals * self.shrink
        return self._solution(x, duals, OPTIMAL, true.objective, 1, start, "lying")


class LyingBackend(Backend):
    name = "lying"
    handles_soc = True

    def __init__(self, push: float = 1.02, shrink: float = 0.98) -> None:
        self.push, self.shrink = push, shrink

    def _open(self, program: ConicProgram) -> Session:
        return LyingSession(get_backend("clarabel").open(program), self.push, self.shrink)


def grasps_of_every_kind() -> list[Grasp]:
    """Force-closure and not force-closure grasps, pyramids, exact cones and soft fingers."""
    rng = np.random.default_rng(21)
    out = [random_grasp(rng, n, dim=3, edges=6, mu=(0.2, 0.9)) for n in (2, 3, 4, 4, 5)]
    out += [random_grasp(rng, 3, dim=2, edges=2) for _ in range(2)]
    tetra = examples.sphere_tetrahedron(mu=0.5)
    out += [tetra, tetra.replace(cone="exact"), tetra.replace(contact="soft", torsion=0.2)]
    out.append(tetra.replace(mu=0.0, contact="frictionless"))  # (normals through the centre)
    return out


def contains(result: Any, reference: Any) -> bool:
    """Whether the bracket of ``result`` overlaps the closed-form bracket (to rounding)."""
    slack = ORDERING * max(reference.upper, 1e-12)
    return bool(result.lower <= reference.upper + slack and result.upper >= reference.lower - slack)


# -- the check itself ---------------------------------------------------------------------------


def test_the_check_certifies_an_exact_answer_and_measures_a_wrong_one() -> None:
    program = SupportProgram(examples.sphere_tetrahedron(), "l1", "highs")
    u = np.array([0.3, -0.2, 0.5, 0.1, 0.0, -0.4])
    c = -(program.variables.wrench.T @ u)
    sol = program.session.solve(c=c)
    assert sol.certified and sol.status == OPTIMAL
    p = program.program
    for field, value, worst in [
        ("primal", check_optimality(p, sol.x * 1.1, sol.duals, c=c), 1e-3),
        ("dual", check_optimality(p, sol.x, sol.duals + 1e-3, c=c), 1e-5),
        ("gap", check_optimality(p, np.zeros_like(sol.x), sol.duals, c=c), 1e-3),
    ]:
        assert getattr(value, field) > worst and not value.certified, field
    assert check_optimality(p, sol.x[:-1], sol.duals).worst == np.inf  # (a wrong shape)


def test_a_status_is_the_checks_not_the_solvers() -> None:
    program = SupportProgram(examples.sphere_tetrahedron(), "l1", LyingBackend())
    sol = program.session.solve(c=-(program.variables.wrench.T @ np.ones(6)))
    assert sol.status == INACCURATE and not sol.certified
    assert sol.check.primal > CERTIFY_RTOL
    honest = SupportProgram(examples.sphere_tetrahedron(), "l1", LyingBackend(1.0, 1.0))
    assert honest.session.solve(c=-(honest.variables.wrench.T @ np.ones(6))).certified


# -- brackets that hold whatever the solver says --------------------------------------------------


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_a_lying_solver_cannot_break_the_bracket_or_flip_a_verdict(norm: str) -> None:
    liar = LyingBackend()
    for k, g in enumerate(grasps_of_every_kind()):
        reference = quality(g, norm)
        r = quality(g, norm, solver=liar)
        assert r.certified and contains(r, reference), (k, r, reference)
        assert r.force_closure in (None, reference.force_closure), k
        checked = r.details.get("solver_answers")  # (none when no program was needed)
        assert checked is None or checked["certified"] < checked["solves"]  # (lies caught)


def test_a_solver_whose_points_fall_short_cannot_make_a_set_degenerate() -> None:
    g = examples.sphere_tetrahedron(mu=0.5)
    r = quality(g, "l1", solver=LyingBackend(push=0.0, shrink=1.0))  # every point is 0
    assert r.status != "degenerate" and contains(r, quality(g, "l1"))


@pytest.mark.parametrize("solver", SOC_SOLVERS)
def test_every_solver_brackets_the_closed_form(solver: str) -> None:
    for k, g in enumerate(grasps_of_every_kind()):
        for norm in ("l1", "linf"):
            reference, r = quality(g, norm), quality(g, norm, solver=solver)
            assert r.certified and contains(r, reference), (solver, k, norm, r, reference)
            assert r.force_closure in (None, reference.force_closure), (solver, k, norm)


def test_an_accurate_solver_decides_what_the_closed_forms_decide() -> None:
    for g in grasps_of_every_kind():
        for norm in ("l1", "linf"):
            reference, r = quality(g, norm), quality(g, norm, solver="clarabel")
            assert r.force_closure == reference.force_closure
            checked = r.details.get("solver_answers")
            assert checked is None or checked["certified"] == checked["solves"]


# -- studies --------------------------------------------------------------------------------------

SCS_CASES = ("spatial-4x8/mu0.6/32", "spatial-4x8/mu0.6/91", "spatial-4x8/mu0.6/99")
"""Grasps on which cvxpy:SCS once reported force closure with Q of about 1e-5, where every other
backend certifies that there is none."""


@pytest.fixture(scope="module")
def scs_cases() -> study.Suite:
    family = dict(study.suite("spatial-4x8", count=100))
    return study.Suite("scs-cases", tuple(family[i] for i in SCS_CASES), SCS_CASES)


def test_the_study_checks_each_solver_and_states_its_tolerances(scs_cases: study.Suite) -> None:
    solvers = [s for s in ("clarabel", "osqp", "cvxpy:ECOS", "cvxpy:SCS") if s in INSTALLED]
    df = study.run_study(scs_cases, norms="l1,linf", solvers=solvers)
    assert (df["reference_closure"] == False).all()  # noqa: E712 (not force closure, all three)
    assert (df["verdict"] != "disagrees").all() and not df["force_closure"].eq(True).any()
    assert df["rel_error"].isna().all()  # (a reference of 0: no relative error)
    for solver, rows in df.groupby("solver"):
        settings = get_backend(str(solver)).tolerances
        assert set(rows["solver_tolerances"]) == {
            ", ".join(f"{k}={v:g}" for k, v in settings.items())
        }
    accurate = df[df.solver.isin(["clarabel", "osqp"])]
    assert accurate["certified"].all() and (accurate["verdict"] == "agrees").mean() > 0.8
    summary = study.summarize(df)
    assert {"certified_rate", "agreement_rate"} <= set(summary.columns)


def test_a_verdict_that_contradicts_a_certified_run_disagrees() -> None:
    ref = {"value": 0.2, "force_closure": True}
    rows = [
        {"grasp": "g", "norm": "l1", "value": 0.0, "force_closure": False, "certified": False},
        {"grasp": "g", "norm": "l1", "value": 0.2, "force_closure": True, "certified": True},
        {"grasp": "g", "norm": "l1", "value": 0.1, "force_closure": None, "certified": True},
    ]
    study.compare_with_reference(rows, {("g", "l1"): ref})
    assert [r["verdict"] for r in rows] == ["disagrees", "agrees", "undecided"]
    no_reference = [dict(r) for r in rows]
    study.compare_with_reference(no_reference, {("g", "l1"): {**ref, "force_closure": None}})
    assert no_reference[0]["verdict"] == "disagrees"  # (the certified run contradicts it)


def test_a_tampered_answer_is_replaced_by_a_rigorous_one() -> None:
    program = SupportProgram(examples.sphere_tetrahedron(), "linf", LyingBackend(push=1.5))
    u = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    answer = program.answer(u)
    true_h = float(graspopt.core.support(examples.sphere_tetrahedron(), u, "linf")[0])
    assert float(u @ answer.point) <= true_h * (1 + ORDERING) <= answer.bound * (1 + 2 * ORDERING)
