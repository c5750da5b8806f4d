r"""The smallest contact forces that resist a given external wrench (the paper's set :math:`wA`).

The contact forces must balance the external wrench :math:`w`: :math:`M x = -w`, with every
force inside its friction cone. Among them, ``resist`` finds the one of least

* ``"l1"``: total normal force :math:`\sum_i g_i` — the gauge program of :math:`L_1` at
  :math:`d = -w`;
* ``"linf"``: largest normal force :math:`\max_i g_i` — the gauge program of :math:`L_\infty`;
* ``"l2"``: sum of squared contact forces :math:`\sum_i \|f_i\|^2`, a QP solved through qpsolvers
  (OSQP by default) for pyramids, and a conic QP with Clarabel for exact cones.

A wrench that no admissible forces can balance gives ``feasible=False``, not an exception.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from ..core.arrays import FloatArray, check_option, numeric_array
from ..core.forcesets import L1, ForceSet, LInf
from ..core.grasp import Grasp, as_grasp
from ..errors import InvalidGraspError, SolverError, SolverNotFoundError
from ..solvers import Cone, ConicProgram, get_backend
from ..solvers.base import INACCURATE, INFEASIBLE, OPTIMAL
from .friction import friction_rows, merged
from .variables import ForceVariables

RESIST_NORMS = ("l1", "linf", "l2")
DEFAULT_QP_SOLVER = "osqp"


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
    """The gauge program :math:`\\rho(d)` with variables ``(x, s)``; rows ``0..p-1`` hold ``d``."""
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


def _l2_program(grasp: Grasp, fv: ForceVariables, wrench: FloatArray) -> ConicProgram:
    k_force = 1 if grasp.contact == "frictionless" else grasp.dim
    select = np.kron(np.eye(fv.n), np.eye(fv.k)[:k_force])  # force components of local coords
    L = select @ fv.local
    P = sp.csc_matrix(2.0 * L.T @ L)
    friction = friction_rows(grasp, fv)
    A = sp.csc_matrix(np.vstack([fv.wrench, friction.A]))
    b = np.concatenate([-wrench, np.zeros(friction.size)])
    return ConicProgram(
        np.zeros(fv.size), A, b, merged([Cone("zero", fv.wrench.shape[0]), *friction.cones]), P
    )


def _solve_l2_qpsolvers(program: ConicProgram, solver: str) -> tuple[FloatArray | None, str, float]:
    import qpsolvers

    if solver not in qpsolvers.available_solvers:
        raise SolverNotFoundError(
            f"qpsolvers has no solver {solver!r}; installed: {', '.join(qpsolvers.available_solvers)}"
        )
    zero, nonneg = program.rows("zero"), program.rows("nonneg")
    start = time.perf_counter()
    problem = qpsolvers.Problem(
        program.P,
        program.c,
        G=program.A[nonneg],
        h=program.b[nonneg],
        A=program.A[zero],
        b=program.b[zero],
    )
    options: dict[str, Any] = (
        {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True} if solver == "osqp" else {}
    )
    with warnings.catch_warnings():  # an infeasible wrench is a result here, not a warning
        warnings.simplefilter("ignore", UserWarning)
        try:
            solution = qpsolvers.solve_problem(problem, solver=solver, **options)
        except Exception as exc:  # each QP solver raises its own error types
            raise SolverError(
                f"qpsolvers:{solver} failed on the least-squares resist program: "
                f"{type(exc).__name__}: {exc}"
            ) from exc
    x = solution.x if solution.found else None
    return x, "optimal" if solution.found else "infeasible", time.perf_counter() - start


def resist(
    grasp: Grasp, wrench: ArrayLike, norm: str = "l1", solver: str | None = None
) -> ResistResult:
    """The smallest admissible contact forces whose wrench balances ``wrench``.

    Parameters
    ----------
    grasp : Grasp
    wrench : array_like, (p,)
        The external wrench, in graspopt's convention (see :func:`graspopt.wrench_from`).
    norm : {"l1", "linf", "l2"}
    solver : str, optional
        A backend name for ``l1``/``linf`` (default ``"clarabel"``); a qpsolvers name for ``l2``
        with pyramids (default ``"osqp"``).

    Examples
    --------
    >>> from graspopt import Grasp, wrench_from
    >>> g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    >>> r = resist(g, wrench_from([0, -1.0], 0.0), "l1")
    >>> r.feasible, round(r.magnitude, 6)
    (True, 2.0)
    """
    start = time.perf_counter()
    grasp = as_grasp(grasp)
    check_option("norm", norm, RESIST_NORMS)
    p = grasp.wrench_dim
    w = numeric_array(wrench, "wrench", max_size=p).reshape(-1)
    if w.shape != (p,) or not np.all(np.isfinite(w)):
        raise InvalidGraspError(f"wrench must be a finite {p}-vector, got {w.tolist()}")
    # Every norm's least forces are positively homogeneous in the wrench: solve for the unit
    # wrench w / s (s its largest entry, a power of two so the scaling is exact) and scale back,
    # so that 1e300 and 1e-300 wrenches meet the solvers at the scale they are tuned for.
    peak = float(np.max(np.abs(w)))
    scale = math.ldexp(1.0, math.frexp(peak)[1] - 1) if peak > 0 else 1.0  # peak/scale in [1, 2)
    unit = w / scale
    fv = ForceVariables.of(grasp)
    iterations, residual_value = 0, float("nan")
    if norm == "l2":
        program = _l2_program(grasp, fv, unit)
        if grasp.is_polyhedral:
            name = solver or DEFAULT_QP_SOLVER
            x, status, _ = _solve_l2_qpsolvers(program, name)
            solver_name = f"qpsolvers:{name}"
        else:
            sol = get_backend(solver or "clarabel").open(program).solve()
            x = sol.x if sol.status in (OPTIMAL, INACCURATE) else None
            status, solver_name, iterations = sol.status, sol.solver, sol.iterations
        assert program.P is not None
        magnitude = float(np.sqrt(max(0.0, 0.5 * x @ (program.P @ x)))) if x is not None else np.inf
    else:
        program, _ = gauge_conic_program(grasp, L1() if norm == "l1" else LInf())
        b = program.b.copy()
        b[:p] = -unit
        sol = get_backend(solver).open(program).solve(b=b)
        if sol.status not in (OPTIMAL, INACCURATE, INFEASIBLE):
            raise SolverError(f"{sol.solver} could not solve the resist program: {sol.status}")
        x = sol.x[:-1] if sol.status != INFEASIBLE else None
        magnitude = float(sol.x[-1]) if x is not None else np.inf
        status, solver_name, iterations = sol.status, sol.solver, sol.iterations
    n, k = fv.n, fv.k
    if x is None:
        nan = np.full((n, grasp.dim), np.nan)
        return ResistResult(
            w,
            norm,
            nan,
            None,
            np.full(n, np.nan),
            np.inf,
            False,
            status,
            solver_name,
            iterations,
            time.perf_counter() - start,
            residual_value,
        )
    x = x * scale
    magnitude *= scale
    if not (math.isfinite(magnitude) and np.all(np.isfinite(x))):
        raise InvalidGraspError(
            "the contact forces that resist this wrench overflow a float; give a smaller wrench"
        )
    local = (fv.local @ x).reshape(n, k)
    residual_value = float(np.max(np.abs(fv.wrench @ x + w)))
    return ResistResult(
        wrench=w,
        norm=norm,
        forces=_world_forces(grasp, local),
        torsion=local[:, 3].copy() if k == 4 else None,
        normal_forces=local[:, 0].copy(),
        magnitude=magnitude,
        feasible=True,
        status=status,
        solver=solver_name,
        iterations=iterations,
        seconds=time.perf_counter() - start,
        primal_residual=residual_value,
    )
