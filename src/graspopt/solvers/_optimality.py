r"""graspopt's own check of a solver's answer: the optimality conditions, measured.

For a program in the conic form of :class:`~graspopt.solvers.ConicProgram`,

.. math::

    \min_x\ \tfrac12 x^\top P x + c^\top x \quad\text{s.t.}\quad s = b - A x \in K ,

a pair :math:`(x, z)` is optimal iff it is primal feasible (:math:`s \in K`), dual feasible
(:math:`z \in K^*` and :math:`P x + c + A^\top z = 0`) and the duality gap
:math:`x^\top P x + c^\top x + b^\top z` is zero. A solver reports its own residuals, in its own
norms and scalings, and stops at its own tolerances; :func:`check_optimality` measures the
three conditions again on the answer it returned, the same way for every backend, so that one
threshold (:data:`CERTIFY_RTOL`) decides whether an answer is *certified*. The multipliers are
:math:`z = -` ``duals`` in the sign convention of :class:`~graspopt.solvers.Solution`
(``duals`` is the sensitivity of the optimal value to ``b``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray

if TYPE_CHECKING:
    from ._base import ConicProgram

CERTIFY_RTOL = 1e-7
"""An answer is certified when its primal and dual infeasibility and its duality gap, each
relative to the size of the data it is measured against, are at most this."""


@dataclass(frozen=True)
class OptimalityCheck:
    r"""The measured optimality conditions of one answer (see the module docstring).

    Attributes
    ----------
    primal : float
        The distance of :math:`s = b - Ax` from :math:`K`, relative to
        :math:`\max(1, \|b\|_\infty, \|Ax\|_\infty)`.
    dual : float
        The larger of the stationarity residual :math:`\|Px + c + A^\top z\|_\infty`, relative
        to :math:`\max(1, \|c\|_\infty, \|Px\|_\infty)`, and the distance of :math:`z` from
        :math:`K^*`, relative to :math:`\max(1, \|z\|_\infty)`.
    gap : float
        :math:`|x^\top P x + c^\top x + b^\top z|` relative to :math:`\max(1, |c^\top x|)`.
    """

    primal: float
    dual: float
    gap: float

    @property
    def certified(self) -> bool:
        """Whether all three are at most :data:`CERTIFY_RTOL`."""
        return max(self.primal, self.dual, self.gap) <= CERTIFY_RTOL

    @property
    def worst(self) -> float:
        """The largest of the three."""
        return max(self.primal, self.dual, self.gap)


UNCHECKED = OptimalityCheck(math.inf, math.inf, math.inf)
"""The check of an answer that has no usable point (a failed or infeasible solve)."""


def check_optimality(
    program: ConicProgram,
    x: FloatArray,
    duals: FloatArray,
    b: FloatArray | None = None,
    c: FloatArray | None = None,
    A: sp.csc_matrix | None = None,
) -> OptimalityCheck:
    """The optimality conditions of ``(x, -duals)`` for ``program``, measured.

    ``b``, ``c`` and ``A`` are the data of the solve when they were updated since the program was
    built (default: the program's own).
    """
    A = program.A if A is None else A
    b = program.b if b is None else b
    c = program.c if c is None else c
    x, z = np.asarray(x, dtype=float), -np.asarray(duals, dtype=float)
    if x.shape != (A.shape[1],) or z.shape != (A.shape[0],):
        return UNCHECKED
    with np.errstate(all="ignore"):
        Ax = A @ x
        Px = np.zeros_like(x) if program.P is None else program.P @ x
        stationarity = Px + c + A.T @ z
        primal, dual_cone = _cone_violations(program, b - Ax, z)
        check = OptimalityCheck(
            primal=primal / max(1.0, _largest(b), _largest(Ax)),
            dual=max(
                _largest(stationarity) / max(1.0, _largest(c), _largest(Px)),
                dual_cone / max(1.0, _largest(z)),
            ),
            gap=abs(float(x @ Px + c @ x + b @ z)) / max(1.0, abs(float(c @ x))),
        )
    if not all(math.isfinite(v) for v in (check.primal, check.dual, check.gap)):
        return UNCHECKED
    return check


def _cone_violations(program: ConicProgram, s: FloatArray, z: FloatArray) -> tuple[float, float]:
    """How far ``s`` lies outside K and ``z`` outside K*.

    The cones are self-dual but the zero cone, whose dual is the whole space.
    """
    primal = dual = 0.0
    start = 0
    for cone in program.cones:
        rows = slice(start, start + cone.dim)
        primal = max(primal, cone_distance(cone.kind, s[rows]))
        if cone.kind != "zero":
            dual = max(dual, cone_distance(cone.kind, z[rows]))
        start += cone.dim
    return primal, dual


def cone_distance(kind: str, v: FloatArray) -> float:
    """How far ``v`` lies outside the cone of ``kind`` (0 inside)."""
    if kind == "zero":
        return _largest(v)
    if kind == "nonneg":
        return float(np.max(-v, initial=0.0))
    return max(0.0, float(np.linalg.norm(v[1:])) - float(v[0]))


def _largest(v: FloatArray) -> float:
    return float(np.max(np.abs(v), initial=0.0))
