"""Grasp quality measures: one module per method, one entry point :func:`quality`.

========== ============================================================ =====================
method     what                                                         answer
========== ============================================================ =====================
``exact``  expanding inner polytope on the support function (default)   certified bracket
``sampled`` minimum of the LQ program over a fixed direction set        upper bound
``hull``   qhull on the paper's point sets (the reference)               exact, small problems
========== ============================================================ =====================
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from ..contacts import check_option
from ..errors import InvalidGraspError
from ..forcesets import ForceSet, as_force_set
from ..grasp import Grasp, as_grasp
from ..results import QualityResult
from .exact import exact_quality
from .hull import HULL_POINT_LIMIT, hull_quality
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
    check_option("method", method, tuple(METHODS))
    unknown = set(options) - _OPTIONS[method]
    if unknown:
        raise InvalidGraspError(
            f"method={method!r} takes no option {', '.join(sorted(unknown))}; "
            f"its options are {', '.join(sorted(_OPTIONS[method]))}"
        )
    return METHODS[method](g, force_set, **options)


class QualityBatch(list[QualityResult]):
    """The results of :func:`quality_many`: a list of :class:`QualityResult` with timing."""

    seconds: float = 0.0
    workers: int = 1

    @property
    def throughput(self) -> float:
        """Grasps evaluated per second of wall time."""
        return len(self) / self.seconds if self.seconds > 0 else float("inf")


def _evaluate(item: tuple[Grasp, str | ForceSet, str, dict[str, Any]]) -> QualityResult:
    grasp, norm, method, options = item
    return quality(grasp, norm, method, **options)


def quality_many(
    grasps: Iterable[Grasp],
    norm: str | ForceSet = "l1",
    method: str = DEFAULT_METHOD,
    *,
    processes: int | None = None,
    client: Any = None,
    chunksize: int | None = None,
    progress: bool = False,
    **options: Any,
) -> QualityBatch:
    """:func:`quality` over many grasps, in-process, on a local process pool, or on Dask.

    Parameters
    ----------
    grasps : iterable of Grasp
    norm, method, **options
        As for :func:`quality`.
    processes : int, optional
        Local worker processes (``-1``: all CPUs); default in-process.
    client : dask.distributed.Client or str, optional
        A Dask client or scheduler address (``pip install "graspopt[dask]"``).
    chunksize : int, optional
        Grasps per task.
    progress : bool
        Draw a progress bar on stderr.

    Returns
    -------
    QualityBatch
        The results in the order of ``grasps``, with ``seconds`` and ``throughput``.

    Examples
    --------
    >>> from graspopt import examples
    >>> batch = quality_many([examples.paper_triangle(), examples.sphere_tetrahedron()], "l1")
    >>> [round(r.value, 4) for r in batch]
    [0.0721, 0.343]
    """
    from ..parallel import parallel_map

    items: Sequence[Grasp] = [as_grasp(g) for g in grasps]
    as_force_set(norm)
    check_option("method", method, tuple(METHODS))
    start = time.perf_counter()
    work = [(g, norm, method, options) for g in items]
    results = parallel_map(
        _evaluate, work, client=client, processes=processes, chunksize=chunksize, progress=progress
    )
    batch = QualityBatch(results)
    batch.seconds = time.perf_counter() - start
    batch.workers = 1 if client is None and not processes else (processes or 0)
    return batch


__all__ = [
    "DEFAULT_METHOD",
    "HULL_POINT_LIMIT",
    "METHODS",
    "QualityBatch",
    "exact_quality",
    "hull_quality",
    "quality",
    "quality_many",
    "sampled_quality",
]
