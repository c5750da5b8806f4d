"""HiGHS through :func:`scipy.optimize.linprog` (linear programs only).

``linprog`` has no warm start or data update: every solve rebuilds the model. It is the reference
LP solver of the solver-comparison studies, not the fast path.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize
import scipy.sparse as sp

from ..core._arrays import FloatArray
from ..errors import SolverError
from ._base import FAILED, INFEASIBLE, OPTIMAL, UNBOUNDED, Backend, ConicProgram, Session, Solution

_STATUS = {0: OPTIMAL, 2: INFEASIBLE, 3: UNBOUNDED}

TOLERANCES = {"primal_feasibility_tolerance": 1e-7, "dual_feasibility_tolerance": 1e-7}
"""HiGHS's own defaults, passed explicitly so that a new release cannot change them unseen."""


class HighsSession(Session):
    def __init__(self, program: ConicProgram) -> None:
        if program.P is not None and program.P.nnz:
            raise SolverError("solver 'highs' (scipy linprog) solves linear programs only, not QPs")
        self.program = program
        self.zero, self.nonneg = program.rows("zero"), program.rows("nonneg")
        self._split(program.A)
        self.b, self.c = program.b.copy(), program.c.copy()

    def _split(self, A: sp.csc_matrix) -> None:
        self.A = A
        self.A_eq = A[self.zero] if self.zero.size else None
        self.A_ub = A[self.nonneg] if self.nonneg.size else None

    def _update(
        self, b: FloatArray | None, c: FloatArray | None, a_values: FloatArray | None
    ) -> None:
        if a_values is not None:
            self._split(self.A)
        if c is not None:
            self.c = c

    def _run(self, start: float) -> Solution:
        res = scipy.optimize.linprog(
            self.c,
            A_ub=self.A_ub,
            b_ub=self.b[self.nonneg] if self.nonneg.size else None,
            A_eq=self.A_eq,
            b_eq=self.b[self.zero] if self.zero.size else None,
            bounds=(None, None),
            method="highs",
            options=dict(TOLERANCES),
        )
        status = _STATUS.get(int(res.status), FAILED)
        n = self.program.n_variables
        x = np.asarray(res.x, dtype=float) if res.x is not None else np.full(n, np.nan)
        duals = np.zeros(self.b.size)
        if status == OPTIMAL:
            if self.zero.size:
                duals[self.zero] = res.eqlin.marginals
            if self.nonneg.size:
                duals[self.nonneg] = res.ineqlin.marginals
        objective = float(res.fun) if res.fun is not None else float("nan")
        iterations = int(getattr(res, "nit", 0) or 0)
        return self._solution(x, duals, status, objective, iterations, start, "highs")


class HighsBackend(Backend):
    name = "highs"
    handles_soc = False

    @property
    def tolerances(self) -> dict[str, float]:
        return dict(TOLERANCES)

    def _open(self, program: ConicProgram) -> Session:
        return HighsSession(program)
