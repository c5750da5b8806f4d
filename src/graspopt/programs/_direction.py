r"""The paper's local quality LQ along a direction, as a linear or conic program.

.. math::

    LQ(d) = \max_{x, t}\ t \quad\text{s.t.}\quad M x = t\, d,\quad x \in \mathcal K,\quad
    A_g\, g(x) \le b_g ,

with x the contact-force variables (:mod:`._variables`), :math:`\mathcal K` the friction cones
(:mod:`._friction`) and :math:`A_g g \le b_g` the force set. The direction enters only the column
of t, so the program is built once per grasp and re-solved by updating those p entries of the
constraint matrix. Its dual is :math:`LQ(d) = \min\{h_W(v) : v^\top d = 1\}`: the multiplier v of
:math:`M x = t d` gives the supporting hyperplane at the boundary point :math:`LQ(d)\, d`, with
unit normal :math:`u = v/\|v\|` and :math:`h_W(u) = LQ(d)/\|v\|`. (The feasible set is bounded,
which first-order solvers such as OSQP need; the equivalent gauge form, with d on the right-hand
side, is used by :func:`graspopt.resist`.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from ..core._arrays import FloatArray
from ..core._forcesets import ForceSet, as_force_set
from ..core._grasp import Grasp
from ..errors import InvalidGraspError, SolverError
from ..solvers import Backend, Cone, ConicProgram, Session, Solution, get_backend
from ..solvers._base import INACCURATE, OPTIMAL
from ._friction import friction_rows, merged
from ._rigorous import feasible_forces
from ._variables import ForceVariables


def failed(solution: Solution) -> bool:
    """True when a solve gave no usable answer (the caller flags or raises)."""
    return solution.status not in (OPTIMAL, INACCURATE)


def direction_conic_program(
    grasp: Grasp, force_set: ForceSet
) -> tuple[ConicProgram, ForceVariables]:
    """The LQ program with variables ``(x, t)``; ``A_updatable`` is the column of t (rows 0..p-1)."""
    fv = ForceVariables.of(grasp)
    A_g, b_g = force_set.polyhedron(grasp.n_contacts)
    p = fv.wrench.shape[0]
    friction = friction_rows(grasp, fv)
    rows = [
        np.hstack([fv.wrench, -np.ones((p, 1))])
    ]  # placeholder d = (1, ..., 1) keeps the pattern
    rows += [np.hstack([blk, np.zeros((blk.shape[0], 1))]) for blk in [friction.A, A_g @ fv.normal]]
    A = sp.csc_matrix(np.vstack(rows))
    column = np.arange(A.indptr[fv.size], A.indptr[fv.size + 1])
    assert column.size == p
    b = np.concatenate([np.zeros(p + friction.size), b_g])
    c = np.zeros(fv.size + 1)
    c[-1] = -1.0
    cones_all = merged([Cone("zero", p), *friction.cones, Cone("nonneg", A_g.shape[0])])
    return ConicProgram(c, A, b, cones_all, A_updatable=column), fv


@dataclass(frozen=True, eq=False)
class DirectionResult:
    r"""The local quality along one direction and the forces that reach it.

    Attributes
    ----------
    direction : ndarray, (p,)
        The unit direction d.
    value : float
        :math:`LQ(d) = \max\{t : t d \in W\}` (0 if d is outside the cone of W).
    local_forces : ndarray, (n, k)
        Contact forces in local coordinates at the boundary point :math:`t d`.
    normal_forces : ndarray, (n,)
        Their normal components g.
    support_normal : ndarray or None
        Unit normal u of a supporting hyperplane of W at :math:`t d` (from the dual).
    support_value : float
        :math:`h_W(u)`, an upper bound on Q no larger than ``value``.
    point : ndarray, (p,) or None
        The wrench of the solver's forces moved into the cones and the force set
        (:func:`~graspopt.programs._rigorous.feasible_forces`): a point of W near
        :math:`LQ(d)\, d`, whatever the solver's accuracy (``None`` if the solve failed).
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
    point: FloatArray | None = None

    def __repr__(self) -> str:
        return (
            f"DirectionResult(value={self.value:.6g}, support_value={self.support_value:.6g}, "
            f"solver={self.solver!r}, status={self.status!r})"
        )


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
        self.program, self.variables = direction_conic_program(grasp, self.force_set)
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
            point=fv.wrench @ feasible_forces(self.grasp, fv, self.force_set, x),
        )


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
