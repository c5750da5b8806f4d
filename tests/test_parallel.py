"""parallel_map: order, in-process fast path, local process pool, Dask cluster, errors."""

from __future__ import annotations

import gc
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import graspopt
from graspopt import examples, parallel
from graspopt.errors import InvalidGraspError, MissingDependencyError, ParallelError
from graspopt.methods import _pipeline as pipeline
from graspopt.methods.exact._compiled import job_members
from graspopt.parallel import (
    SERIAL_BELOW,
    chunked,
    default_chunksize,
    parallel_imap,
    parallel_map,
    progress_bar,
)


def square_with_pid(x: int) -> tuple[int, int]:
    """A top-level (picklable) function that also says which process ran it."""
    return x * x, os.getpid()


def fail_on_seven(x: int) -> int:
    if x == 7:
        raise ValueError(f"item {x} is bad")
    return x


def test_serial_keeps_order_and_runs_in_process() -> None:
    items = list(range(SERIAL_BELOW + 5))
    out = parallel_map(square_with_pid, items)
    assert [v for v, _ in out] == [x * x for x in items]
    assert {pid for _, pid in out} == {os.getpid()}


def test_small_batch_skips_the_pool() -> None:
    items = list(range(SERIAL_BELOW - 1))
    out = parallel_map(square_with_pid, items, processes=2)
    assert {pid for _, pid in out} == {os.getpid()}


def test_empty_input() -> None:
    assert parallel_map(square_with_pid, [], processes=2) == []


def test_process_pool_matches_serial_in_order() -> None:
    items = list(range(-15, 25))
    out = parallel_map(square_with_pid, items, processes=2, chunksize=3)
    assert [v for v, _ in out] == [x * x for x in items]
    assert os.getpid() not in {pid for _, pid in out}


def test_process_pool_runs_graspopt_quality() -> None:
    grasps = [examples.antipodal_pair(mu=0.1 + 0.05 * k) for k in range(SERIAL_BELOW + 2)]
    local = [graspopt.quality(g, "l1", method="hull").value for g in grasps]
    pooled = parallel_map(_hull_l1, grasps, processes=2)
    assert pooled == local


def _hull_l1(grasp: graspopt.Grasp) -> float:
    return graspopt.quality(grasp, "l1", method="hull").value


@pytest.mark.parametrize("enabled", [True, False])
def test_quality_many_leaves_the_garbage_collector_as_it_found_it(
    enabled: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    # (the compiled batch pauses the collector while it builds results: it must be as before
    # after, and after an error raised while it is paused)
    rng = np.random.default_rng(3)
    grasps = [examples.random_grasp(rng, 4) for _ in range(pipeline.PAUSE_COLLECTOR_FROM)]
    (gc.enable if enabled else gc.disable)()
    try:
        assert len(graspopt.quality_many(grasps, "l1")) == len(grasps)
        assert gc.isenabled() is enabled
        assert len(graspopt.quality_many(grasps[:5], "linf")) == 5
        assert gc.isenabled() is enabled

        def broken(*args: object) -> None:
            assert not gc.isenabled()
            raise MemoryError("while building results")

        monkeypatch.setattr(pipeline, "results_of", broken)
        with pytest.raises(MemoryError):
            graspopt.quality_many(grasps, "l1")
        assert gc.isenabled() is enabled
    finally:
        gc.enable()


def test_function_errors_propagate_from_the_pool() -> None:
    with pytest.raises(ValueError, match="item 7 is bad"):
        parallel_map(fail_on_seven, range(20), processes=2)
    with pytest.raises(ValueError, match="item 7 is bad"):
        parallel_map(fail_on_seven, range(20))


def exit_once(item: tuple[int, str]) -> int:
    """Kill the worker the first time item 5 is seen (the marker file remembers), else square."""
    x, marker = item
    if x == 5 and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return x * x


def test_a_dead_worker_is_replaced_and_every_result_arrives_once(tmp_path: Path) -> None:
    marker = str(tmp_path / "died")
    items = [(x, marker) for x in range(12)]
    out = list(parallel_imap(exit_once, items, processes=2, chunksize=2))
    assert out == [x * x for x in range(12)]
    assert os.path.exists(marker)  # (a worker did die)


def test_imap_is_lazy_ordered_and_checks_its_arguments_at_once() -> None:
    items = list(range(-10, 30))
    stream = parallel_imap(square_with_pid, items, processes=2, chunksize=4)
    assert not isinstance(stream, list)
    assert [v for v, _ in stream] == [x * x for x in items]
    with pytest.raises(InvalidGraspError, match="processes"):
        parallel_imap(square_with_pid, items, processes=0)  # (raised before any next())


@pytest.mark.parametrize("processes", [None, 2])
def test_imap_with_count_takes_its_items_as_the_work_is_handed_out(processes: int | None) -> None:
    """With ``count``, a generator is not drained when the call is made (its items, stacked
    arrays in quality_many, are made as they are sent, so that making them overlaps the work),
    and the results are the same, in order."""
    made: list[int] = []

    def items() -> Iterator[int]:
        for x in range(-10, 30):
            made.append(x)
            yield x

    stream = parallel_imap(square_with_pid, items(), processes=processes, chunksize=4, count=40)
    assert made == []
    assert [v for v, _ in stream] == [x * x for x in range(-10, 30)]
    assert made == list(range(-10, 30))


@pytest.mark.parametrize("bad", [-1, 2.5, True, "3"])
def test_imap_refuses_a_count_that_is_not_a_whole_number(bad: object) -> None:
    with pytest.raises(InvalidGraspError, match="count"):
        parallel_imap(abs, iter([1, 2]), count=bad)  # type: ignore[arg-type]


def test_unpicklable_function_is_a_clear_error() -> None:
    with pytest.raises(ParallelError, match="top-level function"):
        parallel_map(lambda x: x, range(20), processes=2)


@pytest.mark.parametrize("bad", [0, -2, 1.5, True])
def test_bad_processes_or_chunksize(bad: object) -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="processes"):
        parallel_map(abs, [1, 2], processes=bad)  # type: ignore[arg-type]
    with pytest.raises(graspopt.InvalidGraspError, match="chunksize"):
        parallel_map(abs, [1, 2], chunksize=bad)  # type: ignore[arg-type]


def test_chunking_helpers() -> None:
    items = list(range(11))
    chunks = chunked(items, 4)
    assert [len(c) for c in chunks] == [4, 4, 3]
    assert [x for c in chunks for x in c] == items
    size = default_chunksize(1000, 2)
    assert len(chunked(list(range(1000)), size)) <= 4 * 2
    assert default_chunksize(1, 8) == 1


def test_progress_bar_is_off_unless_asked() -> None:
    assert progress_bar(3, False) is None


def test_progress_goes_to_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    parallel_map(abs, range(-3, 0), progress=True)
    err = capsys.readouterr().err
    assert "3/3" in err and "100%" in err


def test_missing_dask_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    """Both names are hidden: once another test imported dask.distributed, hiding dask alone is not enough."""
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(MissingDependencyError, match=r"graspopt\[dask\]"):
        parallel_map(abs, [1, 2], client="tcp://127.0.0.1:1")


def test_wrong_client_type() -> None:
    pytest.importorskip("dask.distributed")
    with pytest.raises(graspopt.InvalidGraspError, match="client"):
        parallel_map(abs, [1, 2], client=42)


def test_dask_client_matches_local_run(dask_client) -> None:  # type: ignore[no-untyped-def]
    items = list(range(-10, 30))
    local = parallel_map(square_with_pid, items)
    remote = parallel_map(square_with_pid, items, client=dask_client, chunksize=7)
    assert [v for v, _ in remote] == [v for v, _ in local]


def test_dask_scheduler_address(dask_client) -> None:  # type: ignore[no-untyped-def]
    address = dask_client.scheduler.address
    assert address.startswith("tcp://127.0.0.1:")
    grasps = [examples.paper_triangle(mu=0.2 + 0.1 * k) for k in range(5)]
    remote = parallel_map(_hull_l1, grasps, client=address)
    assert remote == [_hull_l1(g) for g in grasps]


def test_dask_errors_propagate(dask_client) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="item 7 is bad"):
        parallel_map(fail_on_seven, range(12), client=dask_client)


def test_unreachable_scheduler(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("dask.distributed")
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", 1.0)
    with pytest.raises(ParallelError, match="cannot connect"):
        parallel_map(abs, [1, 2], client="tcp://127.0.0.1:9")


def test_compiled_jobs_on_a_pool_shrink_towards_the_end() -> None:
    """On several workers each compiled-loop job takes 1 / (2 workers) of its shape's grasps still
    left (at least the minimum), so the workers finish about together; every grasp is in exactly
    one job, with grasps of its own shape; in-process, jobs of the fixed chunk."""
    grasps = [examples.sphere_tetrahedron()] * 700 + [examples.paper_triangle()] * 300
    jobs = job_members(grasps, 64, workers=2)
    assert sorted(k for job in jobs for k in job) == list(range(1000))
    for job in jobs:
        assert len({grasps[k].wrench_shape for k in job}) == 1
    spatial = [len(job) for job in jobs if grasps[job[0]].wrench_dim == 6]
    assert spatial == sorted(spatial, reverse=True) and spatial[0] == 175 and spatial[-1] >= 1
    assert all(size >= 64 for size in spatial[:-1])
    assert [len(job) for job in job_members(grasps, 256)] == [256, 256, 188, 256, 44]


def modules_of_this_worker(_: int) -> tuple[int, bool]:
    return os.getpid(), "graspopt.methods.exact._compiled" in sys.modules


def test_started_workers_have_imported_their_modules_before_any_work() -> None:
    parallel.shutdown_pools()
    parallel.start_workers(2, ["graspopt.methods.exact._compiled"])  # (returns at once)
    pool = parallel._POOLS[2]
    deadline = time.monotonic() + 60
    while len(pool._processes) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert len(pool._processes) == 2  # (both started before any work, not one per job)
    out = parallel_map(modules_of_this_worker, range(4 * SERIAL_BELOW), processes=2, chunksize=1)
    assert all(loaded for _, loaded in out) and os.getpid() not in {pid for pid, _ in out}
    assert parallel._POOLS[2] is pool  # (the same pool runs the work)


@pytest.mark.parametrize("processes", [None, 1])
def test_starting_workers_in_process_starts_nothing(processes: int | None) -> None:
    parallel.shutdown_pools()
    parallel.start_workers(processes, ["json"])
    assert parallel._POOLS == {}


def test_starting_workers_checks_the_count() -> None:
    with pytest.raises(InvalidGraspError, match="processes must be a positive integer"):
        parallel.start_workers(0)
