r"""Finite wrench sets as the tools build them: their dimension and the origin's distance to them.

Both tools hand qhull a finite list of wrenches. Two facts about such a list decide what they
report for a grasp that is not force closure:

*its affine dimension* (:func:`affine_dimension`)
    qhull cannot build the hull of points that span fewer than p dimensions (two hard contacts
    always: every wrench has zero moment about the line through them). GraspIt! then has no
    hyperplanes and reports −1, Dex-Net's hull is empty and it reports 0.
*the distance from the origin to the hull* (:func:`outside_distance`)
    :math:`d = \min \{\|P^\top x\| : x \ge 0,\ \textstyle\sum_k x_k = 1\}`, 0 when the origin is
    in the hull. Dex-Net reports it as Q when :math:`0 < d \le` ``wrench_norm_thresh``.

:func:`outside_distance` solves the convex QP as a non-negative least-squares problem (SciPy's
Lawson–Hanson ``nnls``, an exact active-set method): with :math:`A = [P^\top; \mathbf 1^\top]`
and :math:`b = (0, \dots, 0, 1)`,

.. math:: \min_{y \ge 0} \|A y - b\|^2 = \min_{t \ge 0,\ x \in \Delta} t^2 \|P^\top x\|^2 + (1-t)^2
          = \frac{d^2}{1 + d^2},

reached at :math:`y^* = t^* x^*`; so :math:`x^* = y^* / \sum y^*` is the nearest point's weights
and :math:`d = \|P^\top x^*\|`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...core._arrays import FloatArray
from ...errors import InvalidGraspError

RANK_RTOL = 1e-10
"""A singular value of the centred points below this times the largest counts as zero."""


def _points(points: ArrayLike) -> FloatArray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[0] == 0 or not np.all(np.isfinite(p)):
        raise InvalidGraspError(f"a wrench set is a finite (k, p) array, got shape {p.shape}")
    return p


def affine_dimension(points: ArrayLike) -> int:
    """The dimension of the affine hull of ``points`` (rows), by SVD with :data:`RANK_RTOL`.

    Examples
    --------
    >>> affine_dimension([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    2
    """
    p = _points(points)
    if p.shape[0] == 1:
        return 0
    s = np.linalg.svd(p[1:] - p[0], compute_uv=False)
    return int(np.count_nonzero(s > RANK_RTOL * max(float(s[0]), 1e-300)))


def outside_distance(points: ArrayLike) -> tuple[float, FloatArray]:
    """The distance from the origin to ``conv(points)`` and the weights of the nearest point.

    Examples
    --------
    >>> d, x = outside_distance([[1.0, 1.0], [1.0, -1.0]])
    >>> round(d, 12), x.round(6).tolist()
    (1.0, [0.5, 0.5])
    """
    import scipy.optimize

    p = _points(points)
    a = np.vstack([p.T, np.ones((1, p.shape[0]))])
    b = np.zeros(p.shape[1] + 1)
    b[-1] = 1.0
    y, _ = scipy.optimize.nnls(a, b, maxiter=50 * a.shape[1])
    total = float(np.sum(y))
    if total <= 0:  # (only when every point is far: the QP's t* = 1/(1 + d^2) stays positive)
        raise InvalidGraspError("the nearest-point problem of the wrench set did not converge")
    x = y / total
    return float(np.linalg.norm(p.T @ x)), x


__all__ = ["RANK_RTOL", "affine_dimension", "outside_distance"]
