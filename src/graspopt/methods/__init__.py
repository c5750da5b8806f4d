"""Grasp quality measures: one module per method, one entry point.

=========== ============================================================ =====================
method      what                                                         answer
=========== ============================================================ =====================
``exact``   expanding inner polytope on the support function (default)   certified bracket
``sampled`` minimum of the LQ program over a fixed direction set         upper bound
``hull``    qhull on the paper's point sets (the reference)              exact, small problems
=========== ============================================================ =====================

:func:`quality` evaluates one grasp and :func:`quality_many` many, through one pipeline
(:mod:`._pipeline`: ``quality(g)`` is ``quality_many([g])[0]``); both return data
(:class:`QualityResult`, :class:`QualityBatch`). ``quality(..., signed=True)`` reports a grasp
that misses force closure with minus the distance by which it misses (:mod:`._signed`).
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
