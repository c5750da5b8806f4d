"""Grasp quality measures: one module per method, one entry point.

=========== ============================================================ =====================
method      what                                                         answer
=========== ============================================================ =====================
``exact``   expanding inner polytope on the support function (default)   certified bracket
``sampled`` minimum of the LQ program over a fixed direction set         upper bound
``hull``    qhull on the paper's point sets (the reference)              exact, small problems
=========== ============================================================ =====================

:func:`quality` evaluates one grasp, :func:`quality_many` many; both return data
(:class:`QualityResult`, :class:`QualityBatch`). :func:`signed_quality` (also
``quality(..., signed=True)``) reports a grasp that misses force closure with minus the distance
by which it misses (:mod:`.signed`).
"""

from __future__ import annotations

from .batch import QualityBatch, quality_many
from .evaluation import DEFAULT_METHOD, METHODS, force_closure, quality
from .exact import STATUSES, exact_quality
from .hull import HULL_POINT_LIMIT, hull_quality
from .result import QualityResult
from .sampled import sampled_quality
from .signed import signed_quality

__all__ = [
    "DEFAULT_METHOD",
    "HULL_POINT_LIMIT",
    "METHODS",
    "STATUSES",
    "QualityBatch",
    "QualityResult",
    "exact_quality",
    "force_closure",
    "hull_quality",
    "quality",
    "quality_many",
    "sampled_quality",
    "signed_quality",
]
