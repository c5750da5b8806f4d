"""Many grasps at once: :func:`quality_many` and its result, :class:`QualityBatch`."""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from ..core.arrays import check_option
from ..core.forcesets import ForceSet, as_force_set
from ..core.grasp import Grasp, as_grasp
from ..errors import GraspOptError, InvalidGraspError
from ..parallel import parallel_map
from .evaluation import DEFAULT_METHOD, check_method_options, quality
from .result import QualityResult


class QualityBatch(list[QualityResult]):
    """The results of :func:`quality_many`: a list of :class:`QualityResult` with timing.

    ``ids`` names the grasps (default their index); :meth:`to_frame` gives one row per grasp.
    """

    seconds: float = 0.0
    workers: int = 1
    ids: list[str] | None = None

    @property
    def throughput(self) -> float:
        """Grasps evaluated per second of wall time."""
        return len(self) / self.seconds if self.seconds > 0 else float("inf")

    def names(self) -> list[str]:
        """The grasps' ids (their indices as text when none were given)."""
        return list(self.ids) if self.ids is not None else [str(k) for k in range(len(self))]

    def to_frame(self) -> Any:
        """A pandas DataFrame with one row per grasp, indexed by ``id``, scalar columns only
        (see :meth:`QualityResult.summary`)."""
        import pandas as pd

        rows = [r.summary() for r in self]
        frame = pd.DataFrame(rows, index=pd.Index(self.names(), name="id"))
        frame.insert(0, "index", range(len(self)))
        return frame

    def __repr__(self) -> str:
        if not self:
            return "QualityBatch(0 results)"
        statuses: dict[str, int] = {}
        for r in self:
            statuses[r.status] = statuses.get(r.status, 0) + 1
        counts = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items(), key=lambda x: -x[1]))
        values = sorted(r.value for r in self)
        median = values[len(values) // 2]
        return (
            f"QualityBatch({len(self)} results: {counts}; Q median {median:.6g} in "
            f"[{values[0]:.6g}, {values[-1]:.6g}]; {self.seconds:.3g} s, "
            f"{self.throughput:,.0f} grasps/s)"
        )


ERROR_MODES = ("raise", "record")


def failed_result(norm: str | ForceSet, method: str, message: str) -> QualityResult:
    """The result recorded for a grasp whose evaluation raised (``status="error"``, NaN values)."""
    nan = float("nan")
    name = norm.name if isinstance(norm, ForceSet) else str(norm).lower()
    return QualityResult(
        nan, nan, nan, False, name, method, status="error", details={"error": message}
    )


@dataclass(frozen=True)
class _Evaluation:
    """A picklable task: :func:`quality` of one grasp under fixed settings."""

    norm: str | ForceSet
    method: str
    options: dict[str, Any]
    errors: str

    def __call__(self, grasp: Grasp) -> QualityResult:
        if self.errors == "raise":
            return quality(grasp, self.norm, self.method, **self.options)
        try:
            return quality(grasp, self.norm, self.method, **self.options)
        except GraspOptError as exc:
            return failed_result(self.norm, self.method, str(exc))


def quality_many(
    grasps: Iterable[Grasp],
    norm: str | ForceSet = "l1",
    method: str = DEFAULT_METHOD,
    *,
    processes: int | None = None,
    client: Any = None,
    chunksize: int | None = None,
    progress: bool = False,
    ids: Sequence[str] | None = None,
    errors: str = "raise",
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
        Draw a progress bar (tqdm) on stderr.
    ids : sequence of str, optional
        Names of the grasps, kept in :attr:`QualityBatch.ids` (and the frame's index).
    errors : {"raise", "record"}
        ``"record"`` turns a grasp whose evaluation raises a graspopt error into a result with
        ``status="error"``, NaN values and the message in ``details["error"]``; the others go on.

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
    if isinstance(grasps, Grasp) or not isinstance(grasps, Iterable):
        raise InvalidGraspError(
            f"quality_many takes a list of grasps, got a {type(grasps).__name__}; "
            "use quality(grasp) for one grasp, or quality_many([grasp])"
        )
    items: Sequence[Grasp] = [as_grasp(g) for g in grasps]
    if ids is not None and (isinstance(ids, str) or not isinstance(ids, Sequence)):
        raise InvalidGraspError(f"ids must be a sequence of names, got {type(ids).__name__}")
    if ids is not None and len(ids) != len(items):
        raise InvalidGraspError(f"{len(ids)} ids for {len(items)} grasps")
    as_force_set(norm)
    check_method_options(method, options)
    check_option("errors", errors, ERROR_MODES)
    start = time.perf_counter()
    task = _Evaluation(norm, method, options, errors)
    results = parallel_map(
        task, items, client=client, processes=processes, chunksize=chunksize, progress=progress
    )
    batch = QualityBatch(results)
    batch.seconds = time.perf_counter() - start
    batch.workers = 1 if client is None and not processes else (processes or 0)
    batch.ids = None if ids is None else [str(i) for i in ids]
    return batch
