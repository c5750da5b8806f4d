"""Results are data: a frozen dataclass for one result, and a batch of them.

The dataclass carries the value, its certificate and how it was got.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core._arrays import FloatArray

if TYPE_CHECKING:
    from ._gradient_result import QualityGradient


@dataclass(frozen=True)
class QualityResult:
    r"""A grasp quality value and how it was obtained.

    Attributes
    ----------
    value : float
        The quality Q (0 when the grasp is not force closure).
    lower, upper : float
        A certified bracket ``lower <= Q <= upper``. Exact methods give ``lower == upper`` to
        rounding; a sampled upper bound gives ``lower = 0`` unless a bound is known.
    force_closure : bool or None
        ``True`` when the bracket certifies Q above the force-closure tolerance
        :math:`\tau` (:data:`graspopt.core._tolerances.FORCE_CLOSURE_RTOL`, on the scaled set), ``False`` when it
        certifies Q at or below it, ``None`` when the bracket straddles :math:`\tau` (undecided:
        a run stopped early, or a grasp within rounding of the tolerance).
    norm : str
        The force set (``"l1"``, ``"linf"``, ``"weighted"``, ...).
    method : str
        ``"hull"``, ``"sampled"`` or ``"exact"``.
    solver : str or None
        The backend that solved the programs, or ``None`` for closed forms and qhull.
    worst_direction : ndarray or None
        Unit wrench direction along which the grasp is weakest: the normal of the facet (or
        supporting hyperplane) of the wrench set nearest to the origin. For a grasp that is not
        force closure, a direction ``u`` with ``u . w <= 0`` for every achievable wrench.
    seconds : float
        Wall time of the computation.
    iterations : int
        Iterations (or programs solved) of the method.
    status : str
        How the computation ended; every status is listed in :data:`graspopt.methods.STATUSES`.
    certified : bool
        Whether ``lower <= Q <= upper`` is a theorem: closed-form support values and exact
        geometry, or, for the exact method with ``solver=``, the solver's answers made rigorous
        (:mod:`graspopt.programs._rigorous`). The sampled method's bounds are only as accurate as
        its solver's values (``False``).
    scaled_lower, scaled_upper : float
        Bounds on the inradius of the scaled wrench set :math:`DW` (force and torque parts
        brought to unit size: :func:`~graspopt.core._tolerances.scaling_metric`), which decide
        ``force_closure``: ``True`` when ``scaled_lower`` exceeds :math:`\tau`, ``False`` when
        ``scaled_upper`` is at most :math:`\tau`. They do not depend on the units, on
        :math:`\lambda` or on the force set's scale.
    details : dict
        Method-specific information (facet counts, per-direction tables, the reason for Q = 0).
    gradient : QualityGradient or None
        The derivatives of Q with respect to the contacts, with their status
        (``quality(..., gradient=True)``: :mod:`graspopt.methods.gradient`); ``None`` otherwise.
    """

    value: float
    lower: float
    upper: float
    force_closure: bool | None
    norm: str
    method: str
    solver: str | None = None
    worst_direction: FloatArray | None = None
    seconds: float = 0.0
    iterations: int = 0
    status: str = "optimal"
    certified: bool = True
    scaled_lower: float = 0.0
    scaled_upper: float = math.inf
    details: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)
    gradient: QualityGradient | None = field(default=None, compare=False, repr=False)

    @property
    def gap(self) -> float:
        """Width ``upper - lower`` of the certified bracket."""
        return self.upper - self.lower

    def __post_init__(self) -> None:
        if type(self.details) is not Details:
            object.__setattr__(self, "details", Details(self.details))

    @classmethod
    def assembled(cls, **fields: Any) -> QualityResult:
        """The result with every field given (``details`` a :class:`Details`).

        This is what ``__init__`` makes, without its frozen per-field ``object.__setattr__``,
        which costs a batch of the compiled loop as much as the rest of building a result (tens of
        thousands a second).
        """
        assert fields.keys() == FIELD_NAMES and type(fields["details"]) is Details
        result = cls.__new__(cls)
        result.__dict__.update(fields)
        return result

    def scaled(self, factor: float) -> QualityResult:
        """The result for the wrench set scaled by ``factor`` > 0.

        Q, its bracket and value scale; the direction, the verdict and the scaled set's bounds do
        not.
        """
        return replace(
            self, value=self.value * factor, lower=self.lower * factor, upper=self.upper * factor
        )

    def intersected(self, other: QualityResult) -> QualityResult:
        """The narrowest bracket that this result and ``other``, two of the same Q, both prove.

        Both brackets are theorems, so their intersection is one; a verdict either decided is
        kept (two certified verdicts cannot differ). The fields but the bracket, the value and
        the verdict are this result's.
        """
        lower, upper = max(self.lower, other.lower), min(self.upper, other.upper)
        closure = self.force_closure if self.force_closure is not None else other.force_closure
        if closure is False:
            value, lower = 0.0, 0.0
        else:
            lower = min(lower, upper)  # (rounding: two exact brackets may cross by an ulp)
            value = 0.5 * (lower + upper)
        return replace(
            self,
            value=value,
            lower=lower,
            upper=upper,
            force_closure=closure,
            scaled_lower=max(self.scaled_lower, other.scaled_lower),
            scaled_upper=min(self.scaled_upper, other.scaled_upper),
        )

    def check(self, rtol: float = 1e-9) -> None:
        r"""Raise ``AssertionError`` unless the bracket is ordered and contains the value.

        A grasp that misses force closure has ``value`` 0, or, for a signed result (one whose
        ``details`` carry ``"closure_distance"``), :math:`-D \le 0`.
        """
        slack = rtol * max(1.0, abs(self.upper))
        assert self.lower <= self.value + slack, (self.lower, self.value)
        assert self.value <= self.upper + slack, (self.value, self.upper)
        if self.force_closure is True:
            assert self.lower > 0, (self.force_closure, self.lower)
        if self.force_closure is False:
            if "closure_distance" in self.details:
                assert self.value <= 0, (self.force_closure, self.value)
            else:
                assert self.value == 0, (self.force_closure, self.value)

    def summary(self) -> dict[str, Any]:
        """The scalar fields as a flat dict (a row of :meth:`QualityBatch.to_frame`).

        Its keys are :data:`SUMMARY_COLUMNS`, in that order.
        """
        return {
            "value": self.value,
            "lower": self.lower,
            "upper": self.upper,
            "gap": self.gap,
            "force_closure": self.force_closure,
            "status": self.status,
            "certified": self.certified,
            "norm": self.norm,
            "method": self.method,
            "solver": self.solver,
            "iterations": self.iterations,
            "seconds": self.seconds,
        }

    def __repr__(self) -> str:
        bracket = (
            ""
            if self.gap <= 1e-12 * max(1.0, self.upper)
            else f" in [{self.lower:.6g}, {self.upper:.6g}]"
        )
        solver = f", solver={self.solver!r}" if self.solver else ""
        return (
            f"QualityResult(Q={self.value:.6g}{bracket}, norm={self.norm!r}, method={self.method!r}"
            f"{solver}, force_closure={self.force_closure}, status={self.status!r})"
        )


FIELD_NAMES = {f.name for f in fields(QualityResult)}


class QualityBatch(list[QualityResult]):
    """The results of :func:`quality_many`: a list of :class:`QualityResult` with timing.

    ``ids`` names the grasps (default their index); :meth:`to_frame` gives one row per grasp.
    """

    seconds: float = 0.0
    workers: int = 1
    ids: list[str] | None = None

    @property
    def throughput(self) -> float:
        """Grasps evaluated per second of wall time."""
        return len(self) / self.seconds if self.seconds > 0 else float("inf")

    def names(self) -> list[str]:
        """The grasps' ids (their indices as text when none were given)."""
        return list(self.ids) if self.ids is not None else [str(k) for k in range(len(self))]

    def to_frame(self) -> Any:
        """A pandas DataFrame with one row per grasp, indexed by ``id``.

        It has scalar columns only (see :meth:`QualityResult.summary`).
        """
        import pandas as pd

        rows = [r.summary() for r in self]
        frame = pd.DataFrame(rows, index=pd.Index(self.names(), name="id"), columns=SUMMARY_COLUMNS)
        frame.insert(0, "index", range(len(self)))
        return frame

    def __repr__(self) -> str:
        if not self:
            return "QualityBatch(0 results)"
        statuses: dict[str, int] = {}
        for r in self:
            statuses[r.status] = statuses.get(r.status, 0) + 1
        counts = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items(), key=lambda x: -x[1]))
        values = sorted(r.value for r in self)
        median = values[len(values) // 2]
        return (
            f"QualityBatch({len(self)} results: {counts}; Q median {median:.6g} in "
            f"[{values[0]:.6g}, {values[-1]:.6g}]; {self.seconds:.3g} s, "
            f"{self.throughput:,.0f} grasps/s)"
        )


SUMMARY_COLUMNS = (
    "value",
    "lower",
    "upper",
    "gap",
    "force_closure",
    "status",
    "certified",
    "norm",
    "method",
    "solver",
    "iterations",
    "seconds",
)
"""The columns of :meth:`QualityBatch.to_frame` after ``index`` (an empty batch has them too)."""


class Details(dict[str, Any]):
    """A result's ``details``: a plain dict whose repr summarises long values.

    Arrays show as ``<array (200, 6)>`` and long lists as ``<list of 200>``, so printing a result's
    details never floods a notebook; the values themselves are untouched.

    Examples
    --------
    >>> import numpy as np
    >>> Details(points=np.zeros((200, 6)), reason="ok")
    {'points': <array (200, 6)>, 'reason': 'ok'}
    """

    def __repr__(self) -> str:
        return "{" + ", ".join(f"{k!r}: {short_repr(v)}" for k, v in self.items()) + "}"


SHORT_ITEMS = 8
"""Lists and tuples up to this long are shown whole by :func:`short_repr`."""


def short_repr(value: Any) -> str:
    """A repr that never spells out a whole array or a long list."""
    if isinstance(value, np.ndarray):
        return repr(value) if value.size <= SHORT_ITEMS else f"<array {value.shape}>"
    if isinstance(value, (list, tuple)) and len(value) > SHORT_ITEMS:
        return f"<{type(value).__name__} of {len(value)}>"
    text = repr(value)
    return text if len(text) <= 200 else text[:120] + f"... ({len(text):,} characters)"
