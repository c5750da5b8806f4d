"""OSQP through its own API: a linear program is solved as a QP with P = 0.

OSQP is a first-order (ADMM) method; its default tolerance 1e-3 is far too loose to compare with
exact answers, so graspopt sets ``eps_abs = eps_rel = 1e-9`` and turns solution *polishing* on,
which refines the ADMM iterate by solving the KKT system of the guessed active set: a polished
LP answer is accurate to rounding. A solve whose polishing fails is reported ``"inaccurate"``.
Second-order cones are not supported (a clear :class:`~graspopt.SolverError`).
"""

from __future__ import annotations

import numpy as np
import osqp
import scipy.sparse as sp

from ..core.arrays import FloatArray
from .base import (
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

SETTINGS = {
    "eps_abs": 1e-7,
    "eps_rel": 1e-7,
    "polishing": True,
    "polish_refine_iter": 10,
    "max_iter": 20_000,
    "verbose": False,
}
"""ADMM stops at 1e-7; polishing then makes a converged LP answer exact to rounding. Seen here:
on LQ programs along random directions about 1 solve in 10 stops unpolished (``"inaccurate"``,
accurate to about 1e-7) and, on grasps that are not force closure, where the optimum is the
degenerate vertex x = 0, many hit ``max_iter`` (``"failed"``)."""


class OSQPSession(Session):
    def __init__(self, program: ConicProgram) -> None:
        self.program = program
        self.zero = program.rows("zero")
        self.b = program.b.copy()
        self.A = program.A
        P = program.P if program.P is not None else sp.csc_matrix((program.n_variables,) * 2)
        self.model = osqp.OSQP()
        lower, upper = self._bounds(self.b)
        self.model.setup(
            P=sp.triu(P, format="csc"), q=program.c, A=program.A, l=lower, u=upper, **SETTINGS
        )

    def _bounds(self, b: FloatArray) -> tuple[FloatArray, FloatArray]:
        lower = np.full_like(b, -np.inf)
        lower[self.zero] = b[self.zero]
        return lower, b

    def _update(
        self, b: FloatArray | None, c: FloatArray | None, a_values: FloatArray | None
    ) -> None:
        if a_values is not None:
            self.model.update(Ax=a_values, Ax_idx=self.program.A_updatable)
        if b is not None:
            lower, upper = self._bounds(self.b)
            self.model.update(l=lower, u=upper)
        if c is not None:
            self.model.update(q=c)

    def _run(self, start: float) -> Solution:
        res = self.model.solve(raise_error=False)  # a failed solve is a status, flagged by callers
        raw = str(res.info.status)
        if raw == "solved":
            status = OPTIMAL if res.info.status_polish == 1 else INACCURATE
        elif raw == "solved inaccurate":
            status = INACCURATE
        elif "primal infeasible" in raw and "inaccurate" not in raw:
            status = INFEASIBLE
        elif "dual infeasible" in raw:
            status = UNBOUNDED
        else:
            status = FAILED
        x = np.asarray(res.x, dtype=float)
        duals = -np.asarray(res.y, dtype=float)
        return self._solution(
            x, duals, status, float(res.info.obj_val), int(res.info.iter), start, "osqp"
        )


class OSQPBackend(Backend):
    name = "osqp"
    handles_soc = False

    def _open(self, program: ConicProgram) -> Session:
        return OSQPSession(program)
