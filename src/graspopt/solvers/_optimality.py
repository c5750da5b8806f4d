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
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray, IntArray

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
        stationarity = Px + c + _transpose_times(A, z)
        layout = _layout(program)
        primal, dual_cone = layout.violation(b - Ax), layout.violation(z, dual=True)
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


@dataclass(frozen=True, eq=False)
class _ConeLayout:
    """The rows of each kind of cone of a program, for vectorised distances."""

    zero: IntArray
    nonneg: IntArray
    soc: tuple[IntArray, ...]
    """One (m, d) array of rows per dimension d of second-order cone (the head first)."""

    def violation(self, v: FloatArray, *, dual: bool = False) -> float:
        """How far ``v`` lies outside K (``dual``: outside K*, where the zero cone is free)."""
        worst = 0.0 if dual or not self.zero.size else _largest(v[self.zero])
        if self.nonneg.size:
            worst = max(worst, float(np.max(-v[self.nonneg], initial=0.0)))
        for rows in self.soc:
            block = v[rows]
            gap = np.linalg.norm(block[:, 1:], axis=1) - block[:, 0]
            worst = max(worst, float(np.max(gap, initial=0.0)))
        return worst


_LAYOUTS: weakref.WeakKeyDictionary[Any, _ConeLayout] = weakref.WeakKeyDictionary()


def _layout(program: ConicProgram) -> _ConeLayout:
    """The cone layout of ``program`` (computed once per program)."""
    layout = _LAYOUTS.get(program)
    if layout is None:
        zero, nonneg, soc = [], [], {}  # type: ignore[var-annotated]
        start = 0
        for cone in program.cones:
            rows = np.arange(start, start + cone.dim)
            if cone.kind == "zero":
                zero.append(rows)
            elif cone.kind == "nonneg":
                nonneg.append(rows)
            else:
                soc.setdefault(cone.dim, []).append(rows)
            start += cone.dim
        layout = _ConeLayout(
            _joined(zero), _joined(nonneg), tuple(np.vstack(v) for v in soc.values())
        )
        _LAYOUTS[program] = layout
    return layout


def _joined(parts: list[IntArray]) -> IntArray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)


def _transpose_times(A: sp.csc_matrix, z: FloatArray) -> FloatArray:
    r""":math:`A^\top z` from the CSC arrays directly (scipy's ``A.T`` builds a matrix per call)."""
    columns = np.repeat(np.arange(A.shape[1]), np.diff(A.indptr))
    weights = A.data * z[A.indices]
    return np.asarray(np.bincount(columns, weights=weights, minlength=A.shape[1]), dtype=float)


def _largest(v: FloatArray) -> float:
    return float(np.max(np.abs(v), initial=0.0))
