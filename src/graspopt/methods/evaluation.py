"""The entry point of the quality measures: :func:`quality` dispatches to one module per method."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from ..core.arrays import check_option
from ..core.forcesets import ForceSet, LInf, as_force_set
from ..core.grasp import Grasp, as_grasp
from ..core.tolerances import FORCE_CLOSURE_RTOL
from ..errors import InvalidGraspError
from .compiled import handles, solve_compiled
from .exact import exact_quality
from .hull import hull_quality
from .polytope_step import DEFAULT_KERNEL
from .result import QualityResult
from .sampled import sampled_quality
from .signed import signed_result

Method = Callable[..., QualityResult]


def exact_method(grasp: Grasp, force_set: ForceSet, **options: Any) -> QualityResult:
    """``method="exact"``: the whole loop compiled where it can run (:mod:`.compiled`: polyhedral
    sets under L1, L∞ or weighted bounds, closed-form support, the compiled kernel), else the
    Python loop of :func:`~.exact.exact_quality`."""
    kernel = options.get("kernel") or DEFAULT_KERNEL
    if kernel == "compiled" and options.get("solver") is None and handles(grasp, force_set):
        loop_options = {k: v for k, v in options.items() if k not in ("kernel", "solver")}
        return solve_compiled([grasp], force_set, **loop_options)[0]
    return exact_quality(grasp, force_set, **options)


METHODS: dict[str, Method] = {
    "exact": exact_method,
    "sampled": sampled_quality,
    "hull": hull_quality,
}
DEFAULT_METHOD = "exact"

_OPTIONS = {
    "exact": {"tol", "max_iterations", "time_limit", "solver", "kernel"},
    "sampled": {"directions", "solver"},
    "hull": {"limit"},
}


def quality(
    grasp: Grasp,
    norm: str | ForceSet = "l1",
    method: str = DEFAULT_METHOD,
    *,
    signed: bool = False,
    **options: Any,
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
    signed : bool
        Report a grasp that is certified not force closure with minus the distance by which it
        misses (:mod:`graspopt.methods.signed`; L1, L∞ and Weighted force sets) instead of 0.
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
    >>> one_side = Grasp([[1, 0], [0.8, 0.6]], [[-1, 0], [-0.8, -0.6]], mu=0.2)
    >>> quality(one_side, "l1").value, round(quality(one_side, "l1", signed=True).value, 6)
    (0.0, -0.885438)
    """
    g = as_grasp(grasp)
    force_set = as_force_set(norm)
    check_method_options(method, options)
    solved, factor = force_set.normalized()
    result = METHODS[method](g, solved, **options)
    if factor != 1.0:
        result = result.scaled(factor)
    if isinstance(force_set, LInf) and result.status != "error":
        result = _verdict_of_l1(result, g, method, options)
    return signed_result(result, g, force_set) if signed else result


def _verdict_of_l1(
    result: QualityResult, grasp: Grasp, method: str, options: dict[str, Any]
) -> QualityResult:
    r"""The L∞ result with the force-closure verdict of L1 where its own bracket cannot tell.

    Force closure is one property of a grasp, so every entry point must agree on it. Since
    :math:`W_{L_1} \subseteq W_{L_\infty} \subseteq n\,W_{L_1}`, :math:`Q_\infty/n \le Q_1 \le
    Q_\infty`: an L∞ bracket with ``lower / n > tau`` or ``upper <= tau`` decides the verdict as
    L1 would; in between (a grasp within a factor n of the tolerance) L1 is asked.
    """
    tau = FORCE_CLOSURE_RTOL
    scaled_lower = float(result.details.get("scaled_lower", 0.0))
    scaled_upper = float(result.details.get("scaled_upper", math.inf))
    decided = scaled_lower / grasp.n_contacts > tau or scaled_upper <= tau
    if decided or result.status != "optimal":  # (a run stopped early stays undecided)
        return result
    l1_options = {k: v for k, v in options.items() if k in ("solver",)}
    l1 = quality(grasp, "l1", "exact" if method == "sampled" else method, **l1_options)
    if l1.force_closure is not False:
        return replace(
            result,
            force_closure=l1.force_closure
            if result.force_closure is None
            else result.force_closure,
        )
    details = {
        **result.details,
        "reason": f"Q1 = {l1.upper:.3g} is not above the force-closure "
        f"tolerance {tau:.3g}: near the boundary the L1 verdict decides",
    }
    return replace(
        result,
        value=0.0,
        lower=0.0,
        force_closure=False,
        status="not_force_closure",
        details=details,
    )


def force_closure(grasp: Grasp, solver: str | None = None) -> bool | None:
    """Whether the grasp is force closure: its contact forces can resist every wrench.

    The verdict of the exact L1 quality, ``quality(grasp, "l1", solver=solver).force_closure``:
    ``True`` when :math:`Q_1` is certified above the force-closure tolerance :math:`\tau`
    (:data:`graspopt.core.tolerances.FORCE_CLOSURE_RTOL`, on the scaled set), ``False`` when it is not, ``None`` in the
    rare case a run stops early with a bracket across :math:`\tau`. :func:`quality` with any norm
    gives the same verdict. (The interiority program of :mod:`graspopt.programs.closure` measures
    another margin; it serves the exact method on curved sets.)

    Examples
    --------
    >>> from graspopt import Grasp
    >>> force_closure(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5))
    True
    >>> force_closure(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.0))
    False
    """
    options: dict[str, Any] = {} if solver is None else {"solver": solver}
    return quality(as_grasp(grasp), "l1", **options).force_closure


def check_method_options(method: str, options: dict[str, Any]) -> None:
    """Raise :class:`~graspopt.InvalidGraspError` unless ``method`` exists and takes ``options``."""
    check_option("method", method, tuple(METHODS))
    unknown = set(options) - _OPTIONS[method]
    if unknown:
        raise InvalidGraspError(
            f"method={method!r} takes no option {', '.join(sorted(unknown))}; "
            f"its options are {', '.join(sorted(_OPTIONS[method]))}"
        )


__all__ = ["DEFAULT_METHOD", "METHODS", "check_method_options", "force_closure", "quality"]
