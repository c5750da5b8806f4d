r"""Certificates that the facets found are the only nearest ones: one exact run of a pushed set.

A quality Q is differentiable only where the minimiser of :math:`h_W(u)` on the unit sphere is
unique. The run that found Q knows one nearest facet (normal :math:`a`); another one as near,
anywhere on W, would make Q a minimum of two smooth pieces. It is ruled out (or found) by one more
certified exact run, on W with the known facets pushed outwards by :math:`\varepsilon`:

* :math:`L_1`: :math:`W_+ = \operatorname{conv}(W \cup \{(Q + \varepsilon) a_k\})`, whose support
  is :math:`h_+(u) = \max(h(u), (Q+\varepsilon)\max_k u^\top a_k)`. A certified
  :math:`Q_+ \ge L_+ > Q` gives :math:`h(u) \ge L_+` wherever
  :math:`\max_k u^\top a_k < L_+/(Q + \varepsilon)`: any other minimiser lies in a cap of angle
  :math:`\varphi_c = \arccos(L_+/(Q+\varepsilon))` around some :math:`a_k`;
* :math:`L_\infty`: :math:`W_+ = W \oplus \operatorname{conv}\{0, \varepsilon a_k\}` (one more
  "contact"), :math:`h_+(u) = h(u) + \varepsilon \max(0, \max_k u^\top a_k)`: outside the caps
  :math:`u^\top a_k < c`, :math:`h(u) \ge L_+ - \varepsilon c`.

Inside a cap, the facet itself rules out another minimiser: its foot point :math:`Q a` has a ball
of radius :math:`\rho` around it in the facet (:meth:`~._faces.FootSystem.inner_radius`), so for u
at angle :math:`\varphi` from a,

.. math:: h(u) \ge Q\cos\varphi + \rho\sin\varphi
          = Q + \sin\varphi\,\bigl(\rho - Q\tan\tfrac{\varphi}{2}\bigr) > Q
          \quad\text{while}\quad \tan\tfrac{\varphi}{2} < \rho/Q .

Both W₊ are sets the compiled loop runs (one contact more, its generators the pushed points), so
the certificate costs one more batch of the compiled loop. When the pushed run's nearest
direction :math:`u_+` has :math:`h(u_+) \le Q` (to the tie tolerance), it is another nearest facet:
it joins the pushed ones and the run is repeated (at most :data:`MAX_ROUNDS` times, at most m
facets). When it is a near miss (a facet slightly farther), :math:`\varepsilon` shrinks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, cast

import numpy as np

from ...core._arrays import FloatArray
from ...core._forcesets import L1, LInf
from ...core._support_function import SupportOracle
from ...core._tolerances import FORCE_CLOSURE_RTOL
from ..exact._compiled import KernelSettings, Outcomes, batch_metric, thread_workspace
from ..exact._settings import LoopSettings
from ..exact._step import compiled_module

if TYPE_CHECKING:
    from ...core._grasp import Grasp

MAX_ROUNDS = 8
"""Pushed runs per grasp at most (each finds one more tied facet or shrinks the push)."""

MAX_TIES = 16
"""At most this many nearest facets are pushed for :math:`L_1` (m for :math:`L_\\infty`)."""

L1_PUSH = 0.25
r"""The :math:`L_1` push :math:`\varepsilon = ` this :math:`\cdot\,\rho\min(1, \rho/Q)`: small
against the facet's inner radius, so the cones over its ridges stay near :math:`Q+\varepsilon`."""

LINF_PUSH = 0.1
r"""The :math:`L_\infty` push :math:`\varepsilon = ` this :math:`\cdot\, Q`."""

LINF_CAP = 0.5
r"""The :math:`L_\infty` caps have :math:`\tan(\varphi_c/2) =` this :math:`\cdot\,\rho/Q`."""

CHECK_TOL_SHARE = 0.1
"""The pushed run's relative tolerance is this share of the slack its certificate needs."""


@dataclass
class Touch:
    """One force-closure grasp's nearest facets found so far, and its pushed-run state."""

    wrenches: FloatArray  # (n, m, p)
    units: FloatArray  # (n, m, k): the generators' local forces (:func:`._forces.generator_units`)
    value: float
    linf: bool
    tie_tol: float
    directions: list[FloatArray]
    radii: list[float]
    epsilon: float = 0.0
    verdict: str = "pending"  # "unique", "tied" (pushed again), "uncertified"
    margin: float = 0.0
    found: list[FloatArray] = field(default_factory=list)  # (new tied directions this round)
    oracle: SupportOracle | None = None
    """A curved set's support function (its pushed runs go to the Python loop)."""
    grasp: Grasp | None = None
    """A curved set's grasp (the Python loop's force-closure check reads it)."""

    def __post_init__(self) -> None:
        if not self.epsilon:
            rho, q = min(self.radii), self.value
            self.epsilon = LINF_PUSH * q if self.linf else L1_PUSH * rho * min(1.0, rho / q)

    def support(self, u: FloatArray) -> float:
        """:math:`h_W(u)` of the original set."""
        if self.oracle is not None:
            return float(self.oracle.support(u[None, :])[0])
        scores = self.wrenches @ u
        if self.linf:
            return float(np.maximum(scores.max(axis=1), 0.0).sum())
        return max(float(scores.max()), 0.0)

    def pushed_generators(self) -> FloatArray:
        r"""The extra contacts' generators (c, m, p): the pushed points, repeated to fill m rows.

        :math:`L_\infty` takes one extra contact (at most m facets); :math:`L_1` as many as
        the facets need (each adds points to the same convex hull).
        """
        m = self.wrenches.shape[1]
        scale = self.epsilon if self.linf else self.value + self.epsilon
        rows = [scale * a for a in self.directions]
        contacts = 1 if self.linf else -(-len(rows) // m)
        return np.array([rows[j % len(rows)] for j in range(contacts * m)]).reshape(contacts, m, -1)

    def full(self) -> bool:
        r"""Whether no more facets can be pushed (:data:`MAX_TIES`, or m for :math:`L_\infty`)."""
        return len(self.directions) >= (self.wrenches.shape[1] if self.linf else MAX_TIES)

    def cap_cosine(self) -> float:
        """The cosine c of the caps the local argument covers (the smallest over the facets)."""
        share = LINF_CAP if self.linf else 1.0
        return min(math.cos(2.0 * math.atan(share * rho / self.value)) for rho in self.radii)

    def check_tol(self) -> float:
        """The pushed run's relative tolerance: a share of the slack the certificate needs."""
        c = self.cap_cosine()
        if self.linf:
            slack = self.epsilon * (1.0 - c) / (self.value + self.epsilon)
        else:
            slack = (1.0 - c) * 0.5
        return float(min(max(CHECK_TOL_SHARE * slack, 1e-12), 1e-3))

    def decide(self, lower: float, upper_direction: FloatArray, status: str) -> None:
        """Read the pushed run: unique, a tied facet found, a shrunk push, or uncertified."""
        q, eps = self.value, self.epsilon
        c = self.cap_cosine()
        if status == "optimal":
            if self.linf:
                far = lower - q - eps * c
            else:
                far = lower - q if lower / (q + eps) > c else -math.inf
            if far > self.tie_tol:
                self.verdict, self.margin = "unique", float(far)
                return
        if status not in ("optimal", "max_iterations", "time_limit") or self.oracle is not None:
            # (a curved set's ties are not pushed: its faces are not facets)
            if status == "optimal" and self.oracle is not None:
                u = np.asarray(upper_direction, dtype=float)
                if self.support(u) <= q + self.tie_tol:
                    self.found = [u / np.linalg.norm(u)]
            self.verdict = "uncertified"
            self.verdict = "uncertified"
            return
        u = np.asarray(upper_direction, dtype=float)
        h = self.support(u)
        if h <= q + self.tie_tol and all(float(u @ a) < c for a in self.directions):
            if self.full():
                self.verdict = "uncertified"
                return
            self.found = [u / np.linalg.norm(u)]
            self.verdict = "tied"
            return
        self.epsilon = eps / 8.0 if h > q + self.tie_tol else eps
        self.verdict = "pending"


def pushed_runs(touches: list[Touch]) -> None:
    """One pushed exact run for each touch, batched by shape; each touch decides in place."""
    for t in touches:
        if t.oracle is not None:
            t.decide(*_curved_run(t))
    touches = [t for t in touches if t.oracle is None]
    pushed = [np.concatenate([t.wrenches, t.pushed_generators()], axis=0) for t in touches]
    groups: dict[tuple[tuple[int, ...], bool], list[int]] = {}
    for k, t in enumerate(touches):
        groups.setdefault((pushed[k].shape, t.linf), []).append(k)
    for (_, linf), members in groups.items():
        stacked = np.array([pushed[k] for k in members])
        tol = min(touches[k].check_tol() for k in members)
        lower, directions, statuses = _solve(stacked, linf, tol)
        for k, low, u, status in zip(members, lower, directions, statuses, strict=True):
            touches[k].decide(float(low), u, status)


def _solve(
    wrenches: FloatArray, linf: bool, tol: float
) -> tuple[FloatArray, FloatArray, list[str]]:
    """Certified lower bounds, nearest directions and statuses of each set of a stack (G, n, m, p).

    The compiled loop where it was built, else the Python loop on the same generators.
    """
    G, n, m, p = wrenches.shape
    settings = LoopSettings.of(tol, 20_000, 10.0)
    if compiled_module is not None and n * m > p:
        from ..exact._compiled import STATUS_NAMES

        out = Outcomes.empty(G, p)
        compiled_module.solve(
            np.ascontiguousarray(wrenches.reshape(-1, p)),
            n,
            m,
            compiled_module.SET_LINF if linf else compiled_module.SET_L1,
            None,
            batch_metric(wrenches),
            np.full(G, FORCE_CLOSURE_RTOL),
            KernelSettings.of(settings),
            out,
            thread_workspace(),
        )
        names = [STATUS_NAMES[code] for code in out.status.tolist()]
        if all(name not in ("fallback", "no_memory") for name in names):
            return out.lower.copy(), out.direction.copy(), names
    return _python_loop(wrenches, linf, settings)


def _python_loop(
    wrenches: FloatArray, linf: bool, settings: LoopSettings
) -> tuple[FloatArray, FloatArray, list[str]]:
    """:func:`_solve` by the Python loop of the exact method (an oracle over the generators)."""
    import time

    from ..exact._loop import _Run

    G, n, _, p = wrenches.shape
    lower, directions, names = np.zeros(G), np.zeros((G, p)), []
    force_set = LInf() if linf else L1()
    for g in range(G):
        oracle = SupportOracle(
            np.zeros((n, p, 1)), np.zeros(n), np.zeros(n), force_set, wrenches[g]
        )
        stand_in = cast("Grasp", _PolyhedralStandIn())  # (the loop reads only is_polyhedral)
        run = _Run(stand_in, force_set, oracle, None, settings.tol, time.perf_counter())
        r = run.solve(settings.max_iterations, settings.time_limit, None)
        lower[g] = r.lower
        directions[g] = r.worst_direction if r.worst_direction is not None else 0.0
        names.append(r.status)
    return lower, directions, names


CURVED_CHECK_TOL = 1e-7
"""The relative tolerance of a curved set's pushed run (the Python loop converges to it)."""


def _curved_run(touch: Touch) -> tuple[float, FloatArray, str]:
    """The pushed run of a curved set, by the Python loop on a :class:`PushedOracle`."""
    import time

    from ..exact._loop import _Run

    assert touch.oracle is not None
    oracle = PushedOracle.around(touch)
    assert touch.grasp is not None
    run = _Run(
        touch.grasp, touch.oracle.force_set, oracle, None, CURVED_CHECK_TOL, time.perf_counter()
    )
    r = run.solve(20_000, 10.0, None)
    u = r.worst_direction if r.worst_direction is not None else touch.directions[0]
    return float(r.lower), np.asarray(u, dtype=float), r.status


@dataclass(frozen=True, eq=False)
class PushedOracle(SupportOracle):
    r"""A curved set's support function with its known nearest directions pushed out.

    :math:`L_1`: :math:`\max(h(u), (Q + \varepsilon) u^\top a_k)` and its point;
    :math:`L_\infty`: :math:`h(u) + \varepsilon\max(0, \max_k u^\top a_k)`.
    """

    pushed: FloatArray | None = None  # (K, p): the pushed points
    linf: bool = False

    @classmethod
    def around(cls, touch: Touch) -> PushedOracle:
        base = touch.oracle
        assert base is not None
        reach = touch.epsilon if touch.linf else touch.value + touch.epsilon
        return cls(
            base.basis,
            base.mu,
            base.torsion,
            base.force_set,
            None,
            base.sample_wrenches,
            np.array([reach * a for a in touch.directions]),
            touch.linf,
        )

    def support_points(self, directions: FloatArray) -> FloatArray:  # type: ignore[override]
        U = np.atleast_2d(np.asarray(directions, dtype=float))
        points = super().support_points(U)
        assert self.pushed is not None
        along = U @ self.pushed.T  # (K, P)
        best = along.argmax(axis=1)
        extra = self.pushed[best]
        top = along[np.arange(U.shape[0]), best]
        if self.linf:
            return points + np.where(top[:, None] > 0, extra, 0.0)
        base = np.einsum("kp,kp->k", U, points)
        return np.where((top > base)[:, None], extra, points)

    def support_point(self, direction: FloatArray) -> FloatArray:
        return self.support_points(direction[None, :])[0]

    def one_contact_subset(self) -> SupportOracle | None:
        return None


class _PolyhedralStandIn:
    """What the Python loop reads of a grasp for a polyhedral oracle: that it is polyhedral."""

    is_polyhedral = True


__all__ = ["MAX_ROUNDS", "Touch", "pushed_runs"]
