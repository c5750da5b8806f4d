r"""Q as the minimum of LQ over a fixed set of directions: an upper bound.

.. math:: \hat Q_K = \min_{k \le K} LQ(d_k) \;\ge\; Q .

Each :math:`LQ(d_k)` is one solve of the grasp's :class:`~graspopt.programs.DirectionProgram`.
The bound converges from above as the directions fill the sphere, but slowly: the error of the
best of K directions near the weakest one shrinks like the covering radius, about
:math:`K^{-2/(p-1)}` — :math:`K^{-1}` in the plane (p = 3) but only :math:`K^{-2/5}` in space
(p = 6); a 4-contact, 8-edge grasp was still 12% high after 300 directions. ``method="exact"``
gives the certified value.

A lower bound comes free: the boundary points :math:`LQ(d_k) d_k` lie in W, so the ball inside
their convex hull is inside W; it is reported as ``lower`` when qhull can build that hull. (The
points are each program's forces moved into the cones, so they lie in W whatever the solver's
accuracy.)
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike

from ..core._arrays import FloatArray, numeric_array, whole_number
from ..core._forcesets import ForceSet
from ..core._grasp import Grasp
from ..core._tolerances import FORCE_CLOSURE_RTOL
from ..errors import InvalidGraspError, SolverError
from ._hull import HULL_POINT_LIMIT, nearest_facet
from ._result import QualityResult

DEFAULT_DIRECTIONS = 200
MAX_DIRECTIONS = HULL_POINT_LIMIT
"""The most directions ``sampled`` accepts: each is one program, and the lower bound is the hull
of their boundary points, which the hull reference's own limit bounds."""


def direction_set(p: int, count: int) -> FloatArray:
    r"""A deterministic, well-spread set of ``count`` unit directions in R^p, in antipodal pairs.

    It starts with the 2p coordinate directions :math:`\pm e_k`, then adds antipodal pairs of a
    scrambled Sobol sequence (seed 0) mapped to the sphere through the normal quantile function
    (planar wrench space, p = 3, uses a Fibonacci spiral instead, which covers the sphere more
    evenly).
    """
    if count < 2 * p:
        raise InvalidGraspError(f"directions={count}: at least 2p = {2 * p} directions are needed")
    axes = np.vstack([np.eye(p), -np.eye(p)])
    pairs = (count - 2 * p + 1) // 2
    if pairs == 0:
        return axes[:count]
    if p == 3:
        k = np.arange(pairs) + 0.5
        z = 1 - k / pairs  # upper hemisphere only; antipodes fill the other half
        phi = np.pi * (1 + 5**0.5) * k
        r = np.sqrt(1 - z**2)
        half = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    else:
        import scipy.stats  # (on first use: scipy.stats takes longer to import than graspopt)

        power = max(0, int(np.ceil(np.log2(pairs))))
        sobol = scipy.stats.qmc.Sobol(p, scramble=True, seed=0).random_base2(power)[:pairs]
        half = scipy.stats.norm.ppf(np.clip(sobol, 1e-12, 1 - 1e-12))
        half /= np.linalg.norm(half, axis=1, keepdims=True)
    return np.vstack([axes, half, -half])[:count]


def sampled_quality(
    grasp: Grasp,
    force_set: ForceSet,
    *,
    directions: int | ArrayLike = DEFAULT_DIRECTIONS,
    solver: str | None = None,
) -> QualityResult:
    """Minimum of LQ over ``directions`` (a count, or an array of shape (K, p)).

    ``details["table"]`` holds one row per direction: the direction, LQ, the solver status and
    iterations, and :math:`h(u)` at the dual's supporting normal.
    """
    from ..programs._direction import DirectionProgram

    start = time.perf_counter()
    p = grasp.wrench_dim
    if isinstance(directions, (int, np.integer)) and not isinstance(directions, bool):
        count = whole_number(directions, "directions", minimum=2 * p, maximum=MAX_DIRECTIONS)
        D = direction_set(p, count)
    else:
        D = np.atleast_2d(numeric_array(directions, "directions", max_size=MAX_DIRECTIONS * p))
        if D.ndim != 2 or D.shape[1] != p or D.shape[0] == 0:
            raise InvalidGraspError(f"directions must have shape (K, {p}), got {D.shape}")
        if not np.all(np.isfinite(D)) or not np.all(np.linalg.norm(D, axis=1) > 0):
            raise InvalidGraspError("directions must be finite and nonzero")
    program = DirectionProgram(grasp, force_set, solver)
    rows = [program.solve(d) for d in D]
    values = np.array([r.value for r in rows])
    good = np.isfinite(values)
    if not np.any(good):
        raise SolverError(
            f"{program.backend.name} solved none of the {len(rows)} direction programs"
        )
    values = np.where(good, values, np.inf)
    best = int(np.argmin(values))
    upper = float(values[best])
    scale = float(np.max(np.abs(program.variables.wrench)))
    closure = upper > FORCE_CLOSURE_RTOL * scale
    lower = 0.0
    if closure:
        boundary = np.array([r.point for r in rows if r.point is not None])
        q_in, _, _ = nearest_facet(boundary)
        lower = max(0.0, min(q_in, upper))
    table = [
        {
            "direction": r.direction,
            "value": r.value,
            "status": r.status,
            "iterations": r.iterations,
            "support_value": r.support_value,
        }
        for r in rows
    ]
    return QualityResult(
        value=upper if closure else 0.0,
        lower=lower,
        upper=upper if closure else 0.0,
        force_closure=closure,
        norm=force_set.name,
        method="sampled",
        solver=program.backend.name,
        worst_direction=rows[best].direction,
        seconds=time.perf_counter() - start,
        iterations=len(rows),
        certified=False,  # (its bounds are as accurate as the solver's values of LQ)
        status=("upper_bound" if closure else "not_force_closure")
        + ("" if np.all(good) else "_with_failures"),
        details={
            "table": table,
            "directions": len(rows),
            "failed_directions": int(np.sum(~good)),
            "inaccurate_directions": sum(r.status == "inaccurate" for r in rows),
            "best_dual_bound": float(np.nanmin([r.support_value for r in rows])),
        },
    )
