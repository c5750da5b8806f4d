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

All of them share the force variables (:mod:`.variables`) and one builder of the friction-cone
constraints (:mod:`.friction`).
"""

from __future__ import annotations

from .closure import CLOSURE_LP_TOL, closure_certificate, closure_margin
from .direction import DirectionProgram, DirectionResult, local_quality
from .friction import FrictionRows, friction_rows
from .nearest_wrench import ClosureDistance, closure_distance
from .resistance import ResistProgram, ResistResult, resist
from .support_program import SupportProgram
from .variables import ForceVariables

__all__ = [
    "CLOSURE_LP_TOL",
    "ClosureDistance",
    "DirectionProgram",
    "DirectionResult",
    "ForceVariables",
    "FrictionRows",
    "ResistProgram",
    "ResistResult",
    "SupportProgram",
    "closure_certificate",
    "closure_distance",
    "closure_margin",
    "friction_rows",
    "local_quality",
    "resist",
]
