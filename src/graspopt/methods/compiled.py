r"""The exact method's whole loop in compiled code, for one grasp or a batch.

For polyhedral wrench sets with closed-form support — pyramids (and planar or frictionless cones)
under :class:`~graspopt.L1`, :class:`~graspopt.LInf` or :class:`~graspopt.Weighted` — the loop of
:mod:`.exact` runs in C (``_exact.c``): the starting simplex, the support points, the
beneath–beyond steps and the certified bracket, with the GIL released. Grasps of one shape are
stacked and handed over in one call; :func:`solve_compiled` splits them into such groups. The
Python loop of :mod:`.exact` stays the readable reference; the two are tested against each other
and agree to rounding, status for status.

A grasp whose polytope the compiled loop cannot update (a step torn after its retries, where the
Python loop rebuilds the polytope with qhull) is run by the Python loop instead; so is every grasp
when the extension was not built (no C compiler at install).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..core.arrays import FloatArray
from ..core.forcesets import L1, ForceSet, LInf, Weighted
from ..core.grasp import Grasp
from ..core.tolerances import FORCE_CLOSURE_RTOL, RANK_RTOL, wrench_parts
from ..core.wrench import primitive_wrenches_many, wrench_shape
from . import exact
from .polytope import INITIAL_ROWS, VISIBILITY_RETRIES, VISIBILITY_RETRY_FACTOR, VISIBLE_RTOL
from .polytope_step import compiled_module
from .result import QualityResult

STATUS_NAMES = (
    "optimal",
    "not_force_closure",
    "degenerate",
    "max_iterations",
    "time_limit",
    "fallback",
    "no_memory",
)
"""The compiled loop's statuses, by code (``SOLVE_OPTIMAL`` = 0, ...): the Python loop's names;
``fallback`` and ``no_memory`` send the grasp to the Python loop."""


def compiled_kind(force_set: ForceSet) -> int | None:
    """The compiled loop's code for a force set, or ``None`` if it is not one it handles."""
    if compiled_module is None:
        return None
    kinds: dict[type, int] = {
        L1: compiled_module.SET_L1,
        LInf: compiled_module.SET_LINF,
        Weighted: compiled_module.SET_WEIGHTED,
    }
    return kinds.get(type(force_set))


def handles(grasp: Grasp, force_set: ForceSet) -> bool:
    """Whether the compiled loop can evaluate this grasp under this force set."""
    return grasp.is_polyhedral and compiled_kind(force_set) is not None


def batch_scales(wrenches: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The scaling metric and force-closure tolerance of each grasp of a stack (G, n, m, p), as
    :func:`~graspopt.core.tolerances.scaling_metric` and ``closure_tolerance`` give them."""
    G, _, _, p = wrenches.shape
    flat = wrenches.reshape(G, -1, p)
    force, torque = wrench_parts(p)
    sizes = np.stack(
        [
            np.sqrt(np.einsum("gkp,gkp->gk", flat[..., force], flat[..., force])).max(axis=1),
            np.sqrt(np.einsum("gkp,gkp->gk", flat[..., torque], flat[..., torque])).max(axis=1),
        ],
        axis=1,
    )  # (G, 2)
    metric = np.ones((G, p))
    inverse = np.where(sizes > 0, 1.0 / np.where(sizes > 0, sizes, 1.0), 1.0)
    metric[:, force] = inverse[:, :1]
    metric[:, torque] = inverse[:, 1:]
    positive = np.where(sizes > 0, sizes, np.inf).min(axis=1)
    tau = np.where(np.isfinite(positive), FORCE_CLOSURE_RTOL * positive, 0.0)
    return metric, tau


def solve_compiled(
    grasps: Sequence[Grasp],
    force_set: ForceSet,
    *,
    tol: float | None = None,
    max_iterations: int = exact.MAX_ITERATIONS,
    time_limit: float = exact.TIME_LIMIT,
) -> list[QualityResult]:
    """:func:`~.exact.exact_quality` of each grasp, by the compiled loop, in the order given.

    Every grasp must be one the compiled loop :func:`handles`; grasps of one shape (contacts,
    dimension, contact model, generators) go to C in one call.
    """
    tol, max_iterations, time_limit = exact.check_exact_options(tol, max_iterations, time_limit)
    kind = compiled_kind(force_set)
    assert kind is not None and compiled_module is not None
    results: list[QualityResult | None] = [None] * len(grasps)
    groups: dict[tuple[int, int, str, int], list[int]] = {}
    for k, g in enumerate(grasps):
        groups.setdefault(wrench_shape(g), []).append(k)
    for members in groups.values():
        batch = [grasps[k] for k in members]
        for k, result in zip(
            members,
            _solve_group(batch, force_set, kind, tol, max_iterations, time_limit),
            strict=True,
        ):
            results[k] = result
    return [r for r in results if r is not None]


def _solve_group(
    grasps: list[Grasp],
    force_set: ForceSet,
    kind: int,
    tol: float | None,
    max_iterations: int,
    time_limit: float,
) -> list[QualityResult]:
    assert compiled_module is not None
    start = time.perf_counter()
    wrenches = primitive_wrenches_many(grasps)  # (G, n, m, p)
    G, n, m, p = wrenches.shape
    metric, tau = batch_scales(wrenches)
    limits = None
    if kind == compiled_module.SET_WEIGHTED:
        bounds = force_set.contact_limits(n)
        assert bounds is not None
        limits = np.ascontiguousarray(np.tile(bounds, (G, 1)))
    gap = tol if tol is not None else exact.POLYHEDRAL_TOL
    out = _Outputs(G, p)
    compiled_module.solve(
        np.ascontiguousarray(wrenches.reshape(-1, p)),
        n,
        m,
        kind,
        limits,
        metric,
        tau,
        gap,
        time_limit,
        max_iterations,
        RANK_RTOL,
        VISIBLE_RTOL,
        exact.NOISE_RTOL,
        VISIBILITY_RETRY_FACTOR,
        VISIBILITY_RETRIES,
        INITIAL_ROWS,
        *out.arrays(),
    )
    return [
        _result(
            grasps[g], force_set, out, g, float(tau[g]), gap, start, tol, max_iterations, time_limit
        )
        for g in range(G)
    ]


class _Outputs:
    """The arrays the compiled loop writes its outcomes into, one row per grasp."""

    def __init__(self, G: int, p: int) -> None:
        self.status = np.zeros(G, dtype=np.int64)
        self.lower = np.zeros(G)
        self.upper = np.zeros(G)
        self.direction = np.zeros((G, p))
        self.iterations = np.zeros(G, dtype=np.int64)
        self.vertices = np.zeros(G, dtype=np.int64)
        self.facets = np.zeros(G, dtype=np.int64)
        self.seconds = np.zeros(G)

    def arrays(self) -> tuple[Any, ...]:
        return (
            self.status,
            self.lower,
            self.upper,
            self.direction,
            self.iterations,
            self.vertices,
            self.facets,
            self.seconds,
        )


def _result(
    grasp: Grasp,
    force_set: ForceSet,
    out: _Outputs,
    g: int,
    tau: float,
    gap: float,
    start: float,
    tol: float | None,
    max_iterations: int,
    time_limit: float,
) -> QualityResult:
    status = STATUS_NAMES[int(out.status[g])]
    if status in ("fallback", "no_memory"):  # (the Python loop can rebuild with qhull)
        return exact.exact_quality(
            grasp,
            force_set,
            tol=tol,
            max_iterations=max_iterations,
            time_limit=time_limit,
            kernel="numpy",
        )
    bracket = exact.Bracket(
        lower=float(out.lower[g]),
        upper=float(out.upper[g]),
        direction=out.direction[g].copy(),
        iterations=int(out.iterations[g]),
    )
    details: dict[str, Any] = {"kernel": "compiled", "loop": "compiled", "tol": gap, "tau": tau}
    if status == "degenerate":
        details["reason"] = exact.STATUSES["degenerate"]
    else:
        details.update(vertices=int(out.vertices[g]), facets=int(out.facets[g]), rebuilds=0)
    return exact.bracket_result(
        bracket, status, force_set, tau, start, details, seconds=float(out.seconds[g])
    )


__all__ = ["STATUS_NAMES", "batch_scales", "compiled_kind", "handles", "solve_compiled"]
