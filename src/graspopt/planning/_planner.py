r"""The planner's entry point :func:`plan` and its result :class:`Plan`."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..core._arrays import check_option, numeric_array, whole_number
from ..core._forcesets import ForceSet, as_force_set
from ..errors import InvalidGraspError
from ._continuous import optimise_interval
from ._evaluate import resolve_method
from ._grippers import Gripper, ThreeJawGripper, as_gripper, scaled_gripper
from ._model import Candidate, Model, in_user_frame, rules
from ._polygon import PlanarObject, as_planar_object
from ._sweep import Feature, Interval, critical_orientations, features_at

SEARCHES = ("candidates", "continuous")

BOUNDARY_TOL = 1e-5
"""A continuous optimum this close (radians) to an interval's end is at the end."""


@dataclass(frozen=True, eq=False)
class Plan:
    """The ranked grasps of a polygon by a gripper.

    Attributes
    ----------
    object : PlanarObject
        The convex polygon planned on, with its centroid and torque weight, in the user's frame
        (the planner worked in ``object.local()``; candidates are reported in the user's frame).
    gripper : TwoJawGripper or ThreeJawGripper
    norm : str
        The force set (``"l1"``, ``"linf"``, ...).
    method : str
        The quality method used (the library default when ``plan(method=None)``).
    search : str
        ``"candidates"`` or ``"continuous"``.
    candidates : tuple of Candidate
        Feasible candidates first, each group by decreasing Q (ties, equal to
        :data:`TIE_DIGITS` digits, by orientation).
    notes : tuple of str
        What was assumed or changed (convex hull taken, checks skipped, ...).
    seconds : float
        Wall time of the plan.
    """

    object: PlanarObject
    gripper: Gripper
    norm: str
    method: str
    search: str
    candidates: tuple[Candidate, ...]
    notes: tuple[str, ...] = ()
    seconds: float = 0.0
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def best(self) -> Candidate | None:
        """The feasible candidate of largest Q, or ``None`` if no candidate is feasible."""
        first = self.candidates[0] if self.candidates else None
        return first if first is not None and first.feasible else None

    @property
    def feasible(self) -> tuple[Candidate, ...]:
        """The feasible candidates, best first."""
        return tuple(c for c in self.candidates if c.feasible)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (for ``graspopt plan --json``)."""
        best = self.best
        return {
            "polygon": self.object.vertices.tolist(),
            "centroid": self.object.centroid.tolist(),
            "lam": self.object.lam,
            "gripper": asdict(self.gripper),
            "norm": self.norm,
            "method": self.method,
            "search": self.search,
            "notes": list(self.notes),
            "seconds": self.seconds,
            "best": None if best is None else 0,
            "candidates": [c.to_dict() for c in self.candidates],
        }

    def __repr__(self) -> str:
        best = self.best
        head = (
            f"Plan({self.gripper.name}, {self.object.n}-gon, norm={self.norm!r}, "
            f"search={self.search!r}"
        )
        n_feasible = len(self.feasible)
        tail = f"best={best!r}" if best is not None else "no feasible grasp"
        return f"{head}, {len(self.candidates)} candidates ({n_feasible} feasible), {tail})"


TIE_DIGITS = 12
"""Qualities equal to this many significant digits are ties (ranked by orientation), so that
rounding does not decide between symmetric grasps."""


def _sort_key(candidate: Candidate) -> tuple[bool, float, float]:
    value = float(f"{candidate.value:.{TIE_DIGITS}g}")
    return (not candidate.feasible, -value, candidate.orientation_deg)


def _interval_configurations(
    obj: PlanarObject, gripper: Gripper, intervals: list[Interval]
) -> list[tuple[float, tuple[Feature, ...], str]]:
    """The paper's vertex configurations: the gripper rule's orientations inside each interval."""
    configs = []
    for iv in intervals:
        feats = tuple(Feature("vertex", v) for v in iv.vertices)
        configs += [(t, feats, "interval") for t in rules(gripper).interval_orientations(obj, iv)]
    return configs


def _continuous_search(
    model: Model, intervals: list[Interval], ends: list[tuple[Candidate, Candidate]]
) -> list[Candidate]:
    """The best orientation inside each interval, unless a critical candidate at an end beats it.

    A maximum found at an interval's end is the limit of the vertex contact, whose wrench set lies
    in the edge contact's there, so the critical candidate (if feasible) is at least as good.
    """
    out = []
    for iv, (left, right) in zip(intervals, ends, strict=True):
        seeds = _seeds(model, iv)
        best = optimise_interval(model, iv, seeds)
        at_end = [
            end
            for end, theta in ((left, iv.lo), (right, iv.hi))
            if abs(_raw_orientation(best.orientation, model.gripper.period, iv.lo) - theta)
            <= BOUNDARY_TOL
        ]
        if any(end.feasible and end.value >= best.value for end in at_end):
            continue
        out.append(best)
    return out


def _seeds(model: Model, interval: Interval) -> Sequence[float]:
    """Orientations the continuous search must try: those of ``search="candidates"``.

    So a continuous plan is never worse than the candidates plan of the same gripper.
    """
    return list(rules(model.gripper).interval_orientations(model.obj, interval))


def _raw_orientation(theta: float, period: float, lo: float) -> float:
    """``theta`` unwrapped by whole periods to the range of an interval starting at ``lo``."""
    while theta < lo - BOUNDARY_TOL:
        theta += period
    return theta


def _notes(obj: PlanarObject, gripper: Gripper) -> list[str]:
    notes = list(obj.notes)
    if isinstance(gripper, ThreeJawGripper) and gripper.finger_length is None:
        notes.append("finger_length not given: the collision and jaw-extent tests are skipped")
    return notes


def plan(
    polygon: Any,
    gripper: str | Gripper = "two-jaw",
    norm: str | ForceSet = "l1",
    search: str = "candidates",
    method: str | None = None,
    *,
    lam: float | str | None = None,
    mu: float | None = None,
    **quality_options: Any,
) -> Plan:
    r"""Plan grasps of a polygon with a two-jaw or three-jaw gripper (paper §5) and rank them by Q.

    Parameters
    ----------
    polygon : shapely Polygon, sequence of (x, y), WKT, GeoJSON, or a path to a shape file
        The object; a non-convex polygon is planned on its convex hull (noted in the plan).
    gripper : "two-jaw", "three-jaw", TwoJawGripper or ThreeJawGripper
    norm : "l1", "linf" or ForceSet
        The force bound (the paper plans with L1).
    search : "candidates" or "continuous"
        ``"candidates"``: the paper's finite set (a jaw flush with each edge; the vertex
        configurations). ``"continuous"``: the critical candidates plus, in every interval between
        critical orientations, the orientation of largest Q found by
        :func:`~graspopt.planning._continuous.optimise_interval`.
    method : str, optional
        Quality method; ``None`` takes ``graspopt.methods.DEFAULT_METHOD`` at call time.
    lam : float, "auto" or None
        Torque weight; default (``None`` or ``"auto"``) :math:`1/\rho^2`, :math:`\rho` the
        largest centroid-vertex distance.
    mu : float, optional
        Friction coefficient, overriding the gripper's.
    **quality_options
        Passed to the quality method.

    Returns
    -------
    Plan
        Candidates sorted feasible first, by decreasing Q; ``plan.best`` is the first feasible one.

    Examples
    --------
    >>> import graspopt
    >>> p = graspopt.plan([(0, 0), (2, 0), (2, 1), (0, 1)], "two-jaw", method="hull")
    >>> [c.kind for c in p.candidates]
    ['edge-edge', 'edge-edge', 'vertex-vertex', 'vertex-vertex']
    >>> p.best.contacts[0].points.tolist(), p.best.contacts[1].points.tolist()
    ([[2.0, 0.0], [2.0, 1.0]], [[0.0, 1.0], [0.0, 0.0]])
    """
    start = time.perf_counter()
    obj = as_planar_object(polygon, lam=lam)
    grip = as_gripper(gripper, mu=mu)
    check_option("search", search, SEARCHES)
    force_set = as_force_set(norm)
    method_name = resolve_method(method)
    local = obj.local()  # (plan where the numbers are well scaled; report in the user's frame)
    local_grip = scaled_gripper(grip, 1.0 / local.frame.scale)
    model = Model(local, local_grip, norm, method_name, dict(quality_options))
    criticals, intervals = critical_orientations(local, grip.jaw_angles, grip.period)
    configs = [(c.theta, c.features, "critical") for c in criticals]
    if search == "candidates":
        configs += _interval_configurations(local, local_grip, intervals)
    candidates = model.candidates(configs)
    if search == "continuous":
        n = len(criticals)
        ends = [(candidates[i], candidates[(i + 1) % n]) for i in range(n)]
        candidates += _continuous_search(model, intervals, ends)
    ranked = tuple(in_user_frame(c, obj) for c in sorted(candidates, key=_sort_key))
    counts = {"critical": len(criticals), "intervals": len(intervals), "candidates": len(ranked)}
    return Plan(
        obj,
        grip,
        force_set.name,
        method_name,
        search,
        ranked,
        tuple(_notes(obj, grip)),
        time.perf_counter() - start,
        counts,
    )


def sweep_orientations(
    polygon: Any,
    gripper: str | Gripper = "two-jaw",
    orientations: int | Sequence[float] = 720,
    norm: str | ForceSet = "l1",
    method: str | None = None,
    *,
    lam: float | str | None = None,
    mu: float | None = None,
) -> list[Candidate]:
    """Evaluate the same gripper model at many orientations (a brute-force check of :func:`plan`).

    Parameters
    ----------
    orientations : int or sequence of float
        A number of orientations spread evenly over the gripper's period, or the orientations
        (radians) themselves (taken modulo a whole turn). The touched features are found directly at each one.

    Returns
    -------
    list of Candidate
        In the order of the orientations, with ``source="sweep"``.
    """
    obj = as_planar_object(polygon, lam=lam)
    grip = as_gripper(gripper, mu=mu)
    as_force_set(norm)  # a bad norm fails here, before any work
    local = obj.local()
    model = Model(
        local, scaled_gripper(grip, 1.0 / local.frame.scale), norm, resolve_method(method)
    )
    thetas = _orientations(orientations, grip.period)
    configs = [(t, features_at(local, grip.jaw_angles, t), "sweep") for t in thetas]
    return [in_user_frame(c, obj) for c in model.candidates(configs)]


MAX_SWEEP_ORIENTATIONS = 10**6
"""Most orientations :func:`sweep_orientations` evaluates in one call."""


def _orientations(orientations: int | Sequence[float], period: float) -> list[float]:
    """A count spread evenly over ``period``, or the orientations themselves, checked."""
    if isinstance(orientations, (int, np.integer)) and not isinstance(orientations, bool):
        count = whole_number(
            orientations, "orientations", minimum=1, maximum=MAX_SWEEP_ORIENTATIONS
        )
        return [float(t) for t in np.arange(count) * period / count]
    thetas = numeric_array(orientations, "orientations", max_size=MAX_SWEEP_ORIENTATIONS)
    if thetas.ndim != 1 or thetas.size == 0 or not np.all(np.isfinite(thetas)):
        raise InvalidGraspError(
            "orientations must be a count or a non-empty list of finite angles (radians)"
        )
    return [float(t) for t in np.mod(thetas, 2 * np.pi)]  # (a whole turn is the same grasp)


__all__ = ["BOUNDARY_TOL", "SEARCHES", "Plan", "plan", "sweep_orientations"]
