r"""The smallest contact forces that resist a given external wrench (the paper's set :math:`wA`).

The contact forces must balance the external wrench :math:`w`: :math:`M x = -w`, with every
force inside its friction cone. Among them, ``resist`` finds the one of least

* ``"l1"``: total normal force :math:`\sum_i g_i` — the gauge program of :math:`L_1` at
  :math:`d = -w`;
* ``"linf"``: largest normal force :math:`\max_i g_i` — the gauge program of :math:`L_\infty`;
* ``"l2"``: sum of squared contact forces :math:`\sum_i \|f_i\|^2`, a convex QP: on OSQP for
  pyramids (the certified proximal solve of :mod:`graspopt.solvers._osqp`), a conic QP on Clarabel
  for exact cones; ``solver="qpsolvers:NAME"`` hands the pyramid QP to any solver qpsolvers has.

:class:`ResistProgram` builds the program of one grasp once and re-solves it for every wrench (only
the right-hand side :math:`-w` changes; OSQP warm-starts from the previous wrench's solution);
:func:`resist` is one solve. A wrench that no admissible forces can balance gives
``feasible=False``, not an exception; a solver that fails raises :class:`~graspopt.SolverError`.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from ..core._arrays import FloatArray, check_option, numeric_array
from ..core._forcesets import L1, ForceSet, LInf
from ..core._grasp import Grasp, as_grasp
from ..errors import InvalidGraspError, SolverError, SolverNotFoundError
from ..solvers import Backend, Cone, ConicProgram, Session, get_backend
from ..solvers._base import INACCURATE, INFEASIBLE, OPTIMAL
from ._friction import friction_rows, merged
from ._variables import ForceVariables

RESIST_NORMS = ("l1", "linf", "l2")


@dataclass(frozen=True, eq=False)
class ResistResult:
    """Contact forces that resist an external wrench.

    Attributes
    ----------
    forces : ndarray, (n, d)
        Contact forces in the world frame (NaN when infeasible); their wrench is ``-wrench``.
    torsion : ndarray or None, (n,)
        Torsional moments of soft contacts.
    normal_forces : ndarray, (n,)
    magnitude : float
        The norm reached (``inf`` when infeasible).
    feasible : bool
    """

    wrench: FloatArray
    norm: str
    forces: FloatArray
    torsion: FloatArray | None
    normal_forces: FloatArray
    magnitude: float
    feasible: bool
    status: str
    solver: str
    iterations: int
    seconds: float
    primal_residual: float

    def __repr__(self) -> str:
        return (
            f"ResistResult(feasible={self.feasible}, norm={self.norm!r}, "
            f"magnitude={self.magnitude:.6g}, contacts={self.forces.shape[0]}, "
            f"solver={self.solver!r}, status={self.status!r})"
        )


def gauge_conic_program(grasp: Grasp, force_set: ForceSet) -> tuple[ConicProgram, ForceVariables]:
    r"""The gauge program :math:`\rho(d)` with variables ``(x, s)``; rows ``0..p-1`` hold ``d``."""
    fv = ForceVariables.of(grasp)
    A_g, b_g = force_set.polyhedron(grasp.n_contacts)
    p = fv.wrench.shape[0]
    friction = friction_rows(grasp, fv)
    rows = [np.hstack([fv.wrench, np.zeros((p, 1))])]
    rows.append(np.hstack([friction.A, np.zeros((friction.size, 1))]))
    rows += [
        np.hstack([A_g @ fv.normal, -b_g[:, None]]),
        np.hstack([np.zeros((1, fv.size)), [[-1.0]]]),
    ]
    b = np.zeros(p + friction.size + A_g.shape[0] + 1)
    all_cones = [Cone("zero", p), *friction.cones, Cone("nonneg", A_g.shape[0] + 1)]
    c = np.zeros(fv.size + 1)
    c[-1] = 1.0
    program = ConicProgram(c, sp.csc_matrix(np.vstack(rows)), b, merged(all_cones))
    return program, fv


def _world_forces(grasp: Grasp, local: FloatArray) -> FloatArray:
    frame = np.concatenate([grasp.normals[:, None, :], grasp.tangents], axis=1)  # (n, d, d)
    k_force = min(local.shape[1], grasp.dim)
    return np.einsum("ik,ikd->id", local[:, :k_force], frame[:, :k_force, :])


def l2_conic_program(grasp: Grasp, fv: ForceVariables) -> ConicProgram:
    r"""The least-squares program: :math:`\min \|L x\|^2` s.t. :math:`M x = -w`.

    L is the force components of every contact; the constraint is in rows ``0..p-1`` (``b``
    holds :math:`-w`, zero here).
    """
    k_force = 1 if grasp.contact == "frictionless" else grasp.dim
    select = np.kron(np.eye(fv.n), np.eye(fv.k)[:k_force])  # force components of local coords
    L = select @ fv.local
    P = sp.csc_matrix(2.0 * L.T @ L)
    friction = friction_rows(grasp, fv)
    A = sp.csc_matrix(np.vstack([fv.wrench, friction.A]))
    b = np.zeros(fv.wrench.shape[0] + friction.size)
    return ConicProgram(
        np.zeros(fv.size), A, b, merged([Cone("zero", fv.wrench.shape[0]), *friction.cones]), P
    )


QPSOLVERS_PREFIX = "qpsolvers:"
"""``solver="qpsolvers:NAME"`` solves the ``"l2"`` program of a pyramid grasp with qpsolvers."""


QPSOLVERS_OPTIONS: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True},
}
"""Settings handed to a qpsolvers solver (OSQP's default tolerance, 1e-3, is far too loose)."""


def _solve_l2_qpsolvers(program: ConicProgram, solver: str) -> FloatArray | None:
    """The minimiser from qpsolvers' ``solver``, or ``None`` when it finds none."""
    import qpsolvers

    if solver not in qpsolvers.available_solvers:
        raise SolverNotFoundError(
            f"qpsolvers has no solver {solver!r}; installed: {', '.join(qpsolvers.available_solvers)}"
        )
    zero, nonneg = program.rows("zero"), program.rows("nonneg")
    problem = qpsolvers.Problem(
        program.P,
        program.c,
        G=program.A[nonneg],
        h=program.b[nonneg],
        A=program.A[zero],
        b=program.b[zero],
    )
    options = QPSOLVERS_OPTIONS.get(solver, {})
    with warnings.catch_warnings():  # an infeasible wrench is a result here, not a warning
        warnings.simplefilter("ignore", UserWarning)
        warnings.simplefilter("ignore", PendingDeprecationWarning)  # (OSQP's, of its own API)
        try:
            solution = qpsolvers.solve_problem(problem, solver=solver, **options)
        except Exception as exc:  # each QP solver raises its own error types
            raise SolverError(
                f"qpsolvers:{solver} failed on the least-squares resist program: "
                f"{type(exc).__name__}: {exc}"
            ) from exc
    return solution.x if solution.found else None


def default_resist_solver(grasp: Grasp, norm: str) -> str | None:
    """OSQP for the least-squares QP of pyramids, Clarabel (the default backend) otherwise."""
    return "osqp" if norm == "l2" and grasp.is_polyhedral else None


class ResistProgram:
    """The resist program of one grasp, built once and re-solved for every external wrench.

    Parameters
    ----------
    grasp : Grasp
    norm : {"l1", "linf", "l2"}
    solver : str or Backend, optional
        A backend (:func:`graspopt.available_solvers`); default ``"osqp"`` for ``"l2"`` with
        pyramids, ``"clarabel"`` otherwise. ``"qpsolvers:NAME"`` hands the ``"l2"`` QP of a
        pyramid grasp to qpsolvers' solver NAME.

    Examples
    --------
    >>> from graspopt import Grasp, wrench_from
    >>> program = ResistProgram(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5), "l2")
    >>> [round(program.solve(wrench_from([0, -s], 0.0)).magnitude, 6) for s in (1.0, 2.0)]
    [1.581139, 3.162278]
    """

    def __init__(self, grasp: Grasp, norm: str = "l1", solver: str | Backend | None = None):
        grasp = as_grasp(grasp)
        check_option("norm", norm, RESIST_NORMS)
        self.grasp, self.norm = grasp, norm
        if norm == "l2":
            self.variables = ForceVariables.of(grasp)
            self.program = l2_conic_program(grasp, self.variables)
        else:
            self.program, self.variables = gauge_conic_program(
                grasp, L1() if norm == "l1" else LInf()
            )
        name = default_resist_solver(grasp, norm) if solver is None else solver
        self.qpsolver: str | None = None
        self.session: Session | None = None
        if isinstance(name, str) and name.lower().startswith(QPSOLVERS_PREFIX):
            if norm != "l2" or not grasp.is_polyhedral:
                raise SolverNotFoundError(
                    f"solver {name!r}: qpsolvers solves the 'l2' program of pyramid grasps only"
                )
            self.qpsolver = name[len(QPSOLVERS_PREFIX) :]
        else:
            self.session = get_backend(name).open(self.program)

    def solve(self, wrench: ArrayLike) -> ResistResult:
        """The least forces that balance ``wrench``.

        ``wrench`` is in graspopt's convention (see :func:`graspopt.wrench_from`).
        """
        start = time.perf_counter()
        p = self.grasp.wrench_dim
        w = numeric_array(wrench, "wrench", max_size=p).reshape(-1)
        if w.shape != (p,) or not np.all(np.isfinite(w)):
            raise InvalidGraspError(f"wrench must be a finite {p}-vector, got {w.tolist()}")
        # Every norm's least forces are positively homogeneous in the wrench: solve for the unit
        # wrench w / s (s its largest entry, a power of two so the scaling is exact) and scale
        # back, so that 1e300 and 1e-300 wrenches meet the solvers at the scale they are tuned for.
        peak = float(np.max(np.abs(w)))
        scale = (
            math.ldexp(1.0, math.frexp(peak)[1] - 1) if peak > 0 else 1.0
        )  # peak/scale in [1, 2)
        b = self.program.b.copy()
        b[:p] = -w / scale
        if self.qpsolver is not None:
            x = _solve_l2_qpsolvers(replace(self.program, b=b), self.qpsolver)
            status = OPTIMAL if x is not None else INFEASIBLE
            solver_name, iterations = QPSOLVERS_PREFIX + self.qpsolver, 0
        else:
            assert self.session is not None
            sol = self.session.solve(b=b)
            if sol.status not in (OPTIMAL, INACCURATE, INFEASIBLE):
                raise SolverError(f"{sol.solver} could not solve the resist program: {sol.status}")
            x = sol.x if sol.status != INFEASIBLE else None
            status, solver_name, iterations = sol.status, sol.solver, sol.iterations
        if x is None:
            return self._infeasible(w, status, solver_name, iterations, start)
        if self.norm == "l2":
            assert self.program.P is not None
            forces, magnitude = x, float(np.sqrt(max(0.0, 0.5 * x @ (self.program.P @ x))))
        else:
            forces, magnitude = x[:-1], float(x[-1])
        with np.errstate(over="ignore"):  # (checked next, with a message that says what to do)
            forces, magnitude = forces * scale, magnitude * scale
        if not (math.isfinite(magnitude) and np.all(np.isfinite(forces))):
            raise InvalidGraspError(
                "the contact forces that resist this wrench overflow a float; give a smaller wrench"
            )
        fv = self.variables
        local = (fv.local @ forces).reshape(fv.n, fv.k)
        return ResistResult(
            wrench=w,
            norm=self.norm,
            forces=_world_forces(self.grasp, local),
            torsion=local[:, 3].copy() if fv.k == 4 else None,
            normal_forces=local[:, 0].copy(),
            magnitude=magnitude,
            feasible=True,
            status=status,
            solver=solver_name,
            iterations=iterations,
            seconds=time.perf_counter() - start,
            primal_residual=float(np.max(np.abs(fv.wrench @ forces + w))),
        )

    def _infeasible(
        self, w: FloatArray, status: str, solver: str, iterations: int, start: float
    ) -> ResistResult:
        n = self.grasp.n_contacts
        return ResistResult(
            wrench=w,
            norm=self.norm,
            forces=np.full((n, self.grasp.dim), np.nan),
            torsion=None,
            normal_forces=np.full(n, np.nan),
            magnitude=np.inf,
            feasible=False,
            status=status,
            solver=solver,
            iterations=iterations,
            seconds=time.perf_counter() - start,
            primal_residual=float("nan"),
        )


def resist(
    grasp: Grasp, wrench: ArrayLike, norm: str = "l1", solver: str | None = None
) -> ResistResult:
    """The smallest admissible contact forces whose wrench balances ``wrench``.

    One solve of :class:`ResistProgram` (build that once to resist many wrenches).

    Parameters
    ----------
    grasp : Grasp
    wrench : array_like, (p,)
        The external wrench, in graspopt's convention (see :func:`graspopt.wrench_from`).
    norm : {"l1", "linf", "l2"}
    solver : str, optional
        A backend name (default ``"osqp"`` for ``"l2"`` with pyramids, ``"clarabel"`` otherwise),
        or ``"qpsolvers:NAME"`` for the ``"l2"`` QP of pyramids.

    Raises
    ------
    SolverError
        If the solver gives no usable answer (an infeasible wrench is ``feasible=False``).

    Examples
    --------
    >>> from graspopt import Grasp, wrench_from
    >>> g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    >>> r = resist(g, wrench_from([0, -1.0], 0.0), "l1")
    >>> r.feasible, round(r.magnitude, 6)
    (True, 2.0)
    """
    return ResistProgram(grasp, norm, solver).solve(wrench)
