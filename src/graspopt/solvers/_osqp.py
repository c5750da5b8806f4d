r"""OSQP through its own API, made to solve LPs and QPs well: proximal steps and a KKT certificate.

OSQP is an ADMM method for convex QPs. Given an LP as a QP with :math:`P = 0` it converges slowly
and its solution polishing, which needs the right active set, often fails: on the LQ programs of
the ``spatial-4x8`` suite only 41 % of the direction LPs came back within 1e-6 of the exact value
(17 % polished), most after the 20,000 iterations allowed (``benchmarks/bench_osqp.py``). graspopt
therefore never hands OSQP a bare LP. Each solve is a short *proximal-point* iteration,

.. math::

    x_{k+1} = \arg\min_x\ \tfrac12 x^\top P x + c^\top x + \tfrac{\varepsilon_k}{2}\|x - x_k\|^2
    \quad\text{s.t.}\quad l \le A x \le u, \qquad x_0 = 0 \text{ (or the previous solution)},

a strongly convex QP at every step, which ADMM solves in a few hundred iterations and polishes
reliably. For an LP the first step is the *exact regularisation* of Mangasarian and Meyer: for
:math:`\varepsilon` below a threshold that depends on the program its solution is the least-norm
optimum of the LP itself, and the proximal-point method ends in finitely many steps whatever
:math:`\varepsilon` is (Rockafellar 1976; Ferris 1991). After every step
:func:`~graspopt.solvers._kkt.certify` checks the KKT conditions of the *original* program with
exact multipliers on the active set, at three points in turn: the step itself; the step continued
along its own direction to the edge of the feasible set (the simplex method's ratio test,
:meth:`OSQPSession._extrapolated`, which ends the crawl of proximal steps along a face the objective
is almost parallel to); and, if neither passes, the end of a few primal active-set steps from it
(:meth:`OSQPSession._active_set_solution`: with P bending the objective, proximal steps approach the
optimum only linearly, long after they have found its active set). The iteration stops at the
first point that holds to :data:`OPTIMAL_KKT` (status ``"optimal"``); else :math:`\varepsilon`
shrinks by :data:`PROX_SHRINK` and the next step starts. A program that still misses the
certificate after :data:`MAX_PROX_STEPS` steps is ``"inaccurate"`` if its residuals are below
:data:`INACCURATE_KKT` and ``"failed"`` otherwise: the status is the certificate's, not ADMM's.

A re-solved program (a new direction, wrench or objective) starts warm twice: the proximal
iteration is centred at the previous certified solution instead of 0, and ADMM starts from its
previous primal and dual iterate (OSQP's ``warm_starting``); on a sweep of nearby directions this
halves the ADMM iterations. The dual values returned are the certificate's multipliers, exact in
sign and support. Second-order cones are not supported (a clear :class:`~graspopt.SolverError`).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp

from ..core._arrays import BoolArray, FloatArray
from ._base import (
    FAILED,
    INACCURATE,
    INFEASIBLE,
    OPTIMAL,
    Backend,
    ConicProgram,
    Session,
    Solution,
)
from ._kkt import ACTIVE_RTOL, KKTCertificate, certify

SETTINGS: dict[str, Any] = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "polishing": True,
    "polish_refine_iter": 10,
    "max_iter": 4000,
    "warm_starting": True,
    "verbose": False,
}
"""ADMM settings of one proximal step. Measured on the LQ programs of ``spatial-4x8``
(``benchmarks/bench_osqp.py``): a tighter ADMM tolerance costs iterations and buys nothing once the
step is polished and certified; OSQP's defaults for ``rho`` (adaptive), ``sigma``, ``alpha`` and
``scaling`` were as good as any setting tried."""

PROX_WEIGHT = 0.1
"""The first step's :math:`\\varepsilon`, relative to the size of the objective
(:math:`\\max(\\|c\\|_\\infty, \\max_{ij} |P_{ij}|)`)."""

PROX_SHRINK = 0.3
""":math:`\\varepsilon_{k+1} = \\max(\\text{PROX\\_SHRINK}\\ \\varepsilon_k,\\ \\text{PROX\\_FLOOR}\\
\\varepsilon_0 / \\text{PROX\\_WEIGHT})`: longer steps when the first did not reach the optimum
(an objective almost parallel to a face makes short steps crawl along it)."""

PROX_FLOOR = 1e-3
"""The smallest :math:`\\varepsilon` (relative to the objective's size)."""

MAX_PROX_STEPS = 12
"""Proximal steps before the solve gives up (a certified solve takes one to four)."""

MAX_ITERATIONS = 20_000
"""ADMM iterations over all steps of one solve before it gives up."""

ACTIVE_SET_SOLVE = True
"""Finish an uncertified step with primal active-set steps (:meth:`OSQPSession._active_set_solution`)."""

ACTIVE_SET_LP_STEPS = 3
"""An LP gets the active-set finish only from this proximal step on (a QP from the first): an LP's
first steps are usually certified as they are or by the ratio test, and a finish that fails there
costs more than it saves."""

MAX_ACTIVE_SET_STEPS = 10
"""Rows an active-set finish may add to its working set before it gives up (to the next step)."""

EXTRAPOLATION_RTOL = 1e-9
"""A row moves along a step when :math:`|A_r\\delta|` exceeds this fraction of
:math:`\\|A_r\\|_\\infty \\|\\delta\\|_\\infty` (smaller changes are rounding of rows the step keeps
fixed)."""

OPTIMAL_KKT = 1e-9
"""KKT residual (:class:`~graspopt.solvers._kkt.KKTCertificate`) of an ``"optimal"`` answer."""

INACCURATE_KKT = 1e-6
"""KKT residual of an ``"inaccurate"`` one (with a looser activity test, 1e-6)."""


class OSQPSession(Session):
    """One program in OSQP, solved by certified proximal steps (see the module docstring)."""

    warm_centre: bool = True
    """Start each solve's proximal iteration at the previous certified solution (else at 0)."""

    def __init__(self, program: ConicProgram) -> None:
        self.program = program
        self.centre: FloatArray | None = None
        self.zero = program.rows("zero")
        self.b = program.b.copy()
        self.A = program.A
        self.c = program.c.copy()
        n = program.n_variables
        self.P = program.P if program.P is not None else sp.csc_matrix((n, n))
        self.P = sp.csc_matrix(self.P)
        self.dense_P = self.P.toarray()
        self.curved = bool(self.P.nnz and np.any(self.P.data != 0))  # a QP, not an LP
        self._set_dense(self.A)
        regularised = sp.triu(
            self.P + sp.eye(n), format="csc"
        )  # pattern: P's upper part + diagonal
        regularised.sort_indices()
        self.diagonal = self._diagonal_positions(regularised)
        rows = regularised.indices
        cols = np.repeat(np.arange(n), np.diff(regularised.indptr))  # CSC order, as in .data
        self.P_data = np.asarray(self.P.toarray()[rows, cols], dtype=float)  # P's values there
        self.lower, self.upper = self._bounds(self.b)
        self.model = osqp.OSQP()
        self.model.setup(
            P=regularised, q=self.c, A=program.A, l=self.lower, u=self.upper, **SETTINGS
        )

    def _set_dense(self, A: sp.csc_matrix) -> None:
        self.dense_A = A.toarray()
        self.row_norms = np.max(np.abs(self.dense_A), axis=1, initial=0.0)

    @staticmethod
    def _diagonal_positions(upper: sp.csc_matrix) -> FloatArray:
        """Indices into ``upper.data`` of the diagonal entries (the last of each column)."""
        return np.asarray(upper.indptr[1:] - 1, dtype=np.int64)

    def _bounds(self, b: FloatArray) -> tuple[FloatArray, FloatArray]:
        lower = np.full_like(b, -np.inf)
        lower[self.zero] = b[self.zero]
        return lower, b

    def _update(
        self, b: FloatArray | None, c: FloatArray | None, a_values: FloatArray | None
    ) -> None:
        if a_values is not None:
            self.model.update(Ax=a_values, Ax_idx=self.program.A_updatable)
            self._set_dense(self.A)
        if b is not None:
            self.lower, self.upper = self._bounds(self.b)
            self.model.update(l=self.lower, u=self.upper)
        if c is not None:
            self.c = c

    def _weight(self) -> float:
        size = max(
            float(np.max(np.abs(self.c), initial=0.0)),
            float(np.max(np.abs(self.P.data), initial=0.0)),
        )
        return PROX_WEIGHT * (size if size > 0 else 1.0)

    def _set_weight(self, eps: float) -> None:
        data = self.P_data.copy()
        data[self.diagonal] += eps
        self.model.update(Px=data)

    def _extrapolated(self, x_prev: FloatArray, x: FloatArray) -> FloatArray:
        r"""The best point on the ray from ``x_prev`` through ``x`` that stays feasible.

        Proximal steps along a face of an LP advance by a fixed length each (the projected
        objective over :math:`\varepsilon`): an objective almost parallel to the face makes them
        crawl. Where the step :math:`\delta = x - x_\text{prev}` descends, the objective along
        :math:`x + \tau\delta` is minimised over the feasible :math:`\tau \ge 0` (the ratio test of
        the simplex method, and the minimiser of the quadratic if P bends it first): the point at
        the end of the face, which the next step or the certificate then checks. ``x`` itself when
        no such move helps.
        """
        delta = x - x_prev
        gradient = self.c + self.P @ x
        slope = float(gradient @ delta)
        if not slope < 0:
            return x
        Ad = self.dense_A @ delta
        Ax = self.dense_A @ x
        moving = np.abs(Ad) > EXTRAPOLATION_RTOL * self.row_norms * float(np.max(np.abs(delta)))
        slack = np.where(Ad > 0, self.upper - Ax, Ax - self.lower)
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.maximum(slack, 0.0) / np.abs(Ad)
        room = room[moving & np.isfinite(room)]
        tau = float(np.min(room, initial=np.inf))
        curvature = float(delta @ (self.P @ delta))
        if curvature > 0:
            tau = min(tau, -slope / curvature)
        if not (np.isfinite(tau) and tau > 0):
            return x
        return x + max(tau, 0.0) * delta

    def _candidates(
        self, step: FloatArray, further: FloatArray, finish: bool
    ) -> Iterator[FloatArray]:
        """The points to certify after a step: the step, its extrapolation, the active-set finish."""
        yield step
        if further is not step:
            yield further
        if finish:
            exact = self._active_set_solution(step)
            if exact is not None:
                yield exact

    def _active_set_solution(self, x: FloatArray) -> FloatArray | None:
        r"""The optimum by a few primal active-set steps from ``x`` (``None`` if they stall).

        On a working set of rows W (first: the rows ``x`` makes active),
        :math:`\min \tfrac12 z^\top P z + c^\top z` s.t. :math:`A_W z = b_W` is one linear (KKT)
        system (:meth:`_equality_solution`). If its solution z is infeasible, the step from x
        towards z stops at the first row it would cross (the ratio test), which joins W, and the
        system is solved again. A proximal step finds the active set long before its iterates
        settle (when P bends the objective they approach the optimum only linearly in the steps);
        these steps land on the optimum itself, for the certificate to check.
        """
        Ax = self.dense_A @ x
        tol = ACTIVE_RTOL * max(1.0, float(np.max(np.abs(Ax), initial=0.0)))
        working = (np.isfinite(self.upper) & (self.upper - Ax <= tol)) | (
            np.isfinite(self.lower) & (Ax - self.lower <= tol)
        )
        for _ in range(MAX_ACTIVE_SET_STEPS):
            z = self._equality_solution(working, self.dense_A @ x)
            if z is None:
                return None
            delta = z - x
            Ax, Ad = self.dense_A @ x, self.dense_A @ delta
            size = float(np.max(np.abs(delta), initial=0.0))
            moving = ~working & (np.abs(Ad) > EXTRAPOLATION_RTOL * self.row_norms * size)
            slack = np.where(Ad > 0, self.upper - Ax, Ax - self.lower)
            with np.errstate(divide="ignore", invalid="ignore"):
                room = np.where(moving, np.maximum(slack, 0.0) / np.abs(Ad), np.inf)
            blocking = int(np.argmin(room))
            if not room[blocking] < 1.0:
                return z  # the whole step is feasible
            x = x + room[blocking] * delta
            working[blocking] = True
        return None

    def _equality_solution(self, working: BoolArray, Ax: FloatArray) -> FloatArray | None:
        """The stationary point of the objective with the rows ``working`` held at a bound.

        Each row is held at the bound it is nearer to; the point is found in the least-squares
        sense (P may be singular, the rows dependent).
        """
        rows = self.dense_A[working]
        m = rows.shape[0]
        near_upper = np.abs(self.upper - Ax) <= np.abs(Ax - self.lower)
        bounds = np.where(near_upper, self.upper, self.lower)[working]
        kkt = np.block([[self.dense_P, rows.T], [rows, np.zeros((m, m))]])
        z = np.linalg.lstsq(kkt, np.concatenate([-self.c, bounds]), rcond=None)[0][
            : self.dense_P.shape[0]
        ]
        return z if np.all(np.isfinite(z)) else None

    def _certify(self, x: FloatArray, active_rtol: float | None = None) -> KKTCertificate:
        options = {} if active_rtol is None else {"active_rtol": active_rtol}
        return certify(self.dense_A, self.lower, self.upper, self.c, x, self.P, **options)

    def _run(self, start: float) -> Solution:
        eps = self._weight()
        floor = eps * PROX_FLOOR / PROX_WEIGHT
        x = np.zeros(self.program.n_variables)
        if self.warm_centre and self.centre is not None:
            x = self.centre.copy()
        iterations, steps = 0, 0
        best: tuple[float, FloatArray] | None = None  # the point nearest to a certificate so far
        while steps < MAX_PROX_STEPS and iterations < MAX_ITERATIONS:
            self._set_weight(eps)
            self.model.update(q=self.c - eps * x)
            res = self.model.solve(raise_error=False)  # a failed step is a status, see below
            iterations += int(res.info.iter)
            steps += 1
            raw = str(res.info.status)
            if "primal infeasible" in raw and "inaccurate" not in raw:
                return self._finish(None, INFEASIBLE, iterations, start)
            step = np.asarray(res.x, dtype=float)
            if not np.all(np.isfinite(step)):
                break
            x_prev, x = x, step
            further = self._extrapolated(x_prev, step)
            finish = ACTIVE_SET_SOLVE and (self.curved or steps >= ACTIVE_SET_LP_STEPS)
            for point in self._candidates(step, further, finish):  # (lazily: cheap ones first)
                cert = self._certify(point)
                if cert.residual <= OPTIMAL_KKT:
                    self.centre = point
                    return self._finish(point, OPTIMAL, iterations, start, cert)
                if best is None or cert.residual < best[0]:
                    best = (cert.residual, point)
            x = further  # the next step's centre
            eps = max(eps * PROX_SHRINK, floor)
        if best is None:
            return self._finish(None, FAILED, iterations, start)
        loose = self._certify(best[1], INACCURATE_KKT)
        status = INACCURATE if loose.residual <= INACCURATE_KKT else FAILED
        return self._finish(best[1], status, iterations, start, loose)

    def _finish(
        self,
        x: FloatArray | None,
        status: str,
        iterations: int,
        start: float,
        cert: KKTCertificate | None = None,
    ) -> Solution:
        n, m = self.program.n_variables, self.program.A.shape[0]
        if x is None:
            x = np.full(n, np.nan)
        duals = -cert.y if cert is not None else np.full(m, np.nan)
        objective = float(0.5 * x @ (self.P @ x) + self.c @ x)
        return self._solution(x, duals, status, objective, iterations, start, "osqp")


class OSQPBackend(Backend):
    name = "osqp"
    handles_soc = False

    @property
    def tolerances(self) -> dict[str, float]:
        """OSQP's tolerances of one proximal step, and the KKT residual that ends the steps."""
        return {"eps_abs": SETTINGS["eps_abs"], "eps_rel": SETTINGS["eps_rel"], "kkt": OPTIMAL_KKT}

    def _open(self, program: ConicProgram) -> Session:
        return OSQPSession(program)


__all__ = ["SETTINGS", "OSQPBackend", "OSQPSession"]
