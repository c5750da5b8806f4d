"""Clarabel through its direct API: LPs, QPs and SOCPs, with data updates between solves."""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray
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

_STATUS = {
    "Solved": OPTIMAL,
    "AlmostSolved": INACCURATE,
    "PrimalInfeasible": INFEASIBLE,
    "AlmostPrimalInfeasible": INFEASIBLE,
    "DualInfeasible": UNBOUNDED,
    "AlmostDualInfeasible": UNBOUNDED,
}

TOLERANCES = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}
"""Tighter than Clarabel's defaults (1e-8): the exact method's bracket with a solver is only as narrow as
its answers are accurate (:mod:`graspopt.programs._rigorous`), and deciding force closure takes an
error below the tolerance of 1e-10 (at 1e-10, 117 of 180 ``spatial-4x8`` runs stopped
``"solver_limited"``; at 1e-12, 14, in the same time)."""


def _cone(kind: str, dim: int) -> object:
    if kind == "zero":
        return clarabel.ZeroConeT(dim)
    if kind == "nonneg":
        return clarabel.NonnegativeConeT(dim)
    return clarabel.SecondOrderConeT(dim)


class ClarabelSession(Session):
    def __init__(self, program: ConicProgram) -> None:
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.presolve_enable = False  # keeps every row, so b and c can be updated in place
        for key, value in TOLERANCES.items():
            setattr(settings, key, value)
        self.program = program
        self.b = program.b.copy()
        self.A = program.A
        P = program.P if program.P is not None else sp.csc_matrix((program.n_variables,) * 2)
        self.solver = clarabel.DefaultSolver(
            sp.triu(P, format="csc"),
            program.c,
            program.A,
            self.b,
            [_cone(c.kind, c.dim) for c in program.cones],
            settings,
        )

    def _update(
        self, b: FloatArray | None, c: FloatArray | None, a_values: FloatArray | None
    ) -> None:
        data: dict[str, object] = {key: v for key, v in (("b", b), ("q", c)) if v is not None}
        if a_values is not None:
            data["A"] = (self.program.A_updatable, a_values)
        if data:
            self.solver.update(**data)

    def _run(self, start: float) -> Solution:
        sol = self.solver.solve()
        status = _STATUS.get(str(sol.status), FAILED)
        x = np.asarray(sol.x)
        return self._solution(
            x,
            -np.asarray(sol.z),
            status,
            float(sol.obj_val),
            int(sol.iterations),
            start,
            "clarabel",
        )


class ClarabelBackend(Backend):
    name = "clarabel"
    handles_soc = True

    @property
    def tolerances(self) -> dict[str, float]:
        return dict(TOLERANCES)

    def _open(self, program: ConicProgram) -> Session:
        return ClarabelSession(program)
