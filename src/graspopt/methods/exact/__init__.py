r"""The exact method: Q with a certified bracket, by an expanding inner polytope.

Its one home. The modules are private; what the rest of graspopt uses is listed here:

=================  ==================================================================================
``_settings``      the defaults (``tol``, ``max_iterations``, ``time_limit``), their checks, the statuses
``_bracket``       the certified bracket of a run and the :class:`~graspopt.QualityResult` it becomes
``_step``          one beneath–beyond step: its contract, a NumPy kernel, and the compiled one
                   (the only module that loads the C extension ``_kernel``)
``_polytope``      the inner polytope, grown step by step
``_loop``          the readable loop in Python (:func:`exact_quality`; any support function)
``_compiled``      the whole loop in C for stacks of grasps, and the driver that feeds it
=================  ==================================================================================

Dependencies point down this table (an import-linter contract in ``pyproject.toml``).
:func:`graspopt.quality` routes each grasp to the compiled loop where it can run
(:func:`handles`) and to :func:`exact_quality` otherwise (:mod:`graspopt.methods._pipeline`).
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
