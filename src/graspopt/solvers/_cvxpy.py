"""cvxpy with DPP parameters: any solver cvxpy has installed (``"cvxpy"`` or ``"cvxpy:ECOS"``).

The problem is built once with :class:`cvxpy.Parameter` for ``b`` and ``c``; it is DPP, so cvxpy
canonicalises it once and later solves only refill the parameters. Even so each solve pays
cvxpy's per-call overhead (about a millisecond here), which the benchmark measures.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray
from ..errors import SolverError, SolverNotFoundError
from ._base import (
    FAILED,
    INACCURATE,
    INFEASIBLE,
    OPTIMAL,
    UNBOUNDED,
    Backend,
    ConicProgram,
    Session,
    Solution,
)

DEFAULT_CVXPY_SOLVER = "CLARABEL"

TOLERANCES: dict[str, dict[str, float]] = {
    "CLARABEL": {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8},
    "ECOS": {"abstol": 1e-8, "reltol": 1e-8, "feastol": 1e-8},
    "SCS": {"eps_abs": 1e-5, "eps_rel": 1e-5},
    "OSQP": {"eps_abs": 1e-5, "eps_rel": 1e-5},
}
"""The tolerances ``cvxpy:NAME`` passes to NAME: the defaults cvxpy gives each solver (SCS 1e-5),
passed explicitly so that a solver comparison states them and a new release cannot change them
unseen (a solver not listed runs at its own defaults)."""
_LP_ONLY = {"OSQP", "HIGHS", "SCIPY", "GLPK", "GLOP", "CBC", "PDLP"}
_STATUS = {
    "optimal": OPTIMAL,
    "optimal_inaccurate": INACCURATE,
    "infeasible": INFEASIBLE,
    "infeasible_inaccurate": INFEASIBLE,
    "unbounded": UNBOUNDED,
    "unbounded_inaccurate": UNBOUNDED,
}


class CvxpySession(Session):
    def __init__(self, program: ConicProgram, solver: str) -> None:
        import cvxpy as cp

        self.cp, self.solver, self.program = cp, solver, program
        self.A = program.A
        n = program.n_variables
        self.x = cp.Variable(n)
        self.b = program.b.copy()
        self.b_param = cp.Parameter(program.b.size, value=program.b)
        self.c = cp.Parameter(n, value=program.c)
        slack = self.b_param - self._product(program)
        self.constraints: list[tuple[slice, Any]] = []
        start = 0
        for cone in program.cones:
            rows = slice(start, start + cone.dim)
            if cone.kind == "zero":
                con = slack[rows] == 0
            elif cone.kind == "nonneg":
                con = slack[rows] >= 0
            else:
                con = cp.SOC(slack[start], slack[start + 1 : start + cone.dim])
            self.constraints.append((rows, con))
            start += cone.dim
        objective = self.c @ self.x
        if program.P is not None and program.P.nnz:
            objective = objective + 0.5 * cp.quad_form(self.x, cp.psd_wrap(program.P))
        self.row_kinds = [cone.kind for cone in program.cones for _ in range(cone.dim)]
        self.problem = cp.Problem(cp.Minimize(objective), [con for _, con in self.constraints])

    def _product(self, program: ConicProgram) -> object:
        """``A @ x`` as a DPP expression: the updatable entries of A are a parameter ``theta``."""
        cp, A, upd = self.cp, program.A, program.A_updatable
        self.theta = None
        if upd is None or len(upd) == 0:
            return A @ self.x
        cols = np.repeat(np.arange(A.shape[1]), np.diff(A.indptr))[upd]
        rows = A.indices[upd]
        fixed = A.copy()
        fixed.data[upd] = 0.0
        place = sp.csr_matrix(
            (np.ones(len(upd)), (rows, np.arange(len(upd)))), shape=(A.shape[0], len(upd))
        )
        self.theta = cp.Parameter(len(upd), value=A.data[upd])
        return fixed @ self.x + place @ cp.multiply(self.theta, self.x[cols])

    def _update(
        self, b: FloatArray | None, c: FloatArray | None, a_values: FloatArray | None
    ) -> None:
        if a_values is not None:
            if self.theta is None:
                raise ValueError("this program has no updatable entries of A")
            self.theta.value = a_values
        if b is not None:
            self.b_param.value = self.b
        if c is not None:
            self.c.value = c

    def _run(self, start: float) -> Solution:
        try:
            with warnings.catch_warnings():  # ("may be inaccurate": the status says so)
                warnings.filterwarnings("ignore", "Solution may be inaccurate", UserWarning)
                self.problem.solve(solver=self.solver, **TOLERANCES.get(self.solver, {}))
        except self.cp.error.SolverError as exc:
            raise SolverError(f"cvxpy:{self.solver} failed: {exc}") from exc
        status = _STATUS.get(str(self.problem.status), FAILED)
        n = self.program.n_variables
        x = (
            np.asarray(self.x.value, dtype=float)
            if self.x.value is not None
            else np.full(n, np.nan)
        )
        duals = np.zeros(self.program.b.size)
        rows_kind = self.row_kinds
        if status in (OPTIMAL, INACCURATE):
            for rows, con in self.constraints:
                value = con.dual_value
                if isinstance(value, list):  # SOC: [t-multiplier, x-multipliers]
                    value = np.concatenate([np.ravel(v) for v in value])
                # cvxpy's Lagrangian adds +y (b - Ax) for "slack == 0" and -y (b - Ax) for the
                # cones, so the sensitivity to b is +y for equalities and -y otherwise
                sign = 1.0 if rows_kind[rows.start] == "zero" else -1.0
                duals[rows] = sign * np.asarray(value, dtype=float).reshape(-1)
        stats = self.problem.solver_stats
        iterations = int(stats.num_iters or 0) if stats is not None else 0
        objective = float(self.problem.value) if self.problem.value is not None else float("nan")
        return self._solution(
            x, duals, status, objective, iterations, start, f"cvxpy:{self.solver}"
        )


class CvxpyBackend(Backend):
    """Any installed cvxpy solver; ``solver`` is cvxpy's name (``"CLARABEL"``, ``"ECOS"``, ...)."""

    handles_soc = True

    def __init__(self, solver: str = DEFAULT_CVXPY_SOLVER) -> None:
        import cvxpy as cp

        solver = solver.upper()
        if solver not in cp.installed_solvers():
            raise SolverNotFoundError(
                f"cvxpy solver {solver!r} is not installed; cvxpy has {', '.join(cp.installed_solvers())}"
                f" (pip install {solver.lower()} may add it)"
            )
        self.solver = solver
        self.name = f"cvxpy:{solver}"
        self.handles_soc = solver not in _LP_ONLY

    @property
    def tolerances(self) -> dict[str, float]:
        return dict(TOLERANCES.get(self.solver, {}))

    def _open(self, program: ConicProgram) -> Session:
        return CvxpySession(program, self.solver)
