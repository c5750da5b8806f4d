"""Grasp quality measures: one module per method, one entry point :func:`quality`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..contacts import check_option
from ..forcesets import ForceSet, as_force_set
from ..grasp import Grasp, as_grasp
from ..results import QualityResult
from .hull import HULL_POINT_LIMIT, hull_quality

Method = Callable[..., QualityResult]

METHODS: dict[str, Method] = {"hull": hull_quality}
DEFAULT_METHOD = "hull"


def quality(
    grasp: Grasp, norm: str | ForceSet = "l1", method: str = DEFAULT_METHOD, **options: Any
) -> QualityResult:
    r"""The quality Q of a grasp: the radius of the largest origin-centred ball in its wrench set.

    .. math:: Q = \min_{\|u\| = 1} h_W(u), \qquad h_W(u) = \max_{w \in W} u^\top w,

    and 0 when the grasp is not force closure.

    Parameters
    ----------
    grasp : Grasp
    norm : {"l1", "linf"} or ForceSet
        ``"l1"`` bounds the total normal force (the paper's :math:`Q_1`), ``"linf"`` each finger's
        normal force (:math:`Q_\infty`); a :class:`~graspopt.ForceSet` gives any polyhedral bound.
    method : str
        One of :data:`METHODS`: ``"hull"`` is the convex-hull reference.
    **options
        Passed to the method (e.g. ``limit=`` for the hull).

    Examples
    --------
    >>> from graspopt import Grasp, quality
    >>> g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    >>> round(quality(g, "l1", method="hull").value, 6)
    0.333333
    """
    g = as_grasp(grasp)
    force_set = as_force_set(norm)
    check_option("method", method, tuple(METHODS))
    return METHODS[method](g, force_set, **options)


__all__ = ["HULL_POINT_LIMIT", "METHODS", "hull_quality", "quality"]
