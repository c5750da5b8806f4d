r"""The signed quality: Q for a force-closure grasp, minus the margin by which it misses otherwise.

.. math::

    Q_\pm = \begin{cases} Q & \text{force closure} \\ -D & \text{otherwise,} \end{cases}
    \qquad D = \min_{w \in S} \|w\| ,

with S the wrench set without the origin (the hull of the primitive wrenches for :math:`L_1`, the
Minkowski sum of the contacts' sets for :math:`L_\infty` and per-contact limits; see
:mod:`graspopt.programs.nearest_wrench`). Q is 0 for every grasp that is not force closure; the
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
from typing import TYPE_CHECKING, Any

from ..core.forcesets import ForceSet, as_force_set
from ..core.grasp import Grasp, as_grasp
from .result import QualityResult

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
    from ..programs.nearest_wrench import closure_distance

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


def signed_quality(
    grasp: Grasp,
    norm: str | ForceSet = "l1",
    method: str = "exact",
    *,
    distance_solver: str | Backend | None = None,
    **options: Any,
) -> QualityResult:
    r"""The signed quality :math:`Q_\pm` (see the module docstring).

    ``quality(grasp, norm, method, signed=True, **options)``, with a choice of backend for the
    distance program.

    Parameters
    ----------
    grasp : Grasp
    norm : {"l1", "linf"} or Weighted
    method : {"exact", "sampled", "hull"}
    distance_solver : str or Backend, optional
        The backend of the distance program (default: OSQP for pyramids, Clarabel for exact cones).
    **options
        The method's options (see :func:`~graspopt.methods.quality`).

    Examples
    --------
    Two fingers on the same side of a disc cannot hold it: they miss force closure by the wrench
    nearest to the origin they can reach.

    >>> from graspopt import Grasp
    >>> g = Grasp([[1, 0], [0.8, 0.6]], [[-1, 0], [-0.8, -0.6]], mu=0.2)
    >>> r = signed_quality(g, "l1")
    >>> r.force_closure, round(r.value, 6), r.lower <= r.value <= r.upper
    (False, -0.885438, True)
    >>> signed_quality(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)).value > 0
    True
    """
    from .evaluation import quality  # (evaluation imports this module for quality(signed=True))

    g = as_grasp(grasp)
    force_set = as_force_set(norm)
    return signed_result(quality(g, force_set, method, **options), g, force_set, distance_solver)


__all__ = ["MISSED_STATUSES", "signed_quality", "signed_result"]
