r"""The grasp measures as linear and conic programs, on any backend of :mod:`graspopt.solvers`.

=======================================  ==========================================================
program                                  what it computes
=======================================  ==========================================================
:class:`DirectionProgram`                the paper's local quality LQ(d) along a direction
:class:`SupportProgram`                  the support function :math:`h_W(u)` (cross-check)
:func:`closure_margin`                   how far inside their cones balanced forces can be
:func:`closure_distance`                 by how much a grasp misses force closure: the distance
                                         from the origin to the wrench hull without 0 (a QP)
:func:`resist`, :class:`ResistProgram`   the least contact forces that balance a wrench
=======================================  ==========================================================

All of them share the force variables (:mod:`._variables`) and one builder of the friction-cone
constraints (:mod:`._friction`).
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
