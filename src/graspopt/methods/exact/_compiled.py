r"""The exact method's whole loop in compiled code, for one grasp or a batch.

For wrench sets with closed-form support under :class:`~graspopt.L1`, :class:`~graspopt.LInf` or
:class:`~graspopt.Weighted` — pyramids (and planar or frictionless cones), and exact friction
cones of hard and soft fingers — the loop of :mod:`._loop` runs in C (``kernel/*.c``): the
starting simplex, the support points, the beneath–beyond steps and the certified bracket, with the
GIL released. An exact cone's support point is its closed form: contact i's local components
:math:`a = B_i^\top u` score :math:`a_n + \mu_i\|a_t\| (+\,\gamma_i|a_\tau|)`, reached by the
unit normal force with :math:`\mu_i` along :math:`a_t/\|a_t\|` (and the torsion
:math:`\gamma_i\operatorname{sign} a_\tau`); L1 takes the best contact, L∞ and weighted sets
the sum over the contacts with a positive score
(:meth:`~graspopt.core._support_function.SupportOracle.support_points`). Grasps of one shape are
stacked and handed over in one call (:func:`job_members`, :func:`run_stack_job`; the pipeline,
:meth:`graspopt.methods._pipeline.Evaluation.compiled_batch`, sends the jobs and builds the results). The
Python loop of :mod:`._loop` stays the readable reference; the two are tested against each other
and agree status for status: to rounding on pyramids, with overlapping certified brackets on exact
cones (where rounding sends them along different, equally certified paths).

A step of a curved set torn after its retries (where the Python loop rebuilds the polytope with
qhull) is tried again with other points beyond the same facet (:data:`TEAR_REPAIRS`). A grasp
whose polytope the compiled loop still cannot update goes on in the Python loop from that
polytope (:func:`handed_back`); every grasp runs the Python loop when the extension was not built (no C
compiler at install). A curved set still undecided after
:data:`~._loop.CLOSURE_CHECK_AFTER` steps comes back with its bracket so far (``closure_check``),
where the Python loop asks the force-closure program: the same check is made here
(:func:`~._loop.certify_curved_miss`), and if it certifies no miss the grasp runs again with the
check off, as the Python loop goes on (:func:`closure_checked`).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import overload

import numpy as np

from ...core._arrays import FloatArray, IntArray
from ...core._contacts import edge_directions, generator_count, local_dimension
from ...core._forcesets import L1, ForceSet, LInf, Weighted
from ...core._grasp import Grasp
from ...core._tolerances import FORCE_CLOSURE_RTOL, METRIC_SIZES, RANK_RTOL, wrench_parts
from ...core._wrench import GraspStack
from .._result import Details, QualityResult
from ._bracket import SEPARATED, Bracket, bracket_result
from ._loop import (
    CLOSURE_CHECK_AFTER,
    OUTER_PYRAMID_EDGES,
    SANDWICH_TOL,
    Sandwich,
    certify_curved_miss,
    exact_quality,
    resumed_quality,
    sandwich_grasps,
)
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
"""The compiled loop's statuses, by code, as the kernel names them: the Python loop's names,
``fallback`` and ``no_memory``, which send the grasp to the Python loop, and ``closure_check``, the
force-closure check of a curved set (:func:`closure_checked`)."""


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

    It can for pyramids, planar and frictionless cones, and exact cones (hard or soft fingers),
    under L1, L∞ and weighted sets. A polyhedral grasp with too few generators to be force closure
    is decided up front, by :func:`._loop.too_few_generators`.
    """
    if type(force_set) not in SET_KINDS:
        return False
    if not grasp.is_polyhedral:
        return True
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
    curved: bool = False
    """Exact cones (hard or soft fingers): the kernel is given each contact's wrench basis."""
    closure_check_after: int = CLOSURE_CHECK_AFTER
    """A curved set still undecided after this many steps comes back for the force-closure check
    (0: never, for the run that goes on after it)."""


CONTACT_CODES = ("frictionless", "hard", "soft")
"""The compiled wrenches' contact-model codes (``CONTACT_FRICTIONLESS`` = 0, ...)."""


def stack_wrenches(
    stack: GraspStack, basis: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """The primitive wrenches (G, n, m, p) and scaling metrics (G, p) of a stack, computed in C.

    They are :meth:`GraspStack.wrenches <graspopt.core._wrench.GraspStack.wrenches>` and
    :func:`batch_metric`, to rounding, without their NumPy calls (which cost more than the whole
    loop for a single grasp). ``basis``, if given, a C-contiguous float array (G n k, p), gets
    each contact's wrench basis, :func:`~graspopt.core.contact_wrench_basis` transposed (row
    ``(g n + i) k + c`` is column c of contact i of grasp g).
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
        basis,
    )
    return wrenches, metric


TEAR_REPAIRS = 14
"""At a step of a curved set torn after its retries, the compiled loop tries this many other points
beyond the same facet before it hands the grasp to the Python loop (whose qhull rebuild of a
polytope of thousands of facets, and its own steps after it, cost more than the whole compiled
run: 10-65 ms a grasp at 4 contacts, a quarter to a third of a 200-grasp batch's time): the
support points along u turned towards (then away from) each of the facet's vertices, by the
angle sqrt(lead / scale) (the lead: how far the first point lay beyond the facet), then that
point pulled half and three quarters of the way towards the facet's centroid. Each is a point of
W (the last two convex combinations of points of W) and each support value an upper bound, so
the bracket stays certified; only the path differs from the Python loop's, which rebuilds
instead. Of the 2,400 exact-cone and soft-finger grasps of the benchmark batches (4-12 contacts),
none is handed back now (8 of the 800 at 4 contacts were), each with the Python loop's status."""


@dataclass(frozen=True)
class KernelSettings:
    """What the compiled loop reads by name: the batch's settings and the loop's constants.

    The constants are the Python loop's, so that one place sets them.
    """

    tol: float
    time_limit: float
    max_iterations: int
    closure_check_after: int = 0
    tear_repairs: int = 0
    rank_rtol: float = RANK_RTOL
    visible_rtol: float = VISIBLE_RTOL
    noise_rtol: float = NOISE_RTOL
    retry_factor: float = VISIBILITY_RETRY_FACTOR
    retries: int = VISIBILITY_RETRIES
    initial_rows: int = INITIAL_ROWS

    @classmethod
    def of(
        cls, settings: LoopSettings, curved: bool = False, check_after: int = 0
    ) -> KernelSettings:
        """The kernel's settings for a job of polyhedral or ``curved`` sets."""
        tol = settings.tol_for(curved)
        check, repairs = (check_after, TEAR_REPAIRS) if curved else (0, 0)
        return cls(tol, settings.time_limit, settings.max_iterations, check, repairs)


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
    return solved_stack(job)[0]


def solved_stack(job: StackJob, vertices: FloatArray | None = None) -> tuple[Outcomes, FloatArray]:
    """:func:`run_stack_job`, and the grasps' scaling metrics (G, p).

    ``vertices`` (for a job of one grasp) gets the polytope's vertices and the point not added
    if the loop ends at a step it could not repair (``fallback``), scaled.
    """
    assert compiled_module is not None
    stack = job.stack
    cones: dict[str, FloatArray | None] = {}
    basis = None
    if job.curved:
        G, n, d = stack.arms.shape
        basis = np.empty((G * n * local_dimension(stack.contact, d), 3 if d == 2 else 6))
        torsion = None if stack.torsion is None else stack.torsion.reshape(-1)
        cones = {
            "basis": basis,
            "mu": np.ascontiguousarray(stack.mu.reshape(-1), dtype=float),
            "torsion": None if torsion is None else np.ascontiguousarray(torsion, dtype=float),
        }
    wrenches, metric = stack_wrenches(stack, basis)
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
        KernelSettings.of(job.settings, job.curved, job.closure_check_after),
        out,
        thread_workspace(),
        **cones,
        vertices=vertices,
    )
    return out, metric


def job_members(grasps: Sequence[Grasp], chunk: int, workers: int = 1) -> list[list[int]]:
    """The grasps of each compiled-loop job, as indices into ``grasps``.

    The grasps are grouped by shape (contacts, dimension, contact model, generators) and by
    whether their cones are exact; for one worker, ``chunk`` grasps a job.

    For several workers the jobs are guided: each takes ``1 / (2 workers)`` of its group's grasps
    still left, at least ``chunk``, so they shrink towards the end and the workers finish about
    together (the parent shares the cores with them and slows one down; with equal jobs that one
    ran the last job alone: at 4 x 8 on 20,000 grasps, two processes made 1.56-1.65x the
    in-process rate with eight equal jobs per worker, 1.71-1.83x guided).
    """
    groups: dict[tuple[tuple[int, int, str, int], bool], list[int]] = {}
    for k, g in enumerate(grasps):
        groups.setdefault((g.wrench_shape, g.is_polyhedral), []).append(k)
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
    return StackJob(GraspStack.of(grasps), kind, limits, settings, not grasps[0].is_polyhedral)


def results_of(
    grasps: Sequence[Grasp],
    force_set: ForceSet,
    out: Outcomes,
    settings: LoopSettings,
    start: float,
    curved: bool | None = None,
    check_after: int = CLOSURE_CHECK_AFTER,
) -> list[QualityResult]:
    """The :class:`QualityResult` of each grasp of a job from what the compiled loop wrote.

    A grasp it handed back (``fallback``, ``no_memory``) is run by the Python loop; a curved set
    it stopped for the force-closure check (``closure_check``) goes to :func:`closure_checked`.
    The grasps of a job are all polyhedral or all ``curved`` (:func:`job_members`; by default
    the first grasp says which; ``check_after`` is the job's ``closure_check_after``). ``grasps``
    is indexed only for those handed back.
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
    results: list[QualityResult | None] = []
    checks: list[tuple[int, Bracket, Details, float]] = []
    if curved is None:
        curved = bool(grasps) and not grasps[0].is_polyhedral
    tol = settings.tol_for(curved)
    common = {"kernel": "compiled", "loop": "compiled", "tol": tol, "tau": FORCE_CLOSURE_RTOL}
    for k, (code, lower, upper, u, its, vertices, facets, seconds, s_low, s_up) in enumerate(
        columns
    ):
        status = STATUS_NAMES[code]
        if status == "fallback":  # (the Python loop can rebuild with qhull)
            bracket = Bracket(lower, upper, np.array(u), its, s_low, s_up)
            run = RunState(bracket, vertices, seconds, check_after)
            results.append(handed_back(grasps[k], force_set, settings, tol, run))
            continue
        if status == "no_memory":
            results.append(handed_back(grasps[k], force_set, settings, tol))
            continue
        details = Details(common)
        if status == "degenerate":
            details["reason"] = STATUSES["degenerate"]
        else:
            details.update(vertices=vertices, facets=facets, rebuilds=0)
        bracket = Bracket(lower, upper, u, its, s_low, s_up)
        if status == "closure_check":
            checks.append((len(results), bracket, details, seconds))
            results.append(None)
            continue
        results.append(bracket_result(bracket, status, force_set, start, details, seconds=seconds))
    if checks:
        chosen = [grasps[k] for k, *_ in checks]
        for (k, bracket, details, seconds), grasp, sandwich in zip(
            checks, chosen, sandwiches(chosen, force_set, settings), strict=True
        ):
            results[k] = closure_checked(
                grasp, force_set, bracket, details, settings, seconds, sandwich
            )
    return [r for r in results if r is not None]


def sandwiches(grasps: list[Grasp], force_set: ForceSet, settings: LoopSettings) -> list[Sandwich]:
    """The runs of the :func:`~._loop.sandwich_grasps` of curved grasps, by the compiled loop.

    They are the first answers of the force-closure check (:meth:`~._loop._Run.certify_miss`),
    run here as stacked jobs instead of Python loops per grasp: the pyramids around the cones of
    every grasp, then the inscribed pyramids of those whose outer pyramid does not miss (a miss
    ends the check; its certificate is checked then).
    """
    stack = GraspStack.of(grasps)
    edges = OUTER_PYRAMID_EDGES[0]
    outer = replace(stack, mu=stack.mu / math.cos(math.pi / edges), edges=edges)
    rounds = pyramid_runs(outer, SandwichGrasps(grasps, 0), force_set, settings)
    rest = [k for k, r in enumerate(rounds) if r.force_closure is not False]
    inner: list[QualityResult | None] = [None] * len(grasps)
    if rest:
        kept = [grasps[k] for k in rest]
        runs = pyramid_runs(GraspStack.of(kept), SandwichGrasps(kept, 1), force_set, settings)
        for k, r in zip(rest, runs, strict=True):
            inner[k] = r
    return list(zip(rounds, inner, strict=True))


def pyramid_runs(
    stack: GraspStack, grasps: Sequence[Grasp], force_set: ForceSet, settings: LoopSettings
) -> list[QualityResult]:
    """The compiled loop on a stack of pyramid grasps, at the force-closure check's ``tol``.

    ``grasps`` are the same grasps, indexed only for a run handed back to the Python loop.
    """
    quick = replace(settings, tol=SANDWICH_TOL)
    limits = (
        force_set.contact_limits(stack.arms.shape[1]) if isinstance(force_set, Weighted) else None
    )
    out = run_stack_job(StackJob(stack, SET_KINDS[type(force_set)], limits, quick))
    return results_of(grasps, force_set, out, quick, time.perf_counter(), curved=False)


def pyramid_run(pyramid: Grasp, force_set: ForceSet, settings: LoopSettings) -> QualityResult:
    """:func:`pyramid_runs` on one pyramid grasp of the force-closure check."""
    if not handles(pyramid, force_set):
        return exact_quality(
            pyramid, force_set, tol=SANDWICH_TOL, time_limit=settings.time_limit
        )  # (a set the compiled loop does not take: the Python loop, as the check would run it)
    (result,) = pyramid_runs(GraspStack.of([pyramid]), [pyramid], force_set, settings)
    return result


@dataclass(frozen=True)
class SandwichGrasps(Sequence[Grasp]):
    """The pyramids around the cones (``side`` 0) or inscribed (1) of :func:`~._loop.sandwich_grasps`.

    Each grasp is made on first use: the compiled loop runs their stacks, and only a run it hands
    back needs a :class:`~graspopt.Grasp`.
    """

    grasps: Sequence[Grasp]
    side: int

    def __len__(self) -> int:
        return len(self.grasps)

    @overload
    def __getitem__(self, k: int) -> Grasp: ...
    @overload
    def __getitem__(self, k: slice) -> Sequence[Grasp]: ...
    def __getitem__(self, k: int | slice) -> Grasp | Sequence[Grasp]:
        if isinstance(k, slice):
            return [sandwich_grasps(g)[self.side] for g in self.grasps[k]]
        return sandwich_grasps(self.grasps[k])[self.side]


@dataclass(frozen=True)
class RunState:
    """Where the compiled loop stopped, on a step it could not repair.

    That is its certified bracket, its polytope's vertex count, its time and the job's
    ``closure_check_after``.
    """

    bracket: Bracket
    vertices: int
    seconds: float
    check_after: int


def handed_back(
    grasp: Grasp,
    force_set: ForceSet,
    settings: LoopSettings,
    tol: float,
    run: RunState | None = None,
) -> QualityResult:
    """The Python loop's result for a grasp the compiled loop handed back.

    After a step it could not repair (``run``), the Python loop goes on from the compiled
    loop's polytope, rebuilt with qhull as it rebuilds its own
    (:func:`~._loop.resumed_quality`): the grasp is run again, alone, by the compiled loop (the
    same steps, exactly) to keep that polytope's vertices. Out of memory (``run`` is ``None``),
    or if the second run did not end where the first did, the Python loop starts afresh.
    """
    if run is not None:
        job = stack_job([grasp], force_set, settings)
        job = replace(job, closure_check_after=run.check_after)
        kept = np.zeros((run.vertices + 2, grasp.wrench_dim))
        out, metric = solved_stack(job, kept)
        assert compiled_module is not None
        tore = int(out.status[0]) == compiled_module.SOLVE_FALLBACK  # (then it kept the vertices)
        if tore and int(out.vertices[0]) == run.vertices:
            return resumed_quality(
                grasp,
                force_set,
                run.bracket,
                kept[: run.vertices + 1],
                metric=metric[0],
                tol=tol,
                max_iterations=settings.max_iterations,
                time_limit=settings.time_limit,
                seconds=run.seconds + float(out.seconds[0]),
            )
    return exact_quality(  # (with the compiled step: 4-5x the NumPy twin's speed on exact cones)
        grasp,
        force_set,
        tol=tol,
        max_iterations=settings.max_iterations,
        time_limit=settings.time_limit,
    )


def closure_checked(
    grasp: Grasp,
    force_set: ForceSet,
    bracket: Bracket,
    details: Details,
    settings: LoopSettings,
    seconds: float,
    sandwich: Sandwich | None = None,
) -> QualityResult:
    """The result of a curved set the compiled loop stopped for the force-closure check.

    The check is the Python loop's (:func:`~._loop.certify_curved_miss`, within what is left of
    ``time_limit`` after the loop's ``seconds``), with its pyramid grasps run by the compiled loop
    (:func:`pyramid_run`: the finer pyramids around the cones, 128 and 1,024 edges, took the
    Python loop some 0.14 s a grasp at 4 contacts under L∞, half of a 200-grasp batch's time
    for the two grasps that needed them). A certified miss ends the run; otherwise the
    loop goes on, as the Python loop's does: the grasp is run again with the check off (the
    compiled loop repeats its first steps exactly, in a fraction of the check's time), and that
    run's result, its time added, is the grasp's.
    """
    began = time.perf_counter()
    deadline = began + settings.time_limit - seconds

    def pyramids(pyramid: Grasp, seconds: float) -> QualityResult:
        return pyramid_run(pyramid, force_set, replace(settings, time_limit=seconds))

    certificate = certify_curved_miss(grasp, force_set, bracket, deadline, sandwich, pyramids)
    spent = seconds + time.perf_counter() - began
    if certificate is not None:
        bracket.scaled_lower = 0.0  # (as the Python loop leaves it on a miss)
        details.update(reason=SEPARATED, certificate=certificate)
        return bracket_result(bracket, "not_force_closure", force_set, 0.0, details, seconds=spent)
    left = settings.time_limit - (spent - seconds)
    if not left > 0:
        return bracket_result(bracket, "time_limit", force_set, 0.0, details, seconds=spent)
    job = StackJob(
        GraspStack.of([grasp]),
        SET_KINDS[type(force_set)],
        force_set.contact_limits(grasp.n_contacts) if isinstance(force_set, Weighted) else None,
        replace(settings, time_limit=left),
        curved=True,
        closure_check_after=0,
    )
    out = run_stack_job(job)
    (result,) = results_of([grasp], force_set, out, job.settings, 0.0, True, check_after=0)
    return replace(result, seconds=result.seconds + spent)


__all__ = [
    "CONTACT_CODES",
    "SET_KINDS",
    "STATUS_NAMES",
    "TEAR_REPAIRS",
    "LoopSettings",
    "Outcomes",
    "StackJob",
    "batch_metric",
    "closure_checked",
    "compiled_kind",
    "handed_back",
    "handles",
    "job_members",
    "pyramid_run",
    "pyramid_runs",
    "results_of",
    "run_stack_job",
    "sandwiches",
    "solved_stack",
    "stack_job",
    "stack_wrenches",
]
