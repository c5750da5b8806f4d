r"""The evaluation pipeline: every quality entry point is a batch through it.

:func:`quality` is ``quality_many([grasp])[0]`` by construction: both check their arguments into
one :class:`Evaluation` and run it on a list of grasps, and so do :func:`force_closure`, the
planner, the mesh labels and the studies. An evaluation

1. **routes** each grasp: to the compiled loop where it handles the grasp (``method="exact"``,
   closed-form polyhedral support, no ``solver``, the compiled kernel: :mod:`.exact`), in
   stacked jobs; every other grasp to its method's function (the Python loop of
   :func:`~.exact.exact_quality`, :func:`~._hull.hull_quality`, :func:`~._sampled.sampled_quality`).
   Either runs in-process, on the shared process pool or on Dask (:mod:`graspopt.parallel`), on
   the force set normalised to limits near 1 (:meth:`ForceSet.normalized
   <graspopt.core._forcesets.ForceSet.normalized>`);
2. **finishes** every result in one place, in this order: scaled back to the force set asked for;
   the one force-closure verdict (an L∞ bracket that cannot tell, within a factor n of the
   tolerance, takes the L1 verdict: one more batch of those grasps, :meth:`Evaluation.verdicts`);
   the signed distance of a certified miss (``signed=True``); the derivatives
   (``gradient=True``: :mod:`.gradient`, in this process, all grasps of the batch at once).
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from ..core._arrays import bounded_repr, check_option, id_strings
from ..core._forcesets import L1, ForceSet, LInf, as_force_set
from ..core._grasp import Grasp, as_grasp
from ..core._tolerances import FORCE_CLOSURE_RTOL
from ..errors import GraspOptError, InvalidGraspError
from ..parallel import (
    SERIAL_BELOW,
    check_scale_out,
    parallel_imap,
    parallel_map,
    pool_size,
    start_workers,
)
from ._hull import hull_quality
from ._result import QualityBatch, QualityResult
from ._sampled import sampled_quality
from ._signed import signed_result
from .exact import (
    DEFAULT_KERNEL,
    MAX_ITERATIONS,
    TIME_LIMIT,
    LoopSettings,
    Outcomes,
    exact_quality,
    handles,
    job_members,
    results_of,
    run_stack_job,
    stack_job,
)

Method = Callable[..., QualityResult]

METHODS: dict[str, Method] = {
    "exact": exact_quality,
    "sampled": sampled_quality,
    "hull": hull_quality,
}
"""Each method's function of one grasp, ``(grasp, force_set, **options) -> QualityResult`` (the
compiled loop runs ``"exact"`` where it can, for many grasps at once)."""

DEFAULT_METHOD = "exact"

OPTIONS = {
    "exact": frozenset({"tol", "max_iterations", "time_limit", "solver", "kernel"}),
    "sampled": frozenset({"directions", "solver"}),
    "hull": frozenset({"limit"}),
}
"""The options each method takes."""

ERROR_MODES = ("raise", "record")

SERIAL_CHUNK = 1024
"""Grasps per call of the compiled loop in-process (bounds the arrays, paces the progress bar)."""

POOL_CHUNK = 64
"""The smallest job of the compiled loop on a process pool or Dask (their jobs are guided: see
:func:`~.compiled.job_members`)."""

PAUSE_COLLECTOR_FROM = 64
"""A compiled job's results are built with the cyclic garbage collector paused from this many
grasps on (:func:`collector_paused`; for a few grasps pausing costs more than it saves)."""


def failed_result(norm: str | ForceSet, method: str, message: str) -> QualityResult:
    """The result recorded for a grasp whose evaluation raised (``status="error"``, NaN values)."""
    nan = float("nan")
    name = norm.name if isinstance(norm, ForceSet) else str(norm).lower()
    return QualityResult(
        nan,
        nan,
        nan,
        False,
        name,
        method,
        status="error",
        certified=False,
        details={"error": message},
    )


def check_method_options(method: str, options: dict[str, Any]) -> None:
    """Raise :class:`~graspopt.InvalidGraspError` unless ``method`` exists and takes ``options``."""
    check_option("method", method, tuple(METHODS))
    unknown = set(options) - OPTIONS[method]
    if unknown:
        raise InvalidGraspError(
            f"method={method!r} takes no option {', '.join(sorted(unknown))}; "
            f"its options are {', '.join(sorted(OPTIONS[method]))}"
        )


@dataclass(frozen=True)
class ScaleOut:
    """Where a batch runs.

    A batch runs in-process (the default), on ``processes`` local workers or on a Dask ``client``
    (see :func:`graspopt.parallel.parallel_map`).
    """

    processes: int | None = None
    client: Any = None
    chunksize: int | None = None
    progress: bool = False

    @property
    def workers(self) -> int:
        """How many processes the compiled loop's jobs are sized for."""
        if self.client is None and not self.processes:
            return 1
        return max(1, pool_size(self.processes) or 2)


IN_PROCESS = ScaleOut()


@dataclass(frozen=True)
class Evaluation:
    """One checked request: a force set, a method and its options, and how to finish results.

    Build it with :meth:`of` (which checks everything before any work) and call :meth:`run`.
    """

    force_set: ForceSet
    """The force set asked for."""
    solved: ForceSet
    """The set the methods solve: ``force_set`` with its limits divided by ``factor``."""
    factor: float
    method: str
    options: dict[str, Any]
    signed: bool = False
    errors: str = "raise"
    settings: LoopSettings | None = None
    """The compiled loop's settings, checked (``method="exact"``)."""
    gradient: bool = False
    """Attach each result's :class:`~graspopt.methods.QualityGradient` (:mod:`.gradient`)."""

    @classmethod
    def of(
        cls,
        norm: str | ForceSet,
        method: str = DEFAULT_METHOD,
        *,
        signed: bool = False,
        errors: str = "raise",
        gradient: bool = False,
        **options: Any,
    ) -> Evaluation:
        """The evaluation of ``norm`` by ``method``, its options checked.

        An :class:`~graspopt.InvalidGraspError` names a bad option.

        A request given by names and numbers only (``"l1"``, ``tol=1e-9``) is checked once and
        remembered (:func:`remembered_evaluation`): a one-grasp call pays its checks once.
        """
        items = sorted(options.items())
        # (the types too: a cached signed=True must not answer signed=1, nor tol=1 tol=True)
        types = tuple(
            type(v) for v in (norm, method, signed, errors, gradient, *dict(items).values())
        )
        key: tuple[Any, ...] = (types, norm, method, signed, errors, gradient, *items)
        try:
            return remembered_evaluation(key)
        except TypeError:  # (an unhashable option, a force-set object: checked every time)
            return cls.checked(
                norm, method, signed=signed, errors=errors, gradient=gradient, **options
            )

    @classmethod
    def checked(
        cls,
        norm: str | ForceSet,
        method: str = DEFAULT_METHOD,
        *,
        signed: bool = False,
        errors: str = "raise",
        gradient: bool = False,
        **options: Any,
    ) -> Evaluation:
        """:meth:`of`, checked anew."""
        force_set = as_force_set(norm)
        check_method_options(method, options)
        check_option("errors", errors, ERROR_MODES)
        if options.get("solver") is not None:
            from ..solvers import get_backend  # (unknown or not installed: before any grasp)

            get_backend(options["solver"])
        if not isinstance(signed, (bool, np.bool_)):
            raise InvalidGraspError(f"signed must be True or False, got {bounded_repr(signed)}")
        if not isinstance(gradient, (bool, np.bool_)):
            raise InvalidGraspError(f"gradient must be True or False, got {bounded_repr(gradient)}")
        if gradient:
            check_gradient_request(force_set, method, options)
        settings = None
        if method == "exact":
            settings = LoopSettings.of(
                options.get("tol"),
                options.get("max_iterations", MAX_ITERATIONS),
                options.get("time_limit", TIME_LIMIT),
            )
        if signed:
            from ..programs._nearest_wrench import normal_force_rows

            normal_force_rows(force_set, 1)  # (a set without a distance is refused before work)
        solved, factor = force_set.normalized()
        return cls(
            force_set,
            solved,
            factor,
            method,
            dict(options),
            bool(signed),
            errors,
            settings,
            bool(gradient),
        )

    @property
    def compiled_loop(self) -> bool:
        """Whether the grasps the compiled loop :func:`~.exact.handles` go to it."""
        kernel = self.options.get("kernel") or DEFAULT_KERNEL
        return self.method == "exact" and kernel == "compiled" and "solver" not in self.options

    def run(self, grasps: Sequence[Grasp], scale_out: ScaleOut = IN_PROCESS) -> list[QualityResult]:
        """The finished result of each grasp, in order."""
        if scale_out.client is None and len(grasps) >= SERIAL_BELOW:
            start_workers(scale_out.processes, [__name__])  # (they start while jobs are made)
        results = self.raw_results(grasps, scale_out)
        if self.factor != 1.0:
            results = [r.scaled(self.factor) for r in results]
        self.verdicts(results, grasps, scale_out)
        if self.signed:
            results = [self.signed_distance(r, g) for r, g in zip(results, grasps, strict=True)]
        if self.gradient:
            from .gradient import with_gradients

            results = with_gradients(results, list(grasps), self.force_set, self.errors)
        return results

    def raw_results(self, grasps: Sequence[Grasp], scale_out: ScaleOut) -> list[QualityResult]:
        """Each grasp's result on the normalised set, from the route it takes."""
        results: list[QualityResult | None] = [None] * len(grasps)
        compiled = (
            [k for k, g in enumerate(grasps) if handles(g, self.solved)]
            if self.compiled_loop
            else []
        )
        if compiled:
            batch = self.compiled_batch([grasps[k] for k in compiled], scale_out)
            for k, r in zip(compiled, batch, strict=True):
                results[k] = r
        rest = [k for k in range(len(grasps)) if results[k] is None]
        if rest:
            task = MethodTask(self.solved, self.method, self.options, self.errors)
            done = parallel_map(
                task,
                [grasps[k] for k in rest],
                client=scale_out.client,
                processes=scale_out.processes,
                chunksize=scale_out.chunksize,
                progress=scale_out.progress,
            )
            for k, r in zip(rest, done, strict=True):
                results[k] = r
        return [r for r in results if r is not None]

    def compiled_batch(self, grasps: list[Grasp], scale_out: ScaleOut) -> list[QualityResult]:
        """The compiled loop over many grasps.

        The grasps are stacked by shape into jobs (arrays only, cheap to send), run in-process, on
        the shared pool or on Dask, and their results built here while the next jobs run.
        """
        start = time.perf_counter()
        settings = self.settings
        assert settings is not None
        workers = scale_out.workers
        members = job_members(grasps, SERIAL_CHUNK if workers == 1 else POOL_CHUNK, workers)
        if len(members) == 1 and workers == 1 and not scale_out.progress:  # (one job, in order)
            out = run_stack_job(stack_job(grasps, self.solved, settings))
            with collector_paused() if len(grasps) >= PAUSE_COLLECTOR_FROM else nullcontext():
                return results_of(grasps, self.solved, out, settings, start)
        chosen = [[grasps[k] for k in job] for job in members]
        jobs = (stack_job(job, self.solved, settings) for job in chosen)  # (made as sent)
        outcomes: Iterable[Outcomes] = (
            map(run_stack_job, jobs)
            if workers == 1 and not scale_out.progress
            else parallel_imap(
                run_stack_job,
                jobs,
                client=scale_out.client,
                processes=scale_out.processes,
                chunksize=1,
                progress=scale_out.progress,
                min_items=2,
                count=len(chosen),
            )
        )
        results: list[QualityResult | None] = [None] * len(grasps)
        for indices, job, out in zip(members, chosen, outcomes, strict=True):
            with collector_paused() if len(job) >= PAUSE_COLLECTOR_FROM else nullcontext():
                built = results_of(job, self.solved, out, settings, start)
            for k, r in zip(indices, built, strict=True):
                results[k] = r
        return [r for r in results if r is not None]

    def verdicts(
        self, results: list[QualityResult], grasps: Sequence[Grasp], scale_out: ScaleOut
    ) -> None:
        r"""The one force-closure verdict, in place.

        Results whose bracket cannot tell take the L1 verdict.

        Force closure is one property of a grasp, so every norm and entry point must agree on it.
        Where :math:`W_{L_1} \subseteq W \subseteq c\,W_{L_1}` with both scaled alike
        (:meth:`ForceSet.l1_multiple <graspopt.core._forcesets.ForceSet.l1_multiple>`: :math:`c =
        n` for L∞), a result with ``scaled_lower / c > tau`` or ``scaled_upper <= tau`` decides the
        verdict as L1 would; in between (a grasp within a factor c of the tolerance) L1 is asked,
        for all such grasps of the batch at once.
        """
        if isinstance(self.solved, L1):
            return
        multiples = [self.solved.l1_multiple(g.n_contacts) for g in grasps]
        asks = [
            k
            for k, (r, c) in enumerate(zip(results, multiples, strict=True))
            if c is not None and c > 1 and not decided_alone(r, c)
        ]
        if not asks:
            return
        l1_options = {k: v for k, v in self.options.items() if k == "solver"}
        l1 = Evaluation.of("l1", self.method, **l1_options)
        for k, verdict in zip(asks, l1.run([grasps[k] for k in asks], scale_out), strict=True):
            results[k] = with_l1_verdict(results[k], verdict)

    def signed_distance(self, result: QualityResult, grasp: Grasp) -> QualityResult:
        """:func:`~._signed.signed_result`; a failed distance recorded as for ``errors``."""
        return evaluated(
            lambda: signed_result(result, grasp, self.force_set),
            self.errors,
            result.norm,
            result.method,
        )


@lru_cache(maxsize=64)
def remembered_evaluation(key: tuple[Any, ...]) -> Evaluation:
    """:meth:`Evaluation.checked` of a request ``(types, norm, method, signed, errors, *options)``.

    The request's parts are all hashable names and numbers (a force set is remembered only by
    name).
    """
    _, norm, method, signed, errors, gradient, *options = key
    if not isinstance(norm, str) or not all(
        isinstance(v, (str, int, float, type(None))) for _, v in options
    ):
        raise TypeError("not a plain request")
    return Evaluation.checked(
        norm, method, signed=signed, errors=errors, gradient=gradient, **dict(options)
    )


GRADIENT_SETS = (L1, LInf)
"""The force sets whose quality ``gradient=True`` differentiates."""


def check_gradient_request(force_set: ForceSet, method: str, options: dict[str, Any]) -> None:
    r"""Raise :class:`~graspopt.InvalidGraspError` unless ``gradient=True`` can be given.

    The derivatives come from the exact method's certified face (closed-form support, no
    ``solver``), of the :math:`L_1` and :math:`L_\infty` qualities.
    """
    if method != "exact":
        raise InvalidGraspError(
            f"gradient=True needs method='exact' (its certified nearest facet), not {method!r}"
        )
    if type(force_set) not in GRADIENT_SETS:
        raise InvalidGraspError(
            f"gradient=True differentiates the 'l1' and 'linf' qualities, not {force_set.name!r}"
        )
    if "solver" in options:
        raise InvalidGraspError(
            "gradient=True uses the closed-form support function: leave solver= unset"
        )


def decided_alone(result: QualityResult, multiple: float) -> bool:
    """Whether a result's own bracket decides force closure as L1 would.

    The set is within ``multiple`` times :math:`W_{L_1}`. Also true when the result has no verdict
    to give: a run that stopped early, an error, an upper bound.
    """
    if result.status != "optimal":
        return True
    tau = FORCE_CLOSURE_RTOL
    return result.scaled_lower / multiple > tau or result.scaled_upper <= tau


def with_l1_verdict(result: QualityResult, l1: QualityResult) -> QualityResult:
    """An undecided ``result`` with the verdict of its grasp's L1 result."""
    if l1.force_closure is not False:
        if result.force_closure is None:
            return replace(result, force_closure=l1.force_closure)
        return result
    details = {
        **result.details,
        "reason": f"Q1 = {l1.upper:.3g} is not above the force-closure tolerance "
        f"{FORCE_CLOSURE_RTOL:.3g}: near the boundary the L1 verdict decides",
    }
    return replace(
        result,
        value=0.0,
        lower=0.0,
        force_closure=False,
        status="not_force_closure",
        details=details,
    )


def evaluated(
    evaluate: Callable[[], QualityResult], errors: str, norm: str | ForceSet, method: str
) -> QualityResult:
    """``evaluate()``; with ``errors="record"`` a graspopt error becomes a :func:`failed_result`."""
    if errors == "raise":
        return evaluate()
    try:
        return evaluate()
    except GraspOptError as exc:
        return failed_result(norm, method, str(exc))


@dataclass(frozen=True)
class MethodTask:
    """A picklable task: the method's function of one grasp, on the normalised set."""

    force_set: ForceSet
    method: str
    options: dict[str, Any]
    errors: str

    def __call__(self, grasp: Grasp) -> QualityResult:
        return evaluated(
            lambda: METHODS[self.method](grasp, self.force_set, **self.options),
            self.errors,
            self.force_set,
            self.method,
        )


@contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for the block (and back on after, if it was on).

    Building tens of thousands of results makes as many tracked objects, none of them in a cycle,
    and the collector's passes over them cost about a tenth of a compiled batch.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def quality(
    grasp: Grasp,
    norm: str | ForceSet = "l1",
    method: str = DEFAULT_METHOD,
    *,
    signed: bool = False,
    gradient: bool = False,
    **options: Any,
) -> QualityResult:
    r"""The quality Q of a grasp: the radius of the largest origin-centred ball in its wrench set.

    .. math:: Q = \min_{\|u\| = 1} h_W(u), \qquad h_W(u) = \max_{w \in W} u^\top w,

    and 0 when the grasp is not force closure. This is ``quality_many([grasp], ...)[0]``: one
    grasp is a batch of one through the same pipeline.

    Parameters
    ----------
    grasp : Grasp
    norm : {"l1", "linf"} or ForceSet
        ``"l1"`` bounds the total normal force (the paper's :math:`Q_1`), ``"linf"`` each finger's
        normal force (:math:`Q_\infty`); a :class:`~graspopt.core.ForceSet` gives any polyhedral bound.
    method : {"exact", "sampled", "hull"}
        ``"exact"`` (default) is certified (``lower <= Q <= upper`` within ``tol``);
        ``"sampled"`` an upper bound from ``directions`` LQ programs; ``"hull"`` the reference.
    signed : bool
        Report a grasp that is certified not force closure with minus the distance by which it
        misses (:mod:`graspopt.methods._signed`; L1, L∞ and Weighted force sets) instead of 0.
    gradient : bool
        Attach the derivatives of Q with respect to each contact's point, normal and friction,
        with a status saying whether Q is differentiable there (``result.gradient``, a
        :class:`~graspopt.methods.QualityGradient`: :mod:`graspopt.methods.gradient`); a grasp
        that misses force closure gets those of its signed quality. ``"l1"`` and ``"linf"``,
        ``method="exact"``.
    **options
        ``exact``: ``tol``, ``max_iterations``, ``time_limit``, ``solver`` (evaluate the support
        function by a program on that backend instead of the closed form), ``kernel``;
        ``sampled``: ``directions``, ``solver``; ``hull``: ``limit``.

    Returns
    -------
    QualityResult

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
    return Evaluation.of(norm, method, signed=signed, gradient=gradient, **options).run([g])[0]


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
    gradient: bool = False,
    **options: Any,
) -> QualityBatch:
    """:func:`quality` over many grasps, in-process, on a local process pool, or on Dask.

    Parameters
    ----------
    grasps : iterable of Grasp
    norm, method, signed, gradient, **options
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
    try:
        items = [as_grasp(g) for g in grasps]
    except TypeError:  # (a 0-d array is Iterable but cannot be iterated)
        raise InvalidGraspError(
            f"quality_many takes a list of grasps, got a {type(grasps).__name__}"
        ) from None
    names = None if ids is None else id_strings(ids, len(items))
    check_scale_out(processes, chunksize)
    evaluation = Evaluation.of(
        norm, method, signed=signed, errors=errors, gradient=gradient, **options
    )
    start = time.perf_counter()
    scale_out = ScaleOut(processes, client, chunksize, progress)
    batch = QualityBatch(evaluation.run(items, scale_out))
    batch.seconds = time.perf_counter() - start
    batch.workers = 1 if client is None and not processes else (processes or 0)
    batch.ids = names
    return batch


def force_closure(grasp: Grasp, solver: str | None = None) -> bool | None:
    r"""Whether the grasp is force closure: its contact forces can resist every wrench.

    The verdict of the exact L1 quality, ``quality(grasp, "l1", solver=solver).force_closure``:
    ``True`` when :math:`Q_1` is certified above the force-closure tolerance :math:`\tau`
    (:data:`graspopt.core._tolerances.FORCE_CLOSURE_RTOL`, on the scaled set), ``False`` when it
    is not, ``None`` in the rare case a run stops early with a bracket across :math:`\tau`.
    :func:`quality` with any norm, and :func:`quality_many`, give the same verdict.

    Examples
    --------
    >>> from graspopt import Grasp
    >>> force_closure(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5))
    True
    >>> force_closure(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.0))
    False
    """
    options: dict[str, Any] = {} if solver is None else {"solver": solver}
    return quality(grasp, "l1", **options).force_closure


__all__ = [
    "DEFAULT_METHOD",
    "ERROR_MODES",
    "METHODS",
    "OPTIONS",
    "Evaluation",
    "ScaleOut",
    "check_method_options",
    "failed_result",
    "force_closure",
    "quality",
    "quality_many",
]
