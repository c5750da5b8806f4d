"""The exact method's settings: the defaults, their checks and the statuses a run ends with."""

from __future__ import annotations

from dataclasses import dataclass

from ...core._arrays import real_number, whole_number
from ...errors import InvalidGraspError

POLYHEDRAL_TOL = 1e-10
"""Default relative gap for polyhedral wrench sets (pyramids): exact to rounding."""


SMOOTH_TOL = 1e-6
"""Default relative gap for exact cones and soft fingers."""


MAX_ITERATIONS = 20_000


TIME_LIMIT = 10.0
"""Default wall-time bound of one evaluation, in seconds: a run that reaches it stops with
``status="time_limit"`` and the certified bracket it has."""


STATUSES = {
    "optimal": "the bracket closed to tol (or to the method's resolution, for a tiny Q)",
    "not_force_closure": "a certified direction u along which the scaled set reaches at most tau: "
    "reported as Q = 0 (upper keeps the bound on Q)",
    "degenerate": "the wrench set lies in a hyperplane (u = worst_direction is normal to it): Q = 0",
    "max_iterations": "stopped after max_iterations steps; the bracket is certified",
    "time_limit": "stopped after time_limit seconds; the bracket is certified",
    "stalled": "rounding kept defeating the polytope updates; the bracket is certified",
    "solver_limited": "the solver's answers (solver=) bound Q no closer than this bracket, wider "
    "than tol; the bracket is certified",
}
"""Every status the exact method returns, and what it means."""


MAX_ITERATIONS_LIMIT = 2**31 - 1
"""The largest ``max_iterations`` (the compiled loop counts steps in a C ``int``)."""


def check_exact_options(
    tol: float | None, max_iterations: int, time_limit: float
) -> tuple[float | None, int, float]:
    """The exact method's options, validated (an :class:`~graspopt.InvalidGraspError` names a bad one).

    ``tol`` is ``None`` or a number in :math:`[0, 1)`, ``max_iterations`` a whole number in
    :math:`[1, 2^{31} - 1]`, ``time_limit`` a positive number of seconds (``math.inf``: none).
    """
    if tol is not None:
        tol = real_number(tol, "tol", minimum=0.0)
        if not tol < 1.0:
            raise InvalidGraspError(
                f"tol={tol}: the relative gap (upper - lower) / upper must be in [0, 1)"
            )
    max_iterations = whole_number(
        max_iterations, "max_iterations", minimum=1, maximum=MAX_ITERATIONS_LIMIT
    )
    time_limit = real_number(time_limit, "time_limit", positive=True, finite=False)
    return tol, max_iterations, time_limit


@dataclass(frozen=True)
class LoopSettings:
    """The compiled loop's settings for a batch, checked, with the default ``tol`` resolved.

    The check is :func:`.check_exact_options`. ``tol`` is for polyhedral sets, ``curved_tol`` for
    exact cones and soft fingers (the same unless ``tol`` was left at its default:
    :data:`POLYHEDRAL_TOL` and :data:`SMOOTH_TOL`, as :func:`~._loop.exact_quality` resolves them).
    """

    tol: float
    max_iterations: int
    time_limit: float
    curved_tol: float = SMOOTH_TOL

    @classmethod
    def of(cls, tol: float | None, max_iterations: int, time_limit: float) -> LoopSettings:
        tol, max_iterations, time_limit = check_exact_options(tol, max_iterations, time_limit)
        if tol is None:
            return cls(POLYHEDRAL_TOL, max_iterations, time_limit, SMOOTH_TOL)
        return cls(tol, max_iterations, time_limit, tol)

    def tol_for(self, curved: bool) -> float:
        """The relative gap a run stops at: ``curved_tol`` for a curved set, else ``tol``."""
        return self.curved_tol if curved else self.tol
