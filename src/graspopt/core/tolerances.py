"""Named tolerances and small helpers shared by the quality methods."""

from __future__ import annotations

import numpy as np

from .arrays import FloatArray

FORCE_CLOSURE_RTOL = 1e-10
"""A grasp is force closure when Q exceeds this fraction of the largest primitive wrench norm
(the wrench of one contact's unit-normal-force generator), in every method."""

RANK_RTOL = 1e-10
"""Singular values below this fraction of the largest count as zero when finding a set's span."""


def null_direction(points: FloatArray) -> FloatArray:
    """A unit vector orthogonal to (or least aligned with) the span of the rows of ``points``."""
    p = points.shape[1]
    _, _, vt = np.linalg.svd(np.vstack([points, np.zeros((max(0, p - points.shape[0]), p))]))
    return vt[-1].copy()
