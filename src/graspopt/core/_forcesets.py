r"""Force sets: the bound on the vector :math:`g = (f_{n,1}, \dots, f_{n,n})` of normal forces.

Every force set is a polytope :math:`P = \{g \ge 0 : A g \le b\}` that contains :math:`g = 0`
(fingers may always push less). The wrench set it induces is

.. math:: W = \Bigl\{\sum_i g_i c_i \;:\; g \in P,\ c_i \in C_i\Bigr\},

with :math:`C_i` the slice of contact i's friction cone at unit normal force. Its support function
:math:`h(u) = \max_{w \in W} u^\top w` reduces to a problem in :math:`g` alone: with the *contact
scores* :math:`s_i(u) = \max_{c \in C_i} u^\top c`,

.. math:: h(u) = \max_{g \in P} \sum_i s_i(u)\, g_i .

This gives the closed forms
:math:`h_{L_1} = \max(0, \max_i s_i)` (total normal force :math:`\le 1`),
:math:`h_{L_\infty} = \sum_i \max(0, s_i)` (each normal force :math:`\le 1`),
:math:`h_b = \sum_i b_i \max(0, s_i)` (per-contact limits :math:`b_i`), and a small LP in
:math:`g` for a general polyhedral bound.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidGraspError, SolverError
from ._arrays import FloatArray, bounded_repr, numeric_array


class ForceSet(ABC):
    """A polytope of admissible normal-force vectors :math:`g`, containing 0."""

    name: str = "custom"

    @abstractmethod
    def polyhedron(self, n: int) -> tuple[FloatArray, FloatArray]:
        r"""``(A, b)`` with :math:`P = \{g \ge 0 : A g \le b\}` for ``n`` contacts."""

    @abstractmethod
    def maximizer(self, scores: FloatArray) -> FloatArray:
        r"""A maximiser :math:`g^*` of :math:`s^\top g` over :math:`P`, for each row of ``scores``.

        ``scores`` has shape (..., n); the result has the same shape.
        """

    def support(self, scores: FloatArray) -> FloatArray:
        r""":math:`\max_{g \in P} s^\top g` for each row of ``scores`` (shape (..., n))."""
        return np.sum(scores * self.maximizer(scores), axis=-1)

    def check(self, n: int) -> None:
        """Raise :class:`InvalidGraspError` if the set does not fit a grasp of ``n`` contacts."""
        self.polyhedron(n)

    def contact_limits(self, n: int) -> FloatArray | None:
        r"""Per-contact limits if the set is a box :math:`0 \le g_i \le b_i`, else ``None``."""
        return None

    def normalized(self) -> tuple[ForceSet, float]:
        """The set the methods solve and the factor its Q is multiplied by.

        These are the set itself and 1, but for a weighted set (:meth:`Weighted.normalized`).
        """
        return self, 1.0

    def reach(self, wrenches: FloatArray) -> FloatArray:
        """How far W reaches along each coordinate, from each contact's wrenches (..., n, m, p).

        That is each contact's wrenches times its force limit for a box set, the wrenches
        themselves otherwise. The methods take their scaling metric from it (a weighted set with
        limits of 1e200 is then as well scaled as one of 1).
        """
        limits = self.contact_limits(wrenches.shape[-3])
        return wrenches if limits is None else wrenches * limits[:, None, None]

    def l1_multiple(self, n: int) -> float | None:
        r"""The :math:`c` with :math:`W_{L_1} \subseteq W \subseteq c\,W_{L_1}` for ``n`` contacts.

        The inclusions hold for every grasp of ``n`` contacts, where both sets are scaled alike.
        The result is ``None`` when there is no such bound, or the set reaches further than
        :math:`W_{L_1}` along some contact.

        Then :math:`Q_1 \le Q \le c\,Q_1`, and a bracket on this set's scaled inradius decides
        force closure as :math:`L_1`'s does unless it lies within a factor :math:`c` of the
        tolerance (:meth:`graspopt.methods._pipeline.Evaluation.verdicts`).
        """
        return None

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class L1(ForceSet):
    r"""Total normal force at most 1: :math:`\sum_i g_i \le 1` (the paper's :math:`Q_1`)."""

    name: str = field(default="l1", init=False)

    def polyhedron(self, n: int) -> tuple[FloatArray, FloatArray]:
        return np.ones((1, n)), np.ones(1)

    def maximizer(self, scores: FloatArray) -> FloatArray:
        flat = scores.reshape(-1, scores.shape[-1])
        rows, best = np.arange(flat.shape[0]), flat.argmax(axis=1)
        g = np.zeros_like(flat)
        g[rows, best] = flat[rows, best] > 0  # all of it on the best contact, if that helps
        return g.reshape(scores.shape)

    def support(self, scores: FloatArray) -> FloatArray:
        return np.maximum(np.max(scores, axis=-1), 0.0)

    def l1_multiple(self, n: int) -> float | None:
        return 1.0


@dataclass(frozen=True)
class LInf(ForceSet):
    r"""Each normal force at most 1: :math:`0 \le g_i \le 1` (the paper's :math:`Q_\infty`)."""

    name: str = field(default="linf", init=False)

    def polyhedron(self, n: int) -> tuple[FloatArray, FloatArray]:
        return np.eye(n), np.ones(n)

    def maximizer(self, scores: FloatArray) -> FloatArray:
        return (scores > 0).astype(float)

    def support(self, scores: FloatArray) -> FloatArray:
        return np.sum(np.maximum(scores, 0.0), axis=-1)

    def contact_limits(self, n: int) -> FloatArray | None:
        return np.ones(n)

    def l1_multiple(self, n: int) -> float | None:
        return float(n)  # (each force at most 1: their sum at most n)


@dataclass(frozen=True)
class Weighted(ForceSet):
    r"""Per-contact limits :math:`0 \le g_i \le b_i` (e.g. fingers of different strength)."""

    limits: tuple[float, ...]
    name: str = field(default="weighted", init=False)

    def __init__(self, limits: ArrayLike) -> None:
        arr = numeric_array(limits, "limits").reshape(-1)
        if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise InvalidGraspError(f"weighted limits must be finite and >= 0, got {arr.tolist()}")
        object.__setattr__(self, "limits", tuple(float(v) for v in arr))

    def _limits(self, n: int) -> FloatArray:
        if len(self.limits) != n:
            raise InvalidGraspError(
                f"Weighted force set has {len(self.limits)} limits but the grasp has {n} contacts"
            )
        return np.asarray(self.limits)

    def polyhedron(self, n: int) -> tuple[FloatArray, FloatArray]:
        return np.eye(n), self._limits(n)

    def normalized(self) -> tuple[Weighted, float]:
        """The set with its limits divided by a power of two, and that power.

        The power of two is the one nearest the largest limit. W, and so Q, scales with the limits,
        and by a power of two without rounding: the methods solve the normalized set and multiply
        back, so that limits of 1e200 or 1e-200 are solved at the scale of 1 (their squares would
        overflow or underflow).
        """
        top = max(self.limits)
        if top == 0:
            return self, 1.0
        factor = math.ldexp(1.0, math.frexp(top)[1] - 1)
        return Weighted(np.asarray(self.limits) / factor), factor

    def maximizer(self, scores: FloatArray) -> FloatArray:
        return (scores > 0) * self._limits(scores.shape[-1])

    def support(self, scores: FloatArray) -> FloatArray:
        return np.maximum(scores, 0.0) @ self._limits(scores.shape[-1])

    def contact_limits(self, n: int) -> FloatArray | None:
        return self._limits(n)


@dataclass(frozen=True, eq=False)
class Polyhedral(ForceSet):
    r"""A general bound :math:`A g \le b,\ g \ge 0` (e.g. actuator limits coupling several fingers).

    ``b >= 0`` is required, so that :math:`g = 0` is admissible, and :math:`P` must be bounded.
    The support function is an LP in :math:`g` (n variables), solved with HiGHS.

    Examples
    --------
    Two fingers driven by one motor (their sum at most 1.5), each at most 1:

    >>> fs = Polyhedral([[1, 1], [1, 0], [0, 1]], [1.5, 1, 1])
    >>> float(fs.support(np.array([0.3, 0.2])))
    0.4
    """

    A: FloatArray
    b: FloatArray
    name: str = field(default="polyhedral", init=False)

    def __init__(self, A: ArrayLike, b: ArrayLike) -> None:
        a_arr = np.atleast_2d(numeric_array(A, "A"))
        b_arr = numeric_array(b, "b").reshape(-1)
        if a_arr.ndim != 2 or a_arr.size == 0 or b_arr.shape != (a_arr.shape[0],):
            raise InvalidGraspError(f"A has shape {a_arr.shape} but b has shape {b_arr.shape}")
        if not (np.all(np.isfinite(a_arr)) and np.all(np.isfinite(b_arr))):
            raise InvalidGraspError("A and b of a polyhedral force set must be finite")
        if np.any(b_arr < 0):
            raise InvalidGraspError("b must be >= 0 so that zero normal force is admissible")
        import scipy.optimize  # (on first use: a polyhedral set is rare, scipy.optimize heavy)

        res = scipy.optimize.linprog(
            -np.ones(a_arr.shape[1]), A_ub=a_arr, b_ub=b_arr, method="highs"
        )
        if res.status == 3:
            raise InvalidGraspError("the polyhedral force set A g <= b, g >= 0 is unbounded")
        if res.status != 0:
            raise InvalidGraspError(
                f"could not check that A g <= b, g >= 0 is bounded: HiGHS says {res.message}"
            )
        object.__setattr__(self, "A", a_arr)
        object.__setattr__(self, "b", b_arr)

    def polyhedron(self, n: int) -> tuple[FloatArray, FloatArray]:
        if self.A.shape[1] != n:
            raise InvalidGraspError(
                f"polyhedral force set has {self.A.shape[1]} columns but the grasp has {n} contacts"
            )
        return self.A, self.b

    def maximizer(self, scores: FloatArray) -> FloatArray:
        import scipy.optimize

        rows = np.atleast_2d(scores).reshape(-1, scores.shape[-1])
        out = np.empty_like(rows)
        for k, s in enumerate(rows):
            res = scipy.optimize.linprog(-s, A_ub=self.A, b_ub=self.b, method="highs")
            if res.status != 0:
                raise SolverError(f"support LP of the polyhedral force set failed: {res.message}")
            out[k] = res.x
        return out.reshape(scores.shape)


def as_force_set(norm: str | ForceSet) -> ForceSet:
    """``"l1"``, ``"linf"`` (also ``"inf"``) or a :class:`ForceSet` instance."""
    if isinstance(norm, ForceSet):
        return norm
    aliases: dict[str, type[L1] | type[LInf]] = {"l1": L1, "linf": LInf, "inf": LInf, "l_inf": LInf}
    if isinstance(norm, str) and norm.lower() in aliases:
        return aliases[norm.lower()]()
    raise InvalidGraspError(
        f"norm={bounded_repr(norm)} is not valid; use 'l1', 'linf' or a graspopt.core.ForceSet "
        "(L1(), LInf(), Weighted(limits), Polyhedral(A, b))"
    )
