"""Many grasps at once: :func:`quality_many` and its result, :class:`QualityBatch`."""

from __future__ import annotations

import gc
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from ..core.arrays import check_option, id_strings
from ..core.forcesets import ForceSet, as_force_set
from ..core.grasp import Grasp, as_grasp
from ..errors import GraspOptError, InvalidGraspError
from ..parallel import SERIAL_BELOW, parallel_imap, parallel_map, pool_size, start_workers
from .compiled import LoopSettings, handles, job_members, results_of, run_stack_job, stack_job
from .evaluation import DEFAULT_METHOD, check_method_options, quality
from .exact import MAX_ITERATIONS, TIME_LIMIT
from .polytope_step import DEFAULT_KERNEL
from .result import QualityResult
from .signed import signed_result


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


SERIAL_CHUNK = 1024
"""Grasps per call of the compiled loop in-process (bounds the arrays, paces the progress bar)."""

POOL_CHUNK = 64
"""The smallest job of the compiled loop on a process pool or Dask (their jobs are guided: see
:func:`~.compiled.job_members`)."""


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for the block (and back on after, if it was on).

    Building tens of thousands of results makes as many tracked objects, none of them in a cycle,
    and the collector's passes over them cost about 2 us a 4 x 8 L1 grasp (a tenth of a batch).
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _compiled_loop_asked(method: str, options: dict[str, Any]) -> bool:
    """Whether ``quality`` would run the grasps the compiled loop :func:`~.compiled.handles` on
    it with these settings (see ``exact_method``)."""
    kernel = options.get("kernel") or DEFAULT_KERNEL
    return method == "exact" and kernel == "compiled" and options.get("solver") is None


def _compiled_batch(
    grasps: list[Grasp],
    force_set: ForceSet,
    options: dict[str, Any],
    processes: int | None,
    client: Any,
    progress: bool,
) -> list[QualityResult]:
    """The compiled loop over many grasps: stacked by shape into jobs, run in-process, on the
    shared process pool or on Dask; each job is a :class:`~.compiled.StackJob` (arrays only, cheap
    to send), and the results are built here."""
    start = time.perf_counter()
    settings = LoopSettings.of(
        options.get("tol"),
        options.get("max_iterations", MAX_ITERATIONS),
        options.get("time_limit", TIME_LIMIT),
    )
    workers = 1 if client is None and not processes else max(1, pool_size(processes) or 2)
    members = job_members(grasps, SERIAL_CHUNK if workers == 1 else POOL_CHUNK, workers)
    chosen = [[grasps[k] for k in job] for job in members]
    solved, factor = force_set.normalized()
    outcomes = parallel_imap(  # (each job is stacked as it is sent; its results are built here
        run_stack_job,  # while the next ones run)
        (stack_job(job, solved, settings) for job in chosen),
        client=client,
        processes=processes,
        chunksize=1,
        progress=progress,
        min_items=2,
        count=len(chosen),
    )
    results: list[QualityResult | None] = [None] * len(grasps)
    for indices, job, out in zip(members, chosen, outcomes, strict=True):
        with _collector_paused():
            built = results_of(job, solved, out, settings, start)
        for k, r in zip(indices, built, strict=True):
            results[k] = r if factor == 1.0 else r.scaled(factor)
    return [r for r in results if r is not None]


def _evaluated(
    evaluate: Callable[[], QualityResult], errors: str, norm: str | ForceSet, method: str
) -> QualityResult:
    """``evaluate()``; with ``errors="record"`` a graspopt error becomes a :func:`failed_result`."""
    if errors == "raise":
        return evaluate()
    try:
        return evaluate()
    except GraspOptError as exc:
        return failed_result(norm, method, str(exc))


def _signed(result: QualityResult, grasp: Grasp, force_set: ForceSet, errors: str) -> QualityResult:
    """:func:`~.signed.signed_result`, a failed distance recorded as for :func:`_evaluated`."""
    return _evaluated(
        lambda: signed_result(result, grasp, force_set), errors, result.norm, result.method
    )


@dataclass(frozen=True)
class _Evaluation:
    """A picklable task: :func:`quality` of one grasp under fixed settings."""

    norm: str | ForceSet
    method: str
    options: dict[str, Any]
    errors: str

    def __call__(self, grasp: Grasp) -> QualityResult:
        return _evaluated(
            lambda: quality(grasp, self.norm, self.method, **self.options),
            self.errors,
            self.norm,
            self.method,
        )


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
    signed: bool = False,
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
    signed : bool
        As for :func:`quality`: a grasp certified not force closure gets minus the distance by
        which it misses (one distance program each, in this process, after the batch).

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
    try:
        items: Sequence[Grasp] = [as_grasp(g) for g in grasps]
    except TypeError:  # (a 0-d array is Iterable but cannot be iterated)
        raise InvalidGraspError(
            f"quality_many takes a list of grasps, got a {type(grasps).__name__}"
        ) from None
    names = None if ids is None else id_strings(ids, len(items))
    force_set = as_force_set(norm)
    check_method_options(method, options)
    check_option("errors", errors, ERROR_MODES)
    if signed:
        from ..programs.nearest_wrench import normal_force_rows

        normal_force_rows(force_set, 1)  # (a set without a distance is refused before any work)
    start = time.perf_counter()
    compiled_loop = _compiled_loop_asked(method, options)
    if client is None and len(items) >= SERIAL_BELOW:  # (workers start while the jobs are made)
        start_workers(processes, [run_stack_job.__module__ if compiled_loop else __name__])
    results: list[QualityResult | None] = [None] * len(items)
    compiled = [k for k, g in enumerate(items) if handles(g, force_set)] if compiled_loop else []
    if compiled:
        chosen = [items[k] for k in compiled]
        for k, r in zip(
            compiled,
            _compiled_batch(chosen, force_set, options, processes, client, progress),
            strict=True,
        ):
            results[k] = r
    rest = [k for k in range(len(items)) if results[k] is None]
    if rest:
        task = _Evaluation(norm, method, options, errors)
        evaluated = parallel_map(
            task,
            [items[k] for k in rest],
            client=client,
            processes=processes,
            chunksize=chunksize,
            progress=progress,
        )
        for k, r in zip(rest, evaluated, strict=True):
            results[k] = r
    if signed:
        results = [
            _signed(r, g, force_set, errors) if r is not None else None
            for r, g in zip(results, items, strict=True)
        ]
    batch = QualityBatch(r for r in results if r is not None)
    batch.seconds = time.perf_counter() - start
    batch.workers = 1 if client is None and not processes else (processes or 0)
    batch.ids = names
    return batch
