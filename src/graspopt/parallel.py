r"""Run a function over many items: serially, on a local process pool, or on a Dask cluster.

:func:`parallel_map` is the one scale-out primitive of graspopt; :func:`graspopt.quality_many` and
:mod:`graspopt.research.study` call it. Whatever runs the work, the answer is the list
``[func(x) for x in items]`` in the order of ``items``.

* ``client=None, processes=None`` (or 1), or a batch too small to be worth a pool: in-process, no
  overhead.
* ``processes=k > 1``: a local :class:`concurrent.futures.ProcessPoolExecutor` whose workers a
  fork server starts (``spawn`` on Windows; both are safe with threads, see :func:`start_method`),
  so ``func`` must be a picklable top-level function and the caller's main module must be
  importable (guard scripts with ``if __name__ == "__main__":``).
* ``client=`` a :class:`dask.distributed.Client`, or a scheduler address such as
  ``"tcp://HOST:8786"``: the items are sent in chunks to the cluster (``pip install
  "graspopt[dask]"``).

Items are grouped in chunks so one task carries many small evaluations; the default chunk size
gives each worker about four chunks, which amortises the per-task overhead and still balances load.
"""

from __future__ import annotations

import atexit
import importlib
import itertools
import math
import multiprocessing
import os
import pickle
import reprlib
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

from ._optional import optional_import
from .errors import InvalidGraspError, ParallelError

T = TypeVar("T")
R = TypeVar("R")

SERIAL_BELOW = 8
"""With fewer items than this, a local pool is not worth starting: the work runs in-process."""

CHUNKS_PER_WORKER = 4
"""Default number of chunks per worker (load balance against per-task overhead)."""

CONNECT_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler given by address."""


def progress_bar(total: int, enabled: bool, unit: str = "item") -> Any:
    """A tqdm bar on stderr with rate and ETA, or ``None`` when ``enabled`` is false."""
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, unit=unit, file=sys.stderr, dynamic_ncols=True)


def _run_chunk(func: Callable[[T], R], chunk: Sequence[T]) -> list[R]:
    """Apply ``func`` to every item of one chunk (a top-level function, so it pickles)."""
    return [func(item) for item in chunk]


def chunked(items: Iterable[T], size: int) -> list[list[T]]:
    """Consecutive chunks of ``items`` of length ``size`` (the last may be shorter).

    Examples
    --------
    >>> chunked([1, 2, 3, 4, 5], 2)
    [[1, 2], [3, 4], [5]]
    """
    return list(_chunks(items, size))


def _chunks(items: Iterable[T], size: int) -> Iterator[list[T]]:
    """:func:`chunked` as an iterator: each chunk's items are taken when it is asked for."""
    it = iter(items)
    while chunk := list(itertools.islice(it, size)):
        yield chunk


def default_chunksize(n_items: int, workers: int) -> int:
    r"""Chunk size giving each worker about :data:`CHUNKS_PER_WORKER` chunks.

    .. math:: \text{chunksize} = \max\Bigl(1, \Bigl\lceil \frac{N}{4 w} \Bigr\rceil\Bigr)

    Examples
    --------
    >>> default_chunksize(100, 2)
    13
    """
    return max(1, math.ceil(n_items / (CHUNKS_PER_WORKER * max(1, workers))))


def pool_size(processes: int | None) -> int | None:
    """``processes`` with ``-1`` read as every CPU (``os.cpu_count()``)."""
    return (os.cpu_count() or 1) if processes == -1 else processes


MAX_PROCESSES = 256
"""The most local worker processes a pool may have (a larger count is a typo, not a machine)."""


def _check_positive(name: str, value: int | None) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise InvalidGraspError(
            f"{name} must be a positive integer or None, got {reprlib.repr(value)}"
        )
    if name == "processes" and value > MAX_PROCESSES:
        raise InvalidGraspError(
            f"processes={value:,}: at most {MAX_PROCESSES} local worker processes "
            f"(this machine has {os.cpu_count() or 1} CPUs; -1 uses them all)"
        )


def check_scale_out(processes: int | None, chunksize: int | None = None) -> None:
    """Check a scale-out's ``processes`` and ``chunksize`` before any work.

    ``processes`` must be ``None``, ``-1`` or 1 .. :data:`MAX_PROCESSES`, ``chunksize`` ``None``
    or positive (the checks :func:`parallel_map` makes); otherwise an
    :class:`~graspopt.InvalidGraspError` says which.
    """
    _check_positive("processes", pool_size(processes))
    _check_positive("chunksize", chunksize)


def _serial(func: Callable[[T], R], items: Iterable[T], total: int, progress: bool) -> Iterator[R]:
    bar = progress_bar(total, progress)
    try:
        for item in items:
            yield func(item)
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()


_POOLS: dict[int, ProcessPoolExecutor] = {}
"""The local process pools, one per worker count, started on first use and reused (a worker
process imports graspopt once, not once per call)."""


WORKER_PRELOAD = ("graspopt.methods._pipeline",)
"""What a fork server imports once, before it forks the workers (everything ``quality_many`` sends
to a worker; other tasks import their own modules in the worker on first use)."""


def start_method() -> str:
    """``"forkserver"`` where the OS has it, else ``"spawn"`` (Windows).

    Both are safe with threads, unlike ``fork``. A fork server is one fresh interpreter that
    imports numpy and graspopt (:data:`WORKER_PRELOAD`) once and forks each worker from itself, so
    a worker is ready in milliseconds; a spawned worker starts Python and imports them itself.
    """
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def shared_pool(workers: int) -> ProcessPoolExecutor:
    """The shared pool of ``workers`` worker processes.

    The pool is started on first use, by :func:`start_method`.
    """
    pool = _POOLS.get(workers)
    if pool is None:
        context = multiprocessing.get_context(start_method())
        if context.get_start_method() == "forkserver":
            context.set_forkserver_preload(list(WORKER_PRELOAD))  # (before the server starts)
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
        _POOLS[workers] = pool
    return pool


def _preload(modules: Sequence[str]) -> None:
    """Import ``modules`` in a worker (the task a pool is started with)."""
    for name in modules:
        importlib.import_module(name)


def start_workers(processes: int | None, modules: Sequence[str] = ()) -> None:
    """Start the shared pool's workers now, each importing ``modules``, without waiting for them.

    A new pool takes a tenth of a second or more before its first worker can run anything (a
    fork server, or each spawned worker, starts Python and imports numpy and graspopt). A caller
    that will hand work to the pool calls this first: the workers start in a background thread
    while the caller prepares the work (``processes`` as for :func:`parallel_map`; ``None`` or 1
    starts nothing).
    """
    workers = pool_size(processes)
    _check_positive("processes", workers)
    if workers is None or workers == 1:
        return
    pool = shared_pool(workers)
    threading.Thread(
        target=_submit_preloads, args=(pool, workers, tuple(modules)), daemon=True
    ).start()


def _submit_preloads(pool: ProcessPoolExecutor, workers: int, modules: tuple[str, ...]) -> None:
    try:
        for _ in range(workers):  # (each submit to a pool without an idle worker starts one)
            pool.submit(_preload, modules)
    except RuntimeError:  # (the pool was shut down meanwhile: the work will start a new one)
        pass


def shutdown_pools() -> None:
    """Stop the shared pools' worker processes (also done at exit)."""
    while _POOLS:
        _, pool = _POOLS.popitem()
        pool.shutdown(wait=True, cancel_futures=True)


atexit.register(shutdown_pools)


def _local_pool(
    func: Callable[[T], R], items: Iterable[T], processes: int, chunksize: int, progress: bool
) -> Iterator[R]:
    source = _chunks(items, chunksize)
    chunks: list[list[T]] = []  # chunks made so far
    done = 0  # chunks already handed to the caller
    retried = False
    while True:
        try:
            pool = shared_pool(processes)
            futures = [pool.submit(_run_chunk, func, chunk) for chunk in chunks[done:]]
            for chunk in source:  # (each made as it is sent: the workers start on the first)
                chunks.append(chunk)
                futures.append(pool.submit(_run_chunk, func, chunk))
            for chunk_results in _chunk_results(futures, chunks[done:], progress and not retried):
                yield from chunk_results
                done += 1
            return
        except BrokenProcessPool as exc:  # a worker died (killed, out of memory)
            _POOLS.pop(processes, None)
            if retried:
                raise ParallelError(f"the local process pool failed: {exc}") from exc
            retried = True  # (start afresh once, with the chunks not yet delivered)
        except (pickle.PicklingError, AttributeError, TypeError) as exc:
            if isinstance(exc, pickle.PicklingError) or "pickle" in str(exc).lower():
                raise ParallelError(
                    f"cannot send {getattr(func, '__name__', func)!r} to worker processes: give "
                    f"a top-level function of an importable module ({exc})"
                ) from exc
            raise
        except OSError as exc:  # could not start processes
            _POOLS.pop(processes, None)
            raise ParallelError(f"the local process pool failed: {exc}") from exc


def _chunk_results(
    futures: Sequence[Any], chunks: Sequence[Sequence[Any]], progress: bool
) -> Iterator[list[Any]]:
    """Each future's chunk of results, in order, advancing a bar per chunk."""
    bar = progress_bar(sum(len(c) for c in chunks), progress)
    try:
        for future, chunk in zip(futures, chunks, strict=True):
            yield future.result()
            if bar is not None:
                bar.update(len(chunk))
    finally:
        if bar is not None:
            bar.close()


def check_scheduler_address(address: str) -> str:
    """``address`` if it is a Dask scheduler address; otherwise an error saying why.

    A scheduler address is ``tcp://HOST:PORT``, ``HOST:PORT``, or another scheme Dask knows; the
    error is an :class:`~graspopt.InvalidGraspError`. Nothing is contacted: call it before long
    work, so a typo fails at once.
    """
    addressing = optional_import("distributed.comm.addressing", "running on a Dask cluster")
    if not isinstance(address, str) or not address.strip():
        raise InvalidGraspError(
            f"a Dask scheduler address is text like tcp://HOST:8786, got {address!r}"
        )
    try:
        scheme, _ = addressing.parse_address(address)
        if scheme != "inproc":
            host, port = addressing.get_address_host_port(address)
            if not host or not 0 < int(port) < 2**16:
                raise ValueError("a host and a port in 1..65535 are needed")
    except (ValueError, TypeError) as exc:
        raise InvalidGraspError(
            f"{address!r} is not a Dask scheduler address like tcp://HOST:8786 ({exc})"
        ) from None
    return address


def _dask_client(client: Any) -> tuple[Any, bool]:
    """A ``dask.distributed.Client`` for ``client`` and whether we created it (then we close it)."""
    distributed = optional_import("dask.distributed", "running on a Dask cluster")
    if isinstance(client, str):
        check_scheduler_address(client)
        try:
            return distributed.Client(client, timeout=CONNECT_TIMEOUT), True
        except (OSError, TimeoutError) as exc:
            raise ParallelError(
                f"cannot connect to the Dask scheduler at {client!r} "
                f"within {CONNECT_TIMEOUT:g} s: {exc}"
            ) from exc
    if isinstance(client, distributed.Client):
        return client, False
    raise InvalidGraspError(
        f"client must be a dask.distributed.Client or a scheduler address 'tcp://HOST:PORT', "
        f"got {type(client).__name__}"
    )


def _dask_workers(client: Any) -> int:
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # a client that cannot tell: assume one worker thread
        return 1


def _dask(
    func: Callable[[T], R], items: Sequence[T], client: Any, chunksize: int | None, progress: bool
) -> Iterator[R]:
    dask_client, owned = _dask_client(client)
    try:
        size = chunksize or default_chunksize(len(items), _dask_workers(dask_client))
        chunks = chunked(items, size)
        futures = [dask_client.submit(_run_chunk, func, chunk, pure=False) for chunk in chunks]
        for chunk_results in _chunk_results(futures, chunks, progress):
            yield from chunk_results
    finally:
        if owned:
            dask_client.close()


def parallel_map(
    func: Callable[[T], R],
    items: Iterable[T],
    *,
    client: Any = None,
    processes: int | None = None,
    chunksize: int | None = None,
    progress: bool = False,
    min_items: int = SERIAL_BELOW,
) -> list[R]:
    """``[func(x) for x in items]``, in order, possibly on a process pool or a Dask cluster.

    Parameters
    ----------
    func : callable
        A picklable top-level function of one argument (for pools and clusters).
    items : iterable
        The arguments; materialised into a list first.
    client : dask.distributed.Client or str, optional
        Run on this Dask cluster (a client or a scheduler address ``"tcp://HOST:8786"``; an address
        opens a client that is closed at the end). Takes precedence over ``processes``.
    processes : int, optional
        Number of local worker processes. ``None`` or 1 runs in-process; so does a batch of fewer
        than ``min_items`` items (default :data:`SERIAL_BELOW`). ``-1`` uses every CPU
        (``os.cpu_count()``). The pool is started on first use and reused by later calls
        (:func:`shared_pool`).
    chunksize : int, optional
        Items per task; default from :func:`default_chunksize`.
    progress : bool
        Draw a progress bar on stderr (advanced per chunk on pools and clusters).

    Returns
    -------
    list
        ``func(item)`` for every item, in the order of ``items``. An exception raised by ``func``
        propagates unchanged (the first one, in item order).

    Examples
    --------
    >>> parallel_map(abs, [-1, 2, -3])
    [1, 2, 3]
    >>> parallel_map(abs, range(-20, 0), processes=2)[:3]
    [20, 19, 18]
    """
    return list(
        parallel_imap(
            func,
            items,
            client=client,
            processes=processes,
            chunksize=chunksize,
            progress=progress,
            min_items=min_items,
        )
    )


def parallel_imap(
    func: Callable[[T], R],
    items: Iterable[T],
    *,
    client: Any = None,
    processes: int | None = None,
    chunksize: int | None = None,
    progress: bool = False,
    min_items: int = SERIAL_BELOW,
    count: int | None = None,
) -> Iterator[R]:
    """:func:`parallel_map` as an iterator: the results in order.

    Each chunk's results come as soon as it is done, so the caller can work on them while the
    workers compute the rest. The arguments are checked when it is called; the work starts when
    it is first advanced.

    With ``count`` (the number of items), ``items`` is not materialised first but taken as the
    work is handed out, so that making the items (stacking arrays, say) overlaps the workers'
    computing them (a Dask cluster still gets the list).

    Examples
    --------
    >>> next(parallel_imap(abs, [-4, 5]))
    4
    """
    seq: Iterable[T] = list(items) if count is None else items
    total = len(seq) if isinstance(seq, list) else count
    processes = pool_size(processes)
    _check_positive("processes", processes)
    _check_positive("chunksize", chunksize)
    if not isinstance(total, int) or isinstance(total, bool) or total < 0:
        raise InvalidGraspError(f"count must be a whole number >= 0, got {reprlib.repr(count)}")
    if total == 0:
        return iter(())
    if client is not None:
        return _dask(func, list(seq), client, chunksize, progress)
    if processes is None or processes == 1 or total < min_items:
        return _serial(func, seq, total, progress)
    size = chunksize or default_chunksize(total, processes)
    return _local_pool(func, seq, processes, size, progress)


__all__ = [
    "CHUNKS_PER_WORKER",
    "SERIAL_BELOW",
    "check_scale_out",
    "check_scheduler_address",
    "chunked",
    "default_chunksize",
    "parallel_imap",
    "parallel_map",
    "pool_size",
    "progress_bar",
    "shared_pool",
    "shutdown_pools",
    "start_workers",
]
