"""Named tolerances and small helpers shared by the quality methods."""

from __future__ import annotations

import numpy as np

from ._arrays import FloatArray

FORCE_CLOSURE_RTOL = 1e-10
"""A grasp is force closure when its wrench set, in the coordinates of :func:`scaling_metric`
(force and torque parts scaled to unit size), contains the ball of this radius around the origin:
the same verdict in every method and entry point, at any units and torque weight."""

RANK_RTOL = 1e-10
"""Singular values below this fraction of the largest count as zero when finding a set's span."""


def null_direction(points: FloatArray) -> FloatArray:
    """A unit vector orthogonal to (or least aligned with) the span of the rows of ``points``."""
    p = points.shape[1]
    _, _, vt = np.linalg.svd(np.vstack([points, np.zeros((max(0, p - points.shape[0]), p))]))
    return vt[-1].copy()


def wrench_parts(p: int) -> tuple[slice, slice]:
    """The force and torque coordinates of a p-dimensional wrench (p = 3 planar, 6 spatial)."""
    split = 2 if p == 3 else p // 2
    return slice(0, split), slice(split, p)


def part_scales(wrenches: FloatArray) -> tuple[float, float]:
    """The largest force-part and torque-part norms among the rows of ``wrenches`` (K, p)."""
    force, torque = wrench_parts(wrenches.shape[1])
    return largest_norm(wrenches[:, force]), largest_norm(wrenches[:, torque])


def largest_norm(rows: FloatArray) -> float:
    """The largest Euclidean norm among ``rows`` (K, k).

    The rows are divided by their largest entry first, so that their squares neither overflow
    nor underflow (wrenches of 1e200 or 1e-200 have their true size).
    """
    top = float(np.max(np.abs(rows), initial=0.0))
    if not (0.0 < top < np.inf):
        return top
    return top * float(np.max(np.linalg.norm(rows / top, axis=1)))


METRIC_SIZES = (2.0**-500, 2.0**500)
"""The range the part sizes of :func:`scaling_metric` are kept in (a part outside it is scaled as if
it were at the nearer end; one that is zero keeps scale 1): a direction scaled by the metric, or by
its inverse, then has squares far from overflow and underflow. (The compiled twin clamps the same.)"""


def scaling_metric(wrenches: FloatArray) -> FloatArray:
    r"""The diagonal of D that scales force and torque coordinates to unit size, :math:`y = D w`.

    The exact method grows its polytope in these coordinates, so that its geometry does not
    degrade when torques are many orders of magnitude larger or smaller than forces (contacts far
    from the centre with :math:`\lambda = 1`, say). A part that is zero everywhere keeps scale 1.
    """
    force, torque = wrench_parts(wrenches.shape[1])
    metric = np.ones(wrenches.shape[1])
    low, high = METRIC_SIZES
    for part, size in zip((force, torque), part_scales(wrenches), strict=True):
        if size > 0:
            metric[part] = 1.0 / min(max(size, low), high)
    return metric
