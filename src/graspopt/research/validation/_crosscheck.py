r"""A second opinion: an independent hull of the tool's own wrench list.

graspopt's value of a row comes from its exact method on the :class:`~graspopt.Grasp` and force
set a preset built. The second opinion takes the *tool's* wrench list instead
(:attr:`~graspopt.research.conventions.ToolGrasp.wrenches`, in the tool's order) and computes the
distance from the origin to the nearest facet of its hull with SciPy's qhull directly:

.. math:: Q_\text{hull} = \max\Bigl(0,\ \min_k -b_k\Bigr), \qquad
          \operatorname{conv}(P) = \{w : a_k^\top w + b_k \le 0\},

with :math:`P` the L1 list with the origin, or the :math:`(m+1)^n` L∞ Minkowski sums. When it
agrees with graspopt and the tool does not, the tool is the one that is off.
"""

from __future__ import annotations

import numpy as np

from ..conventions import ToolGrasp, affine_dimension

SECOND_OPINION_POINTS = 50
"""Largest hull (points) computed for every row: most L1 sets (up to 6 contacts × 8 edges), the
smallest L∞ sums; in six dimensions qhull takes about 20 ms at 50 points, 1 s at 729 and 14 s at
6,561 (4 contacts × 8 edges, L∞)."""

ACCURACY_OPINION_POINTS = 1_000
"""Largest hull computed for a row whose tool is found off by its known error (the evidence)."""

AGREEMENT_RTOL = 1e-8
"""graspopt and the hull agree when they differ by at most this (relative, absolute near 0)."""


def hull_opinion(tool: ToolGrasp, limit: int = SECOND_OPINION_POINTS) -> float | None:
    """The hull's Q of the tool's wrench list, or ``None``.

    It is ``None`` when the list has more than ``limit`` points (or the cones are not
    polyhedral).
    """
    from scipy.spatial import ConvexHull, QhullError

    spec = tool.spec
    if spec.cone != "pyramid" and spec.contact != "frictionless" and spec.dim == 3:
        return None
    span = np.vstack([np.zeros((1, tool.wrenches.shape[1])), tool.wrenches])
    if affine_dimension(span) < span.shape[1]:
        return 0.0  # (a lower-dimensional set has no interior: Q = 0, whatever its size)
    if tool.hull_size() > limit:
        return None
    points = tool.hull_points(with_origin=True)
    try:
        hull = ConvexHull(points)
    except QhullError:
        return 0.0
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def agrees(ours: float, hull: float) -> bool:
    """Whether graspopt's value and the hull's agree (:data:`AGREEMENT_RTOL`)."""
    return abs(ours - hull) <= AGREEMENT_RTOL * max(abs(hull), 1.0)


__all__ = [
    "ACCURACY_OPINION_POINTS",
    "AGREEMENT_RTOL",
    "SECOND_OPINION_POINTS",
    "agrees",
    "hull_opinion",
]
