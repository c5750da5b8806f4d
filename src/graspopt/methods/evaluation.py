"""The entry point of the quality measures: :func:`quality` dispatches to one module per method."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..core.arrays import check_option
from ..core.forcesets import ForceSet, as_force_set
from ..core.grasp import Grasp, as_grasp
from ..errors import InvalidGraspError
from .exact import exact_quality
from .hull import hull_quality
from .result import QualityResult
from .sampled import sampled_quality

Method = Callable[..., QualityResult]

METHODS: dict[str, Method] = {
    "exact": exact_quality,
    "sampled": sampled_quality,
    "hull": hull_quality,
}
DEFAULT_METHOD = "exact"

_OPTIONS = {
    "exact": {"tol", "max_iterations", "solver"},
    "sampled": {"directions", "solver"},
    "hull": {"limit"},
}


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
    method : {"exact", "sampled", "hull"}
        ``"exact"`` (default) is certified (``lower <= Q <= upper`` within ``tol``);
        ``"sampled"`` an upper bound from ``directions`` LQ programs; ``"hull"`` the reference.
    **options
        ``exact``: ``tol``, ``max_iterations``, ``solver`` (evaluate the support function by a
        program on that backend instead of the closed form); ``sampled``: ``directions``,
        ``solver``; ``hull``: ``limit``.

    Examples
    --------
    >>> from graspopt import Grasp, quality
    >>> g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    >>> round(quality(g, "l1").value, 6)
    0.333333
    >>> quality(g, "linf", method="hull").value >= quality(g, "l1").value
    True
    """
    g = as_grasp(grasp)
    force_set = as_force_set(norm)
    check_method_options(method, options)
    return METHODS[method](g, force_set, **options)


def check_method_options(method: str, options: dict[str, Any]) -> None:
    """Raise :class:`~graspopt.InvalidGraspError` unless ``method`` exists and takes ``options``."""
    check_option("method", method, tuple(METHODS))
    unknown = set(options) - _OPTIONS[method]
    if unknown:
        raise InvalidGraspError(
            f"method={method!r} takes no option {', '.join(sorted(unknown))}; "
            f"its options are {', '.join(sorted(_OPTIONS[method]))}"
        )


__all__ = ["DEFAULT_METHOD", "METHODS", "check_method_options", "quality"]
