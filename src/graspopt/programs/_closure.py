r"""Force closure as a linear (or conic) program, independent of any hull.

A grasp is force closure when its contact forces positively span wrench space. With the force
variables x of :mod:`graspopt.programs` (generator weights, or local forces in exact cones):

.. math::

    t^* = \max_{x, t}\ t \quad\text{s.t.}\quad M x = 0,\quad x - t\,\mathbf 1 \in \mathcal K
    \text{ (strictly inside every cone)},\quad \textstyle\sum_i g_i \le 1 ,

and the grasp is force closure iff :math:`\operatorname{rank} M = p` and :math:`t^* > 0`
(positive spanning: the cone of W is a subspace — here all of R^p — exactly when some strictly
interior combination of the generators sums to zero).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray
from ..core._grasp import Grasp
from ..core._tolerances import RANK_RTOL
from ..errors import SolverError
from ..solvers import Cone, ConicProgram, get_backend
from ..solvers._base import INACCURATE, INFEASIBLE, OPTIMAL
from ._friction import friction_rows, merged
from ._variables import ForceVariables

CLOSURE_LP_TOL = 1e-7
"""The interiority margin t* must exceed this for force closure. The margin of a force-closure
grasp is the least generator weight of a balanced combination with total normal force 1 (around
1/(n m) for a sound grasp); interior-point solvers such as ECOS report boundary cases at about
1e-8, so a smaller threshold would call them force closure."""


def _closure_program(grasp: Grasp, fv: ForceVariables) -> ConicProgram:
    """The closure program, in variables ``(x, t)``.

    Its constraints are: balance ``M x = 0``, forces at least t inside their cones
    (:func:`~._friction.friction_rows` with its margin column), total normal force at most 1.
    """
    p, size = fv.wrench.shape
    friction = friction_rows(grasp, fv)
    A = np.vstack(
        [
            np.hstack([fv.wrench, np.zeros((p, 1))]),
            np.hstack([friction.A, friction.margin[:, None]]),
            np.hstack([np.ones((1, fv.n)) @ fv.normal, np.zeros((1, 1))]),
            np.hstack([np.zeros((1, size)), [[1.0]]]),
        ]
    )
    b = np.zeros(A.shape[0])
    b[-2:] = 1.0
    c = np.zeros(size + 1)
    c[-1] = -1.0
    cones = merged([Cone("zero", p), *friction.cones, Cone("nonneg", 2)])
    return ConicProgram(c, sp.csc_matrix(A), b, cones)


def _span_rank(grasp: Grasp, fv: ForceVariables) -> int:
    """Dimension of the span of the wrench set (tangent columns of frictionless contacts dropped)."""
    columns = fv.wrench
    if not fv.polyhedral:
        keep = np.ones(fv.size, dtype=bool)
        for i in np.flatnonzero(grasp.mu == 0):
            keep[i * fv.k + 1 : i * fv.k + 3] = False
        columns = columns[:, keep]
    sv = np.linalg.svd(columns, compute_uv=False)
    return int(np.sum(sv > RANK_RTOL * sv[0])) if sv.size and sv[0] > 0 else 0


def closure_margin(grasp: Grasp, solver: str | None = None) -> float:
    """The interiority margin :math:`t^*` (0 when the wrench set is lower-dimensional)."""
    return closure_certificate(grasp, solver)[0]


def closure_certificate(grasp: Grasp, solver: str | None = None) -> tuple[float, FloatArray | None]:
    r"""The interiority margin :math:`t^*` and a unit wrench direction from the program's dual.

    The multipliers :math:`y` of the balance rows :math:`M x = 0` price wrenches; when the grasp
    is not force closure (:math:`t^* = 0`), :math:`u = \pm y/\|y\|` separates: every
    achievable wrench has :math:`u^\top w \le 0`, to the solver's accuracy (the caller checks
    the sign and the value with the support function). ``None`` instead of u when the wrench set
    is lower-dimensional (no program is solved) or the dual vanishes.
    """
    fv = ForceVariables.of(grasp)
    p = fv.wrench.shape[0]
    if _span_rank(grasp, fv) < p:
        return 0.0, None
    sol = get_backend(solver).open(_closure_program(grasp, fv)).solve()
    if sol.status == INFEASIBLE:
        return 0.0, None
    if sol.status not in (OPTIMAL, INACCURATE):
        raise SolverError(f"{sol.solver} could not solve the force-closure program: {sol.status}")
    y = sol.duals[:p]
    length = float(np.linalg.norm(y))
    return max(0.0, -sol.objective), (y / length if length > 0 else None)
