r"""The common interface of the solver backends.

Every program graspopt solves is written once, in the standard conic form of Clarabel,

.. math::

    \min_x\ \tfrac12 x^\top P x + c^\top x \quad\text{s.t.}\quad A x + s = b,\ s \in K,
    \qquad K = \{0\}^{z} \times \mathbb{R}_+^{l} \times \mathcal{Q}^{q_1} \times \dots,

and each backend translates it. A :class:`Session` is the program set up once; it is re-solved
for new data ``b`` or ``c`` without being rebuilt (Clarabel ``update``, OSQP ``update``, cvxpy DPP
parameters). Dual values are reported in one convention for all backends: ``duals[r]`` is the
sensitivity :math:`\partial(\text{optimal value})/\partial b_r`.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray, IntArray
from ..errors import SolverError
from ._optimality import UNCHECKED, OptimalityCheck, check_optimality

ConeKind = Literal["zero", "nonneg", "soc"]

OPTIMAL = "optimal"
INACCURATE = "inaccurate"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
FAILED = "failed"


@dataclass(frozen=True)
class Cone:
    """One block of :math:`K`: ``"zero"`` (equalities), ``"nonneg"`` or ``"soc"`` (a Lorentz cone)."""

    kind: ConeKind
    dim: int


@dataclass(frozen=True, eq=False)
class ConicProgram:
    """A program in standard conic form; checks its shapes when built."""

    c: FloatArray
    A: sp.csc_matrix
    b: FloatArray
    cones: tuple[Cone, ...]
    P: sp.csc_matrix | None = None
    A_updatable: IntArray | None = None
    """Indices into ``A.data`` (CSC order) that :meth:`Session.solve` may change."""

    def __post_init__(self) -> None:
        rows, cols = self.A.shape
        if self.c.shape != (cols,) or self.b.shape != (rows,):
            raise ValueError(f"c {self.c.shape}, A {self.A.shape}, b {self.b.shape} do not match")
        if sum(cone.dim for cone in self.cones) != rows:
            raise ValueError("cone dimensions do not add up to the rows of A")
        if self.P is not None and self.P.shape != (cols, cols):
            raise ValueError(f"P has shape {self.P.shape}, expected {(cols, cols)}")

    @property
    def n_variables(self) -> int:
        return int(self.A.shape[1])

    @property
    def has_soc(self) -> bool:
        """True when the program has second-order cones (it is not an LP or QP)."""
        return any(cone.kind == "soc" for cone in self.cones)

    def rows(self, kind: ConeKind) -> IntArray:
        """Indices of the rows that belong to cones of ``kind``."""
        out, start = [], 0
        for cone in self.cones:
            if cone.kind == kind:
                out.append(np.arange(start, start + cone.dim, dtype=np.int64))
            start += cone.dim
        return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)


@dataclass(frozen=True, eq=False)
class Solution:
    """What a backend returns from one solve, with graspopt's own check of it."""

    x: FloatArray
    duals: FloatArray
    status: str
    objective: float
    iterations: int
    seconds: float
    primal_residual: float
    solver: str
    check: OptimalityCheck = UNCHECKED

    @property
    def ok(self) -> bool:
        return self.status == OPTIMAL

    @property
    def certified(self) -> bool:
        """Whether graspopt's own check certifies the answer (:class:`.OptimalityCheck`)."""
        return self.check.certified


class Session(ABC):
    """A program set up once in a backend, solvable repeatedly with new ``b`` and/or ``c``.

    Subclasses keep the current data in ``program``, ``A`` and ``b``.
    """

    program: ConicProgram
    A: sp.csc_matrix
    b: FloatArray
    current_c: FloatArray
    """The objective of the last solve (``program.c`` until a solve replaces it)."""

    def _solution(
        self,
        x: FloatArray,
        duals: FloatArray,
        status: str,
        objective: float,
        iterations: int,
        start: float,
        solver: str,
    ) -> Solution:
        """The :class:`Solution` of a solve that began at ``start``, checked when usable.

        An answer is ``"optimal"`` when graspopt's check certifies it and ``"inaccurate"`` when
        it does not, whatever the solver called it (:mod:`._optimality`).
        """
        usable = status in (OPTIMAL, INACCURATE)
        c = getattr(self, "current_c", self.program.c)
        check = check_optimality(self.program, x, duals, self.b, c, self.A) if usable else None
        if check is not None:
            status = OPTIMAL if check.certified else INACCURATE
        return Solution(
            x=x,
            duals=duals,
            status=status,
            objective=objective if usable else float("nan"),
            iterations=iterations,
            seconds=time.perf_counter() - start,
            primal_residual=residual(self.program, x, self.b, self.A) if usable else float("nan"),
            solver=solver,
            check=UNCHECKED if check is None else check,
        )

    def solve(
        self,
        *,
        b: FloatArray | None = None,
        c: FloatArray | None = None,
        a_values: FloatArray | None = None,
    ) -> Solution:
        """Solve, after replacing the data given.

        ``a_values`` are new values of the entries ``program.A_updatable`` of ``A.data``.
        """
        start = time.perf_counter()
        if a_values is not None:
            a_values = np.asarray(a_values, dtype=float)
            self.A = updated_matrix(self.program, a_values)
        if b is not None:
            self.b = np.asarray(b, dtype=float)
        if c is not None:
            c = np.asarray(c, dtype=float)
            self.current_c = c
        self._update(b, c, a_values)
        return self._run(start)

    @abstractmethod
    def _update(
        self, b: FloatArray | None, c: FloatArray | None, a_values: FloatArray | None
    ) -> None:
        """Hand the backend the new data (``self.b`` and ``self.A`` are already current)."""

    @abstractmethod
    def _run(self, start: float) -> Solution:
        """Solve and return the :class:`Solution` (see :meth:`_solution`)."""


class Backend(ABC):
    """A solver backend: knows its name, which cones it handles, and how to open a session."""

    name: str
    handles_soc: bool = False

    @property
    def tolerances(self) -> dict[str, float]:
        """The tolerances graspopt passes to the solver, by the solver's own names.

        Empty when it passes none (the solver's defaults).
        """
        return {}

    def open(self, program: ConicProgram) -> Session:
        """Set ``program`` up for repeated solves."""
        if program.has_soc and not self.handles_soc:
            raise SolverError(
                f"solver {self.name!r} handles linear and quadratic programs only, not the "
                "second-order cones of cone='exact'; use solver='clarabel' or 'cvxpy', or cone='pyramid'"
            )
        return self._open(program)

    @abstractmethod
    def _open(self, program: ConicProgram) -> Session: ...


def updated_matrix(program: ConicProgram, a_values: FloatArray | None) -> sp.csc_matrix:
    """``program.A`` with the updatable entries set to ``a_values`` (``A`` itself if ``None``)."""
    if a_values is None:
        return program.A
    if program.A_updatable is None:
        raise ValueError("this program has no updatable entries of A")
    data = program.A.data.copy()
    data[program.A_updatable] = a_values
    return sp.csc_matrix((data, program.A.indices, program.A.indptr), shape=program.A.shape)


def residual(
    program: ConicProgram, x: FloatArray, b: FloatArray, A: sp.csc_matrix | None = None
) -> float:
    """Largest violation of the equality and inequality rows at ``x`` (cones ignored)."""
    r = b - (program.A if A is None else A) @ x
    zero, nonneg = program.rows("zero"), program.rows("nonneg")
    worst = 0.0
    if zero.size:
        worst = max(worst, float(np.max(np.abs(r[zero]))))
    if nonneg.size:
        worst = max(worst, float(np.max(-r[nonneg], initial=0.0)))
    return worst
