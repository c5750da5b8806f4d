r"""What every convention preset shares.

That is the resolved grasp description, the tool's wrench set, and the interface a tool model
implements.

A preset (:class:`Convention`) turns the fields of a table row into a :class:`GraspSpec` — every
choice the tool makes, filled from its defaults where the row is silent and never overriding what
the row states — and the spec into a :class:`ToolGrasp`: graspopt's :class:`~graspopt.Grasp` and
force set whose wrench set is the tool's, together with the tool's own wrench list in the tool's
order. ``graspopt.quality`` on the pair gives the Q of the tool's wrench set;
:meth:`Convention.tool_number` adds what the tool does around it (−1 or 0 without force closure,
Dex-Net's slip check and its distance from outside, ...); :meth:`Convention.explain` names the
tool behaviour that reproduces a reported number, and :meth:`Convention.reproduces` says whether
a number is within the tool's known accuracy of a value.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ...core._arrays import FloatArray
from ...core._forcesets import ForceSet
from ...core._grasp import Grasp
from ...errors import InvalidGraspError
from ...methods._hull import nearest_facet
from ...methods._pipeline import quality as graspopt_quality
from ...methods._result import QualityResult

RTOL = 1e-6
"""Default relative tolerance of a match (tools print 6 to 10 digits)."""

ATOL = 1e-9
"""Default absolute tolerance of a match (for values near 0)."""


@dataclass(frozen=True)
class Tolerance:
    r"""When two numbers count as the same: :math:`|a - b| \le` ``atol`` + ``rtol`` :math:`|b|`."""

    rtol: float = RTOL
    atol: float = ATOL

    def close(self, a: float, b: float) -> bool:
        """Whether ``a`` equals ``b`` (the reference) within the tolerance."""
        return bool(abs(a - b) <= self.atol + self.rtol * abs(b))


MATCH = Tolerance()
"""The default match tolerance."""


@dataclass(frozen=True, eq=False)
class GraspSpec:
    """Every choice that turns a grasp description into a tool's wrench set (resolved fields).

    ``normals`` point into the object. ``tangent`` (the first tangent of each contact) overrides
    the ``frame`` rule. ``filled`` lists the fields a preset supplied because the row did not
    state them.
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    norm: str = "l1"
    edges: int = 8
    contact: str = "hard"
    cone: str = "pyramid"
    torsion: FloatArray | None = None
    torque: str = "lambda"
    lam: float = 1.0
    torque_scaling: float | None = None
    max_radius: float | None = None
    center: FloatArray | None = None
    frame: str = "graspopt"
    tangent: FloatArray | None = None
    cosine_weighted: bool = False
    cosine: FloatArray | None = None
    approach: FloatArray | None = None
    slip_check: bool = False
    soft_fingers: bool = False
    finger_radius: float | None = None
    vertices: FloatArray | None = None
    faces: tuple[tuple[int, ...], ...] | None = None
    wrench_norm_thresh: float | None = None
    source: str = ""
    filled: tuple[str, ...] = ()

    @property
    def n_contacts(self) -> int:
        return int(self.points.shape[0])

    @property
    def dim(self) -> int:
        return int(self.points.shape[1])

    def changed(self, **changes: Any) -> GraspSpec:
        """A copy with some fields changed (a hypothesis about the tool's choices)."""
        return replace(self, **changes)


@dataclass(frozen=True, eq=False)
class ToolGrasp:
    r"""A tool's wrench set in graspopt's terms, and the tool's own wrench list.

    Attributes
    ----------
    convention : str
        The preset that built it.
    spec : GraspSpec
        The resolved choices.
    grasp : Grasp or None
        The graspopt grasp (contacts that cannot push, cosine factor 0, are left out; ``None``
        when none can). Unpacking a ``ToolGrasp`` gives ``(grasp, force_set)``.
    force_set : ForceSet
    wrenches : ndarray, shape (k, p)
        The tool's wrenches in the tool's order: Dex-Net's grasp-matrix columns (forces then
        scaled torques, contact-major, soft-finger torsion columns last), GraspIt!'s per-contact
        friction-edge wrenches stacked contact by contact.
    contact_of : ndarray, shape (k,)
        The contact each wrench belongs to.
    free : ndarray, shape (k,)
        True for wrenches with no normal force (Dex-Net's soft-finger torsion): these make the
        set a finite point set that no :class:`~graspopt.Grasp` describes, so its Q comes from the
        hull of the points (exact for a finite set).
    slipping : ndarray, shape (n,)
        Contacts whose closing direction is outside the friction cone (Dex-Net's slip check).
    """

    convention: str
    spec: GraspSpec
    grasp: Grasp | None
    force_set: ForceSet
    wrenches: FloatArray
    contact_of: np.ndarray
    free: np.ndarray
    slipping: np.ndarray
    notes: tuple[str, ...] = ()
    _cache: dict[str, Any] = field(default_factory=dict, repr=False)

    def __iter__(self) -> Iterator[Any]:
        yield self.grasp
        yield self.force_set

    @property
    def norm(self) -> str:
        return self.spec.norm

    @property
    def is_finite_set(self) -> bool:
        """Whether the wrench set is a finite point list graspopt's Grasp cannot describe."""
        return bool(np.any(self.free)) or self.grasp is None

    def contact_sets(self) -> list[FloatArray]:
        """The tool's wrenches of each contact (free wrenches included with their contact)."""
        return [self.wrenches[self.contact_of == i] for i in range(self.spec.n_contacts)]

    def hull_points(self, *, with_origin: bool) -> FloatArray:
        """The points whose convex hull is the tool's wrench set.

        L1: the wrenches (and the origin if ``with_origin``); L∞: the Minkowski sum of each
        contact's wrenches with the origin, :math:`(m+1)^n` points, in the order of GraspIt!'s
        ``minkowskiSum`` (contact 0 the outermost loop; each contact first without a
        contribution, then its wrenches in order), which its planar mis-packing depends on
        (:mod:`._graspit_planar`).
        """
        p = self.wrenches.shape[1]
        if self.spec.norm == "l1":
            zero = np.zeros((1 if with_origin else 0, p))
            return np.vstack([zero, self.wrenches])
        total = np.zeros((1, p))
        for block in self.contact_sets():
            options = np.vstack([np.zeros((1, p)), block])
            total = (total[:, None, :] + options[None, :, :]).reshape(-1, p)
        return total

    def hull_size(self) -> int:
        """How many points :meth:`hull_points` has."""
        if self.spec.norm == "l1":
            return int(self.wrenches.shape[0]) + 1
        return int(np.prod([len(b) + 1 for b in self.contact_sets()], dtype=np.float64))

    def quality(self, method: str = "exact", **options: Any) -> QualityResult:
        """The graspopt Q of the tool's wrench set.

        It is computed by the exact method, or by the hull of the points for a finite set with
        free wrenches. Cached per method.
        """
        key = f"{method}{sorted(options.items())}"
        if key not in self._cache:
            self._cache[key] = self._quality(method, options)
        result: QualityResult = self._cache[key]
        return result

    def _quality(self, method: str, options: dict[str, Any]) -> QualityResult:
        if not self.is_finite_set:
            assert self.grasp is not None
            return graspopt_quality(self.grasp, self.force_set, method, **options)
        start = time.perf_counter()
        if self.spec.norm != "l1":
            raise InvalidGraspError("free (torsion-only) wrenches are modelled for the L1 set only")
        q, direction, info = nearest_facet(self.hull_points(with_origin=True))
        closure = q > 0
        return QualityResult(
            value=max(q, 0.0),
            lower=max(q, 0.0),
            upper=max(q, 0.0),
            force_closure=closure,
            norm="l1",
            method="hull",
            worst_direction=direction,
            seconds=time.perf_counter() - start,
            status="optimal" if closure else "not_force_closure",
            details={**info, "via": "hull of the tool's finite wrench set"},
        )

    def cached(self, key: str, compute: Any) -> Any:
        """``compute()`` once per tool grasp (outside distances, affine dimensions)."""
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]


@dataclass(frozen=True)
class ToolNumber:
    """What a tool reports for a wrench set, and the rule of the tool that produced it.

    ``rule`` is ``"quality"`` when the tool reports Q itself, otherwise the id of the tool
    behaviour (e.g. ``"graspit_non_closure"``, ``"dexnet_slip"``). ``wrench_dim`` is the
    dimension of the wrench space the tool computed the number in, where the tool's accuracy
    depends on it (GraspIt!'s qhull pre-merge bound); ``None`` when it does not.
    """

    value: float
    rule: str = "quality"
    wrench_dim: int | None = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class Fit:
    """An explanation of a reported number: its cause id and the number it predicts."""

    cause: str
    value: float


@dataclass(frozen=True)
class Cause:
    """A documented reason why a tool's number differs from graspopt's Q.

    ``kind`` is ``"tool"`` (the tool's own rule around Q, such as −1 without force closure),
    ``"accuracy"`` (the tool's number is off by its documented numerical error: the tool is
    wrong, graspopt and an independent hull agree), ``"bug"`` (the tool's code computes another
    set than the one it means, and the model of that defect reproduces its number: the tool is
    wrong, graspopt and an independent hull agree), ``"convention"`` (the table did not state, or
    mis-stated, a choice the tool made) or ``"generic"`` (what some other tool may do).
    """

    id: str
    kind: str
    description: str


class Convention:
    """A tool model: how a tool builds its wrench set and what it reports (see the module docstring).

    Subclasses set :attr:`name`, :attr:`description`, :attr:`causes` and implement
    :meth:`resolve`, :meth:`build`, :meth:`tool_number`, :meth:`explain` and :meth:`reproduces`.
    """

    name: str = "base"
    description: str = ""
    non_closure: float = 0.0
    causes: tuple[Cause, ...] = ()
    hypothesis_kinds: tuple[str, ...] = ()
    """The convention hypotheses worth trying for this tool (ids of
    :mod:`graspopt.research.validation._hypotheses`)."""

    def resolve(self, fields: Mapping[str, Any]) -> GraspSpec:
        raise NotImplementedError

    def build(self, spec: GraspSpec) -> ToolGrasp:
        raise NotImplementedError

    def tool_number(self, tool: ToolGrasp, result: QualityResult) -> ToolNumber:
        """What the tool reports (default: Q, or :attr:`non_closure` without force closure)."""
        if result.force_closure:
            return ToolNumber(result.value)
        return ToolNumber(self.non_closure, "non_closure")

    def explain(
        self, reported: float, tool: ToolGrasp, result: QualityResult, tol: Tolerance
    ) -> list[Fit]:
        """The tool behaviours that reproduce ``reported`` (empty: none does)."""
        return []

    def reproduces(self, reported: float, number: ToolNumber, tol: Tolerance) -> str | None:
        """Whether ``reported`` is the tool's number: ``""``, an accuracy cause id, or ``None``.

        ``""`` when ``reported`` equals the tool's number within ``tol``, an accuracy cause id
        when it is within the tool's known error of it only (a number the tool computes
        numerically, not a constant of a rule), ``None`` otherwise.
        """
        return "" if tol.close(reported, number.value) else None

    def __repr__(self) -> str:
        return f"Convention({self.name!r})"


__all__ = [
    "ATOL",
    "MATCH",
    "RTOL",
    "Cause",
    "Convention",
    "Fit",
    "GraspSpec",
    "Tolerance",
    "ToolGrasp",
    "ToolNumber",
]
