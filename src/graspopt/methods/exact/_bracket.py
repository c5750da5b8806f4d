"""The certified bracket of a run, and the result it becomes (for both loops)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core._arrays import FloatArray
from ...core._forcesets import ForceSet
from ...core._tolerances import FORCE_CLOSURE_RTOL
from .._result import Details, QualityResult

SEPARATED = (
    "a direction u with h(u) at most tau in the scaled coordinates: no ball of radius tau fits"
)


@dataclass
class Bracket:
    """The certified bracket of one run.

    It holds Q's bracket (original metric), and the scaled set's inradius bounds that decide force
    closure (``scaled_lower`` is the scaled inradius of the final inner polytope, ``scaled_upper``
    the least scaled support value asked).
    """

    lower: float = 0.0
    upper: float = math.inf
    direction: FloatArray | None = None
    iterations: int = 0
    scaled_lower: float = 0.0
    scaled_upper: float = math.inf

    def bound_above(self, h: float, u: FloatArray, metric: FloatArray) -> None:
        """Q <= h(u); and the scaled set reaches h(u) / |D^-1 u| along D^-1 u (normalised)."""
        if h < self.upper:
            self.upper, self.direction = h, u
        self.scaled_upper = min(self.scaled_upper, h / float(np.linalg.norm(u / metric)))

    def bound_below(self, distance: float) -> None:
        self.lower = max(self.lower, distance)


def bracket_result(
    bracket: Bracket,
    status: str,
    force_set: ForceSet,
    start: float,
    details: dict[str, Any],
    *,
    solver: str | None = None,
    seconds: float | None = None,
) -> QualityResult:
    r"""The :class:`QualityResult` of a finished run (the Python loop's and the compiled one's).

    The force-closure verdict is ``True`` when the scaled inradius exceeds :math:`\tau` =
    :data:`~graspopt.core._tolerances.FORCE_CLOSURE_RTOL`, ``False`` when a scaled support value
    is at most :math:`\tau` (then Q is reported as 0, with the certified ``upper`` kept) and
    ``None`` otherwise; a degenerate set has Q = 0 with ``upper = 0``. Where the two bounds cross — by a few units in
    the last place when the nearest facet supports W exactly, or by a solver's error — they are
    put back in order (with a solver, every bound is still one: its answers are made rigorous).
    """
    lower, upper = bracket.lower, bracket.upper
    tau = FORCE_CLOSURE_RTOL
    if status == "degenerate":
        lower = upper = 0.0
    if bracket.scaled_lower > tau and lower > 0:
        closure: bool | None = True
    elif bracket.scaled_upper <= tau or status == "degenerate":
        closure = False
    else:
        closure = None
    if closure is False:
        if status != "degenerate":
            status = "not_force_closure"
            details.setdefault("reason", SEPARATED)
        value, lower, upper = 0.0, 0.0, max(0.0, upper)
    else:
        if lower > upper:  # rounding (a few ulps): keep them ordered
            lower, upper = upper, lower
        value = 0.5 * (lower + upper)
    return QualityResult.assembled(
        value=value,
        lower=lower,
        upper=upper,
        force_closure=closure,
        norm=force_set.name,
        method="exact",
        solver=solver,
        worst_direction=bracket.direction,
        seconds=time.perf_counter() - start if seconds is None else seconds,
        iterations=bracket.iterations,
        status=status,
        certified=True,
        scaled_lower=bracket.scaled_lower,
        scaled_upper=bracket.scaled_upper,
        details=details if type(details) is Details else Details(details),
        gradient=None,
    )
