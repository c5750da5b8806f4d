r"""The quality measures as linear and conic programs.

Variables are the contact forces: generator weights :math:`\alpha \ge 0` for polyhedral cones
(:math:`n m` of them, normal force :math:`g_i = \sum_j \alpha_{ij}`), local forces
:math:`x_i = (f_n, f_t[, \tau_n])` with :math:`\|f_t\| \le \mu_i f_n` (and
:math:`|\tau_n| \le \gamma_i f_n`) for exact cones. :math:`M` maps them to a wrench.

Local quality along a direction d (the paper's LQ):

.. math::

    LQ(d) = \max_{x, t}\ t \quad\text{s.t.}\quad M x = t\, d,\quad x \in \mathcal K,\quad
    A_g\, g(x) \le b_g .

The direction enters only the column of t, so the program is built once per grasp and re-solved
by updating those p entries of the constraint matrix. Its dual is
:math:`LQ(d) = \min\{h_W(v) : v^\top d = 1\}`: the multiplier v of :math:`M x = t d` gives the
supporting hyperplane at the boundary point :math:`LQ(d)\, d`, with unit normal
:math:`u = v/\|v\|` and :math:`h_W(u) = LQ(d)/\|v\|`. (The feasible set is bounded, which
first-order solvers such as OSQP need; the equivalent gauge form
:math:`\min\{s : M x = d,\ A_g g \le s b_g\}`, with d on the right-hand side, is used by
:func:`graspopt.resist`.)

Support function as a program (the cross-check of the closed forms, and the only way for custom
force sets): :math:`h_W(u) = \max\{u^\top M x : x \in \mathcal K,\ A_g g(x) \le b_g\}`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from .contacts import FloatArray
from .errors import InvalidGraspError, SolverError
from .forcesets import ForceSet, as_force_set
from .grasp import Grasp
from .solvers import Backend, Cone, ConicProgram, Session, Solution, get_backend
from .solvers.base import INACCURATE, INFEASIBLE, OPTIMAL
from .wrench import contact_wrench_basis


@dataclass(frozen=True, eq=False)
class ForceVariables:
    """How the contact-force variables are laid out, and what they map to.

    ``wrench`` (p x N) maps the variables to a wrench, ``normal`` (n x N) to the normal forces,
    ``local`` (n*k x N) to the local force coordinates of every contact.
    """

    wrench: FloatArray
    normal: FloatArray
    local: FloatArray
    polyhedral: bool
    n: int
    k: int

    @classmethod
    def of(cls, grasp: Grasp) -> ForceVariables:
        basis = contact_wrench_basis(grasp)  # (n, p, k)
        n, _, k = basis.shape
        if grasp.is_polyhedral:
            gens = grasp.local_generators  # (n, k, m)
            m = gens.shape[2]
            local = sp.block_diag(list(gens)).toarray()  # (n k, n m)
            normal: FloatArray = np.kron(np.eye(n), np.ones((1, m))).astype(float)
        else:
            local = np.eye(n * k)
            normal = np.kron(np.eye(n), np.eye(1, k)).astype(float)
        wrench = np.asarray(np.hstack(list(basis)) @ local, dtype=float)
        return cls(wrench, normal, local, grasp.is_polyhedral, n, k)

    @property
    def size(self) -> int:
        return int(self.wrench.shape[1])


def _cone_rows(
    grasp: Grasp, fv: ForceVariables
) -> tuple[list[FloatArray], list[FloatArray], list[Cone]]:
    """Rows ``-(A x) in K`` of the friction-cone constraints (``b = 0``), as matrix blocks and cones."""
    if fv.polyhedral:
        return [-np.eye(fv.size)], [np.zeros(fv.size)], [Cone("nonneg", fv.size)]
    n, k = fv.n, fv.k
    blocks = [-fv.normal]  # f_n >= 0 (the SOC alone does not imply it when mu = 0)
    cones = [Cone("nonneg", n)]
    if k == 4:
        assert grasp.torsion is not None
        tau = np.kron(np.eye(n), np.eye(1, k, 3))
        gam = grasp.torsion[:, None] * fv.normal
        blocks += [tau - gam, -tau - gam]
        cones += [Cone("nonneg", 2 * n)]
    for i in range(n):
        rows = np.zeros((3, fv.size))
        rows[0, i * k] = -grasp.mu[i]
        rows[1, i * k + 1] = -1.0
        rows[2, i * k + 2] = -1.0
        blocks.append(rows)
        cones.append(Cone("soc", 3))
    return blocks, [np.zeros(b.shape[0]) for b in blocks], cones


def gauge_program(grasp: Grasp, force_set: ForceSet) -> tuple[ConicProgram, ForceVariables]:
    """The gauge program :math:`\\rho(d)` with variables ``(x, s)``; rows ``0..p-1`` hold ``d``."""
    fv = ForceVariables.of(grasp)
    A_g, b_g = force_set.polyhedron(grasp.n_contacts)
    p = fv.wrench.shape[0]
    blocks, rhs, cones = _cone_rows(grasp, fv)
    rows = [np.hstack([fv.wrench, np.zeros((p, 1))])]
    rows += [np.hstack([b, np.zeros((b.shape[0], 1))]) for b in blocks]
    rows += [
        np.hstack([A_g @ fv.normal, -b_g[:, None]]),
        np.hstack([np.zeros((1, fv.size)), [[-1.0]]]),
    ]
    b = np.concatenate([np.zeros(p), *rhs, np.zeros(A_g.shape[0] + 1)])
    all_cones = [Cone("zero", p), *cones, Cone("nonneg", A_g.shape[0] + 1)]
    c = np.zeros(fv.size + 1)
    c[-1] = 1.0
    program = ConicProgram(c, sp.csc_matrix(np.vstack(rows)), b, _merge(all_cones))
    return program, fv


def direction_program(grasp: Grasp, force_set: ForceSet) -> tuple[ConicProgram, ForceVariables]:
    """The LQ program with variables ``(x, t)``; ``A_updatable`` is the column of t (rows 0..p-1)."""
    fv = ForceVariables.of(grasp)
    A_g, b_g = force_set.polyhedron(grasp.n_contacts)
    p = fv.wrench.shape[0]
    blocks, rhs, cones = _cone_rows(grasp, fv)
    rows = [
        np.hstack([fv.wrench, -np.ones((p, 1))])
    ]  # placeholder d = (1, ..., 1) keeps the pattern
    rows += [np.hstack([blk, np.zeros((blk.shape[0], 1))]) for blk in [*blocks, A_g @ fv.normal]]
    A = sp.csc_matrix(np.vstack(rows))
    column = np.arange(A.indptr[fv.size], A.indptr[fv.size + 1])
    assert column.size == p
    b = np.concatenate([np.zeros(p), *rhs, b_g])
    c = np.zeros(fv.size + 1)
    c[-1] = -1.0
    cones_all = _merge([Cone("zero", p), *cones, Cone("nonneg", A_g.shape[0])])
    return ConicProgram(c, A, b, cones_all, A_updatable=column), fv


def support_program(grasp: Grasp, force_set: ForceSet) -> tuple[ConicProgram, ForceVariables]:
    """The support program: ``c = -M^T u`` is set per direction; the optimum is ``-h(u)``."""
    fv = ForceVariables.of(grasp)
    A_g, b_g = force_set.polyhedron(grasp.n_contacts)
    blocks, rhs, cones = _cone_rows(grasp, fv)
    A = np.vstack([*blocks, A_g @ fv.normal])
    b = np.concatenate([*rhs, b_g])
    program = ConicProgram(
        np.zeros(fv.size), sp.csc_matrix(A), b, _merge([*cones, Cone("nonneg", A_g.shape[0])])
    )
    return program, fv


def _merge(cones: list[Cone]) -> tuple[Cone, ...]:
    """Join consecutive non-negative blocks (fewer, larger cones for the backends)."""
    out: list[Cone] = []
    for cone in cones:
        if out and cone.kind == "nonneg" and out[-1].kind == "nonneg":
            out[-1] = Cone("nonneg", out[-1].dim + cone.dim)
        elif cone.dim > 0:
            out.append(cone)
    return tuple(out)


def _check(solution: Solution, what: str) -> None:
    if solution.status not in (OPTIMAL, INACCURATE, INFEASIBLE):
        raise SolverError(
            f"{solution.solver} could not solve the {what}: status {solution.status!r}"
        )


def failed(solution: Solution) -> bool:
    """True when a solve gave no usable answer (the caller flags or raises)."""
    return solution.status not in (OPTIMAL, INACCURATE)


@dataclass(frozen=True, eq=False)
class DirectionResult:
    """The local quality along one direction and the forces that reach it.

    Attributes
    ----------
    direction : ndarray, (p,)
        The unit direction d.
    value : float
        :math:`LQ(d) = \\max\\{t : t d \\in W\\}` (0 if d is outside the cone of W).
    local_forces : ndarray, (n, k)
        Contact forces in local coordinates at the boundary point :math:`t d`.
    normal_forces : ndarray, (n,)
        Their normal components g.
    support_normal : ndarray or None
        Unit normal u of a supporting hyperplane of W at :math:`t d` (from the dual).
    support_value : float
        :math:`h_W(u)`, an upper bound on Q no larger than ``value``.
    """

    direction: FloatArray
    value: float
    local_forces: FloatArray
    normal_forces: FloatArray
    support_normal: FloatArray | None
    support_value: float
    status: str
    solver: str
    iterations: int
    seconds: float
    primal_residual: float


class DirectionProgram:
    """The LQ program of one grasp, built once and re-solved for every direction.

    Parameters
    ----------
    grasp : Grasp
    norm : {"l1", "linf"} or ForceSet
    solver : str or Backend, optional
        A name from :func:`graspopt.available_solvers` (default ``"clarabel"``).

    Examples
    --------
    >>> from graspopt import Grasp
    >>> prog = DirectionProgram(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5), "l1")
    >>> round(prog.solve([0, 0, 1]).value, 6)
    0.5
    """

    def __init__(
        self, grasp: Grasp, norm: ForceSet | str = "l1", solver: str | Backend | None = None
    ):
        self.grasp = grasp
        self.force_set = as_force_set(norm)
        self.backend = get_backend(solver)
        self.program, self.variables = direction_program(grasp, self.force_set)
        self.session: Session = self.backend.open(self.program)

    def solve(self, direction: ArrayLike) -> DirectionResult:
        """LQ along ``direction`` (normalised here)."""
        d = np.asarray(direction, dtype=float).reshape(-1)
        p = self.grasp.wrench_dim
        if d.shape != (p,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
            raise InvalidGraspError(
                f"direction must be a non-zero finite {p}-vector, got {d.tolist()}"
            )
        d = d / np.linalg.norm(d)
        sol = self.session.solve(a_values=-d)
        fv = self.variables
        n, k = fv.n, fv.k
        if failed(sol):
            nan = np.full((n, k), np.nan)
            return DirectionResult(
                d,
                float("nan"),
                nan,
                np.full(n, np.nan),
                None,
                float("nan"),
                sol.status,
                sol.solver,
                sol.iterations,
                sol.seconds,
                float("nan"),
            )
        t = max(0.0, float(sol.x[-1]))
        x = sol.x[:-1]
        v = sol.duals[:p]
        v = v * np.sign(v @ d) if v @ d != 0 else v
        norm_v = float(np.linalg.norm(v))
        return DirectionResult(
            direction=d,
            value=t,
            local_forces=(fv.local @ x).reshape(n, k),
            normal_forces=fv.normal @ x,
            support_normal=v / norm_v if norm_v > 0 and t > 0 else None,
            support_value=t / norm_v if norm_v > 0 else float("inf"),
            status=sol.status,
            solver=sol.solver,
            iterations=sol.iterations,
            seconds=sol.seconds,
            primal_residual=sol.primal_residual,
        )


class SupportProgram:
    """:math:`h_W(u)` as a program, built once and re-solved by updating the objective."""

    def __init__(
        self, grasp: Grasp, norm: ForceSet | str = "l1", solver: str | Backend | None = None
    ):
        self.grasp = grasp
        self.backend = get_backend(solver)
        self.program, self.variables = support_program(grasp, as_force_set(norm))
        self.session = self.backend.open(self.program)

    def solve(self, direction: ArrayLike) -> float:
        """:math:`h_W(u)` for one direction (not normalised)."""
        u = np.asarray(direction, dtype=float).reshape(-1)
        return float(u @ self.point(u))

    def point(self, direction: ArrayLike) -> FloatArray:
        """A maximiser :math:`w^* = M x^*` of :math:`u^\\top w` over W."""
        u = np.asarray(direction, dtype=float).reshape(-1)
        sol = self.session.solve(c=-(self.variables.wrench.T @ u))
        _check(sol, "support program")
        if sol.status != OPTIMAL and sol.status != INACCURATE:
            raise SolverError(
                f"{sol.solver}: the support program is infeasible, which it cannot be"
            )
        return self.variables.wrench @ sol.x

    # the oracle interface of the exact method (see graspopt.support.SupportOracle)

    @property
    def wrench_dim(self) -> int:
        return self.grasp.wrench_dim

    @property
    def scale(self) -> float:
        return float(np.max(np.linalg.norm(self.variables.wrench, axis=0)))

    def support_point(self, direction: FloatArray) -> FloatArray:
        return self.point(direction)

    def support_points(self, directions: ArrayLike) -> FloatArray:
        return np.array([self.point(u) for u in np.atleast_2d(np.asarray(directions, dtype=float))])


def local_quality(
    grasp: Grasp, direction: ArrayLike, norm: ForceSet | str = "l1", solver: str | None = None
) -> DirectionResult:
    """The paper's LQ along one direction (see :class:`DirectionProgram` to re-solve many).

    Raises
    ------
    SolverError
        If the solver gives no usable answer.
    """
    result = DirectionProgram(grasp, norm, solver).solve(direction)
    if not np.isfinite(result.value):
        raise SolverError(f"{result.solver} could not solve the direction program: {result.status}")
    return result
