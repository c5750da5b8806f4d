r"""The signed quality: Q for a force-closure grasp, minus the margin by which it misses otherwise.

.. math::

    Q_\pm = \begin{cases} Q & \text{force closure} \\ -D & \text{otherwise,} \end{cases}
    \qquad D = \min_{w \in S} \|w\| ,

with S the wrench set without the origin (the hull of the primitive wrenches for :math:`L_1`, the
Minkowski sum of the contacts' sets for :math:`L_\infty` and per-contact limits; see
:mod:`graspopt.programs._nearest_wrench`). Q is 0 for every grasp that is not force closure; the
signed quality tells them apart by how near they come, which a planner or a learned grasp scorer
can climb. Dex-Net's near misses are this D reported with a positive sign (its
``ferrari_canny_L1`` returns the distance when the origin is outside the hull by less than
``wrench_norm_thresh``).

The bracket stays certified: for a grasp that misses force closure the result's
``lower <= value <= upper`` is :math:`[-\text{distance}, -\text{lower}]` of the
:class:`~graspopt.programs.ClosureDistance`, and ``worst_direction`` is :math:`-u`, the separating
normal turned into the direction no achievable wrench has a positive component along.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from ..core._forcesets import ForceSet
from ..core._grasp import Grasp
from ._result import QualityResult

if TYPE_CHECKING:
    from ..solvers import Backend

MISSED_STATUSES = ("not_force_closure", "degenerate")
"""Statuses that certify a grasp is not force closure; only these get a negative value (a method
that stopped early, e.g. ``"max_iterations"`` with ``lower = 0``, has not decided, so it keeps 0)."""


def signed_result(
    result: QualityResult,
    grasp: Grasp,
    force_set: ForceSet,
    solver: str | Backend | None = None,
) -> QualityResult:
    """``result`` with a certified miss turned into :math:`-D` (see the module docstring).

    ``solver`` solves the distance program (default: OSQP for pyramids, Clarabel for exact cones).
    A force-closure result, or one that has not decided, comes back unchanged.
    """
    from ..programs._nearest_wrench import closure_distance

    if result.force_closure or result.status not in MISSED_STATUSES:
        return result
    miss = closure_distance(grasp, force_set, solver)
    direction = (
        -miss.separating_normal if miss.separating_normal is not None else result.worst_direction
    )
    return replace(
        result,
        value=0.0 - miss.distance,  # (0.0 - 0.0 is +0.0: no signed zeros)
        lower=0.0 - miss.distance,
        upper=0.0 - miss.lower,
        worst_direction=direction,
        seconds=result.seconds + miss.seconds,
        details={**result.details, "closure_distance": miss},
    )


__all__ = ["MISSED_STATUSES", "signed_result"]
