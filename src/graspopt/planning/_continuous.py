r"""Continuous search: the best orientation inside each interval between critical orientations.

Inside an interval :math:`(\theta_a, \theta_b)` every jaw touches one fixed vertex and only the
contact normals turn with :math:`\theta`, so :math:`Q(\theta)` is a continuous function of one
variable (the paper's "further work": the infinite family of vertex grasps). It is maximised
over the feasible orientations by

1. a grid of :data:`GRID_POINTS` orientations spread evenly over the interval, plus the
   configuration's own candidate orientations (the two-jaw right-angle orientation), then
2. a bounded Brent search (:func:`scipy.optimize.minimize_scalar`) between the neighbours of the
   best grid point; the best orientation it tried is kept if it improves on the grid.

An infeasible orientation scores -1, below every feasible one (Q >= 0). The best found is never
worse than the best grid point; at the interval's ends the critical candidates (a jaw flush with an
edge, whose wrench set contains the vertex's) are evaluated separately.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._model import Candidate, Model
from ._sweep import Feature, Interval

GRID_POINTS = 8
"""Orientations sampled evenly inside each interval before refining."""

XATOL = 1e-7
"""Absolute orientation tolerance (radians) of the refinement."""

INFEASIBLE_SCORE = -1.0


def _score(candidate: Candidate) -> float:
    return candidate.value if candidate.feasible else INFEASIBLE_SCORE


def optimise_interval(model: Model, interval: Interval, seeds: Sequence[float] = ()) -> Candidate:
    """The best candidate found inside ``interval`` (feasible if any orientation tried is).

    Examples
    --------
    >>> import numpy as np
    >>> from graspopt.planning._polygon import as_planar_object
    >>> from graspopt.planning._grippers import TwoJawGripper
    >>> from graspopt.planning._sweep import critical_orientations
    >>> sq = as_planar_object([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> g = TwoJawGripper(mu=0.5)
    >>> _, ivs = critical_orientations(sq, g.jaw_angles, g.period)
    >>> best = optimise_interval(Model(sq, g, "l1", "hull"), ivs[0])
    >>> best.kind, round(best.orientation_deg, 3)
    ('vertex-vertex', 45.0)
    """
    import scipy.optimize

    features = tuple(Feature("vertex", v) for v in interval.vertices)
    width = interval.hi - interval.lo
    grid = [interval.lo + width * (i + 1) / (GRID_POINTS + 1) for i in range(GRID_POINTS)]
    thetas = sorted({*grid, *seeds})
    tried = model.candidates([(t, features, "continuous") for t in thetas])
    scores = [_score(c) for c in tried]
    k = int(np.argmax(scores))
    best = tried[k]
    lo = thetas[k - 1] if k > 0 else interval.lo
    hi = thetas[k + 1] if k + 1 < len(thetas) else interval.hi
    cache: dict[float, Candidate] = {}

    def objective(theta: float) -> float:
        cache[theta] = model.at(theta, features, "continuous")
        return -_score(cache[theta])

    if best.feasible and hi - lo > XATOL:
        res = scipy.optimize.minimize_scalar(
            objective, bounds=(lo, hi), method="bounded", options={"xatol": XATOL}
        )
        if not res.success:  # pragma: no cover - bounded Brent always terminates
            return best
        for candidate in cache.values():
            if _score(candidate) > _score(best):
                best = candidate
    return best


__all__ = ["GRID_POINTS", "XATOL", "optimise_interval"]
