r"""The exact method's whole loop in compiled code, for one grasp or a batch.

For polyhedral wrench sets with closed-form support — pyramids (and planar or frictionless cones)
under :class:`~graspopt.L1`, :class:`~graspopt.LInf` or :class:`~graspopt.Weighted` — the loop of
:mod:`._loop` runs in C (``_kernel.c``): the starting simplex, the support points, the
beneath–beyond steps and the certified bracket, with the GIL released. Grasps of one shape are
stacked and handed over in one call (:func:`job_members`, :func:`run_stack_job`; the pipeline,
:meth:`graspopt.methods._pipeline.Evaluation.compiled_batch`, sends the jobs and builds the results). The
Python loop of :mod:`._loop` stays the readable reference; the two are tested against each other
and agree to rounding, status for status.

A grasp whose polytope the compiled loop cannot update (a step torn after its retries, where the
Python loop rebuilds the polytope with qhull) is run by the Python loop instead; so is every grasp
when the extension was not built (no C compiler at install).
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...core._arrays import FloatArray, IntArray
from ...core._contacts import edge_directions, generator_count
from ...core._forcesets import L1, ForceSet, LInf, Weighted
from ...core._grasp import Grasp
from ...core._tolerances import FORCE_CLOSURE_RTOL, METRIC_SIZES, RANK_RTOL, wrench_parts
from ...core._wrench import GraspStack
from .._result import Details, QualityResult
from ._bracket import Bracket, bracket_result
from ._loop import exact_quality
from ._polytope import (
    INITIAL_ROWS,
    NOISE_RTOL,
    VISIBILITY_RETRIES,
    VISIBILITY_RETRY_FACTOR,
    VISIBLE_RTOL,
)
from ._settings import STATUSES, LoopSettings
from ._step import compiled_module

STATUS_NAMES: tuple[str, ...] = () if compiled_module is None else compiled_module.SOLVE_STATUSES
"""The compiled loop's statuses, by code, as the kernel names them: the Python loop's names, and
``fallback`` and ``no_memory``, which send the grasp to the Python loop."""


SET_KINDS: dict[type, int] = (
    {}
    if compiled_module is None
    else {
        L1: compiled_module.SET_L1,
        LInf: compiled_module.SET_LINF,
        Weighted: compiled_module.SET_WEIGHTED,
    }
)
"""The compiled loop's code of each force set it handles (none without the extension)."""


def compiled_kind(force_set: ForceSet) -> int | None:
    """The compiled loop's code for a force set, or ``None`` if it is not one it handles."""
    return SET_KINDS.get(type(force_set))


def handles(grasp: Grasp, force_set: ForceSet) -> bool:
    """Whether the compiled loop can evaluate this grasp under this force set.

    A grasp with too few generators to be force closure is decided up front, by
    :func:`._loop.too_few_generators`.
    """
    if type(force_set) not in SET_KINDS or not grasp.is_polyhedral:
        return False
    n, dim, _, m = grasp.wrench_shape
    return n * m > (3 if dim == 2 else 6)


def batch_metric(wrenches: FloatArray) -> FloatArray:
    """The scaling metric of each grasp of a stack (G, n, m, p).

    Each is as :func:`~graspopt.core._tolerances.scaling_metric` gives it for one grasp.
    """
    G, _, _, p = wrenches.shape
    rows = wrenches.reshape(G, -1, p)
    metric = np.ones((G, p))
    for part in wrench_parts(p):
        block = rows[..., part]
        top = np.abs(block).max(axis=(1, 2))  # (divided out first, as largest_norm does)
        unit = block / np.where(top > 0, top, 1.0)[:, None, None]
        size = top * np.sqrt(np.square(unit).sum(axis=2).max(axis=1))
        kept = size > 0
        metric[kept, part] = 1.0 / np.clip(size[kept, None], *METRIC_SIZES)
    return metric


@dataclass(frozen=True, eq=False)
class Outcomes:
    """What the compiled loop wrote for a stack of grasps: one row per grasp."""

    status: IntArray
    lower: FloatArray
    upper: FloatArray
    direction: FloatArray
    iterations: IntArray
    vertices: IntArray
    facets: IntArray
    seconds: FloatArray
    scaled_lower: FloatArray
    scaled_upper: FloatArray

    @classmethod
    def empty(cls, G: int, p: int) -> Outcomes:
        """Zeroed rows for G grasps, as views of three blocks.

        For one grasp, ten arrays cost a tenth of the call.
        """
        counts, values = np.zeros((4, G), dtype=np.int64), np.zeros((5, G))
        return cls(
            counts[0],
            values[0],
            values[1],
            np.zeros((G, p)),
            counts[1],
            counts[2],
            counts[3],
            values[2],
            values[3],
            values[4],
        )


@dataclass(frozen=True, eq=False)
class StackJob:
    """One call of the compiled loop: a stack of grasps and the settings.

    It is picklable, so a worker process can run it: :func:`run_stack_job`.
    """

    stack: GraspStack
    kind: int
    limits: FloatArray | None  # (n,) for a weighted set
    settings: LoopSettings


CONTACT_CODES = ("frictionless", "hard", "soft")
"""The compiled wrenches' contact-model codes (``CONTACT_FRICTIONLESS`` = 0, ...)."""


def stack_wrenches(stack: GraspStack) -> tuple[FloatArray, FloatArray]:
    """The primitive wrenches (G, n, m, p) and scaling metrics (G, p) of a stack, computed in C.

    They are :meth:`GraspStack.wrenches <graspopt.core._wrench.GraspStack.wrenches>` and
    :func:`batch_metric`, to rounding, without their NumPy calls (which cost more than the whole
    loop for a single grasp).
    """
    assert compiled_module is not None
    G, n, d = stack.arms.shape
    p = 3 if d == 2 else 6
    m = generator_count(stack.contact, d, stack.edges)
    wrenches = np.empty((G, n, m, p))
    metric = np.empty((G, p))
    tangents = None if stack.tangents is None else stack.tangents.reshape(-1, d)
    torsion = None if stack.torsion is None else stack.torsion.reshape(-1)
    compiled_module.wrenches(
        np.ascontiguousarray(stack.arms.reshape(-1, d)),
        np.ascontiguousarray(stack.normals.reshape(-1, d)),
        None if tangents is None else np.ascontiguousarray(tangents),
        np.ascontiguousarray(stack.mu.reshape(-1)),
        None if torsion is None else np.ascontiguousarray(torsion),
        np.ascontiguousarray(stack.lam, dtype=float),
        edge_directions(stack.edges),
        n,
        CONTACT_CODES.index(stack.contact),
        stack.edges,
        wrenches.reshape(-1, p),
        metric,
    )
    return wrenches, metric


@dataclass(frozen=True)
class KernelSettings:
    """What the compiled loop reads by name: the batch's settings and the loop's constants.

    The constants are the Python loop's, so that one place sets them.
    """

    tol: float
    time_limit: float
    max_iterations: int
    rank_rtol: float = RANK_RTOL
    visible_rtol: float = VISIBLE_RTOL
    noise_rtol: float = NOISE_RTOL
    retry_factor: float = VISIBILITY_RETRY_FACTOR
    retries: int = VISIBILITY_RETRIES
    initial_rows: int = INITIAL_ROWS

    @classmethod
    def of(cls, settings: LoopSettings) -> KernelSettings:
        return cls(settings.tol, settings.time_limit, settings.max_iterations)


_workspaces = threading.local()


def thread_workspace() -> object:
    """The current thread's workspace of the compiled loop.

    It is made on first use and kept for the next call: a one-grasp call then reuses the arrays
    the last one grew.
    """
    workspace = getattr(_workspaces, "workspace", None)
    if workspace is None:
        assert compiled_module is not None
        workspace = _workspaces.workspace = compiled_module.workspace()
    return workspace


def run_stack_job(job: StackJob) -> Outcomes:
    """Primitive wrenches, scales and the compiled loop for every grasp of ``job.stack``."""
    assert compiled_module is not None
    wrenches, metric = stack_wrenches(job.stack)
    if job.limits is not None:  # (scaled as the set reaches: ForceSet.reach)
        metric = batch_metric(wrenches * job.limits[:, None, None])
    G, n, m, p = wrenches.shape
    tau = np.full(G, FORCE_CLOSURE_RTOL)  # (the force-closure tolerance, in scaled coordinates)
    limits = None if job.limits is None else np.ascontiguousarray(np.tile(job.limits, (G, 1)))
    out = Outcomes.empty(G, p)
    compiled_module.solve(
        np.ascontiguousarray(wrenches.reshape(-1, p)),
        n,
        m,
        job.kind,
        limits,
        metric,
        tau,
        KernelSettings.of(job.settings),
        out,
        thread_workspace(),
    )
    return out


def job_members(grasps: Sequence[Grasp], chunk: int, workers: int = 1) -> list[list[int]]:
    """The grasps of each compiled-loop job, as indices into ``grasps``.

    The grasps are grouped by shape (contacts, dimension, contact model, generators); for one
    worker, ``chunk`` grasps a job.

    For several workers the jobs are guided: each takes ``1 / (2 workers)`` of its group's grasps
    still left, at least ``chunk``, so they shrink towards the end and the workers finish about
    together (the parent shares the cores with them and slows one down; with equal jobs that one
    ran the last job alone: at 4 x 8 on 20,000 grasps, two processes made 1.56-1.65x the
    in-process rate with eight equal jobs per worker, 1.71-1.83x guided).
    """
    groups: dict[tuple[int, int, str, int], list[int]] = {}
    for k, g in enumerate(grasps):
        groups.setdefault(g.wrench_shape, []).append(k)
    jobs = []
    for members in groups.values():
        begin = 0
        while begin < len(members):
            left = len(members) - begin
            size = chunk if workers == 1 else max(chunk, -(-left // (2 * workers)))
            jobs.append(members[begin : begin + size])
            begin += size
    return jobs


def stack_job(grasps: Sequence[Grasp], force_set: ForceSet, settings: LoopSettings) -> StackJob:
    """The compiled-loop job of grasps of one shape (see :func:`job_members`)."""
    kind = compiled_kind(force_set)
    assert kind is not None
    n = grasps[0].n_contacts
    limits = force_set.contact_limits(n) if isinstance(force_set, Weighted) else None
    return StackJob(GraspStack.of(grasps), kind, limits, settings)


def results_of(
    grasps: Sequence[Grasp],
    force_set: ForceSet,
    out: Outcomes,
    settings: LoopSettings,
    start: float,
) -> list[QualityResult]:
    """The :class:`QualityResult` of each grasp of a job from what the compiled loop wrote.

    A grasp it handed back (``fallback``, ``no_memory``) is run by the Python loop.
    """
    columns = zip(
        out.status.tolist(),
        out.lower.tolist(),
        out.upper.tolist(),
        list(out.direction),  # (rows of the job's own array: views, not copies)
        out.iterations.tolist(),
        out.vertices.tolist(),
        out.facets.tolist(),
        out.seconds.tolist(),
        out.scaled_lower.tolist(),
        out.scaled_upper.tolist(),
        strict=True,
    )
    results = []
    common = {
        "kernel": "compiled",
        "loop": "compiled",
        "tol": settings.tol,
        "tau": FORCE_CLOSURE_RTOL,
    }
    for grasp, (code, lower, upper, u, its, vertices, facets, seconds, s_low, s_up) in zip(
        grasps, columns, strict=True
    ):
        status = STATUS_NAMES[code]
        if status in ("fallback", "no_memory"):  # (the Python loop can rebuild with qhull)
            results.append(
                exact_quality(
                    grasp,
                    force_set,
                    tol=settings.tol,
                    max_iterations=settings.max_iterations,
                    time_limit=settings.time_limit,
                    kernel="numpy",
                )
            )
            continue
        details = Details(common)
        if status == "degenerate":
            details["reason"] = STATUSES["degenerate"]
        else:
            details.update(vertices=vertices, facets=facets, rebuilds=0)
        bracket = Bracket(lower, upper, u, its, s_low, s_up)
        results.append(bracket_result(bracket, status, force_set, start, details, seconds=seconds))
    return results


__all__ = [
    "CONTACT_CODES",
    "SET_KINDS",
    "STATUS_NAMES",
    "LoopSettings",
    "Outcomes",
    "StackJob",
    "batch_metric",
    "compiled_kind",
    "handles",
    "job_members",
    "results_of",
    "run_stack_job",
    "stack_job",
    "stack_wrenches",
]
