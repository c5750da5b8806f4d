r"""The support function of the wrench set as a program: the cross-check of the closed forms.

.. math:: h_W(u) = \max\{u^\top M x : x \in \mathcal K,\ A_g\, g(x) \le b_g\}

(the only way for custom force sets). :class:`SupportProgram` is built once and re-solved by
updating the objective; it offers the same interface as
:class:`~graspopt.core._support_function.SupportOracle`, so the exact method can run on it. Every
answer is made rigorous (:mod:`._rigorous`) and checked (:mod:`graspopt.solvers._optimality`):
:meth:`SupportProgram.answer` gives a point of W, an upper bound on :math:`h_W(u)` and the check
of the solver's own answer, and the program counts the answers its check did not certify.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from ..core._arrays import FloatArray, numeric_array
from ..core._forcesets import ForceSet, as_force_set
from ..core._grasp import Grasp
from ..errors import InvalidGraspError, SolverError
from ..solvers import Backend, Cone, ConicProgram, Solution, get_backend
from ..solvers._base import INACCURATE, INFEASIBLE, OPTIMAL
from ..solvers._optimality import OptimalityCheck
from ._friction import friction_rows, merged
from ._rigorous import dual_bound, feasible_forces, variable_bounds
from ._variables import ForceVariables


def support_conic_program(grasp: Grasp, force_set: ForceSet) -> tuple[ConicProgram, ForceVariables]:
    """The support program: ``c = -M^T u`` is set per direction; the optimum is ``-h(u)``."""
    fv = ForceVariables.of(grasp)
    A_g, b_g = force_set.polyhedron(grasp.n_contacts)
    friction = friction_rows(grasp, fv)
    A = np.vstack([friction.A, A_g @ fv.normal])
    b = np.concatenate([np.zeros(friction.size), b_g])
    program = ConicProgram(
        np.zeros(fv.size),
        sp.csc_matrix(A),
        b,
        merged([*friction.cones, Cone("nonneg", A_g.shape[0])]),
    )
    return program, fv


def _check(solution: Solution, what: str) -> None:
    if solution.status not in (OPTIMAL, INACCURATE, INFEASIBLE):
        raise SolverError(
            f"{solution.solver} could not solve the {what}: status {solution.status!r}"
        )


@dataclass(frozen=True, eq=False)
class SupportAnswer:
    r"""One support program's answer, made rigorous (:mod:`._rigorous`) and checked.

    Attributes
    ----------
    point : ndarray, (p,)
        :math:`M x'`, the wrench of the solver's forces moved into the cones and the force set:
        a point of W, so :math:`u^\top` ``point`` :math:`\le h_W(u)`.
    bound : float
        An upper bound on :math:`h_W(u)` from the solver's multipliers.
    check : OptimalityCheck
        graspopt's check of the solver's own answer.
    """

    point: FloatArray
    bound: float
    check: OptimalityCheck


class SupportProgram:
    """:math:`h_W(u)` as a program, built once and re-solved by updating the objective."""

    def __init__(
        self, grasp: Grasp, norm: ForceSet | str = "l1", solver: str | Backend | None = None
    ):
        self.grasp = grasp
        self.force_set = as_force_set(norm)
        self.backend = get_backend(solver)
        self.program, self.variables = support_conic_program(grasp, self.force_set)
        self.session = self.backend.open(self.program)
        self.bounds = variable_bounds(grasp, self.variables, self.force_set)
        self.solves = 0
        """How many support programs this one has solved."""
        self.uncertified = 0
        """How many of those answers graspopt's check did not certify."""
        self.worst_check = 0.0
        """The largest residual of those checks (:attr:`OptimalityCheck.worst`)."""

    def solve(self, direction: ArrayLike) -> float:
        r""":math:`u^\top w^*` for one direction (not normalised): a value of W along u.

        It is at most :math:`h_W(u)`, and equal to it when the solver is exact (:meth:`answer`
        bounds it from above too).
        """
        u = self._direction(direction)
        return float(u @ self.point(u))

    def _direction(self, direction: ArrayLike) -> FloatArray:
        """``direction`` as a finite vector of the wrench space's dimension, or an error."""
        u = numeric_array(direction, "direction", max_size=self.wrench_dim).reshape(-1)
        if u.shape != (self.wrench_dim,) or not np.all(np.isfinite(u)):
            raise InvalidGraspError(
                f"direction must be a finite {self.wrench_dim}-vector (the wrench space of this "
                f"grasp), got shape {u.shape}"
            )
        return u

    def point(self, direction: ArrayLike) -> FloatArray:
        r"""A maximiser :math:`w^* = M x^*` of :math:`u^\top w` over W (a point of W)."""
        return self.answer(direction).point

    def answer(self, direction: ArrayLike) -> SupportAnswer:
        """The support program along ``direction``, solved, made rigorous and checked."""
        u = self._direction(direction)
        c = -(self.variables.wrench.T @ u)
        sol = self.session.solve(c=c)
        _check(sol, "support program")
        if sol.status != OPTIMAL and sol.status != INACCURATE:
            raise SolverError(
                f"{sol.solver}: the support program is infeasible, which it cannot be"
            )
        x = feasible_forces(self.grasp, self.variables, self.force_set, sol.x)
        self.solves += 1
        self.uncertified += not sol.certified
        self.worst_check = max(self.worst_check, sol.check.worst)
        return SupportAnswer(
            point=self.variables.wrench @ x,
            bound=dual_bound(self.program, c, sol.duals, self.bounds),
            check=sol.check,
        )

    def answers_checked(self) -> dict[str, float]:
        """How many answers were solved and certified, and the largest residual of their checks."""
        return {
            "solves": self.solves,
            "certified": self.solves - self.uncertified,
            "worst_residual": self.worst_check,
        }

    # the oracle interface of the exact method (see graspopt.core.SupportOracle)

    @property
    def wrench_dim(self) -> int:
        return self.grasp.wrench_dim

    @property
    def scale(self) -> float:
        return float(np.max(np.linalg.norm(self.variables.wrench, axis=0)))

    @property
    def sample_wrenches(self) -> FloatArray:
        """The wrenches of the program's force variables (their extent, for scales)."""
        return np.ascontiguousarray(self.variables.wrench.T)

    def support_point(self, direction: FloatArray) -> FloatArray:
        return self.point(direction)

    def support_points(self, directions: ArrayLike) -> FloatArray:
        return np.array([self.point(u) for u in np.atleast_2d(np.asarray(directions, dtype=float))])
