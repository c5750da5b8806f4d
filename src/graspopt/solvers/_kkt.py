r"""An optimality certificate for a linear or convex quadratic program, from a primal point alone.

For the program in OSQP's form

.. math::

    \min_x\ \tfrac12 x^\top P x + c^\top x \quad\text{s.t.}\quad l \le A x \le u ,

a point x is optimal iff some multipliers y satisfy the KKT conditions

.. math::

    P x + c + A^\top y = 0, \qquad
    y_r \ge 0 \text{ where } (Ax)_r = u_r, \quad y_r \le 0 \text{ where } (Ax)_r = l_r, \quad
    y_r = 0 \text{ where } l_r < (Ax)_r < u_r .

:func:`certify` looks for such y on the rows that x makes active, as one non-negative least-squares
problem (:func:`scipy.optimize.nnls`: an equality row's multiplier is the difference of two
non-negative ones), and reports the three residuals — primal infeasibility, stationarity and
complementarity — each relative to the size of the data it is measured against. When all three are
at rounding level, x is optimal and y is an exact dual (its sign and support are right by
construction), whatever method produced x. A first-order solver's own multipliers carry its
tolerance; these do not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize
import scipy.sparse as sp

from ..core._arrays import FloatArray

ACTIVE_RTOL = 1e-9
"""A row is active when its slack is below this fraction of the size of :math:`Ax`."""


@dataclass(frozen=True, eq=False)
class KKTCertificate:
    r"""The multipliers found for a point and how far the KKT conditions are from holding.

    Attributes
    ----------
    y : ndarray
        Multipliers in OSQP's sign convention (non-negative on active upper bounds).
    primal : float
        Largest bound violation of :math:`Ax`, relative to :math:`\max(1, \|Ax\|_\infty)`.
    stationarity : float
        :math:`\|Px + c + A^\top y\|_\infty` relative to :math:`\max(1, \|Px + c\|_\infty)`.
    complementarity : float
        :math:`|\sum_r y_r \cdot \text{slack}_r|` relative to :math:`\max(1, |(Px + c)^\top x|)`.
    """

    y: FloatArray
    primal: float
    stationarity: float
    complementarity: float

    @property
    def residual(self) -> float:
        """The largest of the three relative residuals."""
        return max(self.primal, self.stationarity, self.complementarity)


def certify(
    A: sp.csc_matrix | FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    c: FloatArray,
    x: FloatArray,
    P: sp.csc_matrix | None = None,
    active_rtol: float = ACTIVE_RTOL,
) -> KKTCertificate:
    """The KKT certificate of ``x`` (see the module docstring); ``P`` is the full symmetric matrix."""
    dense = np.asarray(A.toarray() if isinstance(A, (sp.spmatrix, sp.sparray)) else A, dtype=float)
    Ax = dense @ x
    scale = max(1.0, float(np.max(np.abs(Ax), initial=0.0)))
    at_upper = np.isfinite(upper) & (upper - Ax <= active_rtol * scale)
    at_lower = np.isfinite(lower) & (Ax - lower <= active_rtol * scale)
    equal = at_upper & at_lower
    at_upper &= ~equal
    at_lower &= ~equal
    gradient = c + (P @ x if P is not None else 0.0)
    columns = np.hstack([dense[equal].T, -dense[equal].T, dense[at_upper].T, -dense[at_lower].T])
    n_eq, n_up = int(equal.sum()), int(at_upper.sum())
    z = scipy.optimize.nnls(columns, -gradient)[0] if columns.shape[1] else np.zeros(0)
    y = np.zeros(dense.shape[0])
    y[equal] = z[:n_eq] - z[n_eq : 2 * n_eq]
    y[at_upper] = z[2 * n_eq : 2 * n_eq + n_up]
    y[at_lower] = -z[2 * n_eq + n_up :]
    violation = np.maximum(lower - Ax, 0.0) + np.maximum(Ax - upper, 0.0)
    slack = np.where(y > 0, Ax - np.where(np.isfinite(upper), upper, Ax), 0.0)
    slack += np.where(y < 0, Ax - np.where(np.isfinite(lower), lower, Ax), 0.0)
    return KKTCertificate(
        y=y,
        primal=float(np.max(violation, initial=0.0)) / scale,
        stationarity=float(np.max(np.abs(gradient + dense.T @ y), initial=0.0))
        / max(1.0, float(np.max(np.abs(gradient), initial=0.0))),
        complementarity=abs(float(y @ slack)) / max(1.0, abs(float(gradient @ x))),
    )
