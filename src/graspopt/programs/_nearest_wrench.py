r"""The margin by which a grasp misses force closure.

It comes from the wrench nearest to the origin in the hull of the contact wrenches *without* the
origin.

The wrench set always contains the origin (:math:`g = 0` is admissible), so its distance to the
origin says nothing. The set that does is the one where every admissible normal-force vector is
used in full,

.. math::

    S = \Bigl\{\sum_i g_i\, c_i \;:\; c_i \in C_i,\ g \in G\Bigr\},

with :math:`C_i` contact i's wrenches at unit normal force (for a pyramid
:math:`\operatorname{conv}\{w_{i1}, \dots, w_{im}\}`) and

* :math:`L_1`: :math:`G = \{g \ge 0 : \sum_i g_i = 1\}`, so :math:`S = \operatorname{conv}\{w_{ij}\}`,
  the convex hull of the primitive wrenches; a grasp is force closure exactly when the origin is
  inside S;
* :math:`L_\infty` and per-contact limits :math:`b` (:class:`~graspopt.Weighted`):
  :math:`G = \{b\}`, so :math:`S = b_1 C_1 \oplus \dots \oplus b_n C_n`, the Minkowski sum of the
  contacts' (scaled) sets.

The distance :math:`D = \min_{w \in S} \|w\|` is a convex QP in the wrench w and the force variables
x of :mod:`._variables` (generator weights for pyramids, local forces for exact cones):

.. math::

    D^2 = \min_{w, x}\ \|w\|^2 \quad\text{s.t.}\quad w = M x,\quad x \in \mathcal K,\quad
    N x \in G ,

on OSQP (the default for pyramids, :mod:`graspopt.solvers._osqp`) or Clarabel (which also takes the
second-order cones of exact cones). The nearest wrench :math:`w^*` certifies both sides: it lies in
S, so :math:`D \le \|w^*\|`; and :math:`u = w^*/\|w^*\|` is a hyperplane that S lies beyond, since for
every unit u, :math:`D \ge \min_{w \in S} u^\top w = -h_S(-u)`, with the support function of S in
closed form from the contact scores :math:`s_i` of :class:`~graspopt.core._support_function.SupportOracle`:
:math:`h_S(v) = \max_i s_i(v)` for :math:`L_1` and :math:`\sum_i b_i s_i(v)` for limits b. When
that lower bound is positive, u separates the origin from S: no admissible forces balance.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from ..core._arrays import FloatArray, check_option
from ..core._forcesets import L1, ForceSet, as_force_set
from ..core._grasp import Grasp
from ..core._support_function import SupportOracle
from ..errors import InvalidGraspError, SolverError
from ..solvers import Backend, Cone, ConicProgram, get_backend
from ..solvers._base import INACCURATE, OPTIMAL
from ._friction import friction_rows, merged
from ._variables import ForceVariables


@dataclass(frozen=True, eq=False)
class ClosureDistance:
    r"""The wrench of the 0-less set S nearest to the origin, and what certifies its distance.

    Attributes
    ----------
    distance : float
        :math:`\|w^*\|`, the distance reached (an upper bound on D, to the solver's feasibility).
    lower : float
        :math:`\max(0, \min_{w \in S} u^\top w)` at :math:`u = w^*/\|w^*\|`, in closed form: a
        certified lower bound on D (equal to ``distance`` to rounding when the solve is optimal).
    nearest_wrench : ndarray, (p,)
        :math:`w^*`.
    weights : ndarray or None, (n, m)
        The generator weights of :math:`w^*` (pyramids; ``None`` for exact cones).
    forces : ndarray, (n, d)
        The contact forces of :math:`w^*` in the world frame.
    normal_forces : ndarray, (n,)
        Their normal components (they sum to 1 for :math:`L_1`; equal the limits otherwise).
    separating_normal : ndarray or None, (p,)
        u when ``lower > 0``: every wrench of S, hence every achievable wrench, has
        :math:`u^\top w \ge` ``lower`` (resp. :math:`\ge 0`); ``None`` when the origin is in S to
        the solver's accuracy.
    """

    distance: float
    lower: float
    nearest_wrench: FloatArray
    weights: FloatArray | None
    forces: FloatArray
    normal_forces: FloatArray
    separating_normal: FloatArray | None
    norm: str
    status: str
    solver: str
    iterations: int
    seconds: float
    primal_residual: float

    @property
    def gap(self) -> float:
        """``distance - lower``: how far the certificate is from closing."""
        return self.distance - self.lower

    def __repr__(self) -> str:
        return (
            f"ClosureDistance(distance={self.distance:.6g}, lower={self.lower:.6g}, "
            f"norm={self.norm!r}, solver={self.solver!r}, status={self.status!r})"
        )


def normal_force_rows(force_set: ForceSet, n: int) -> tuple[FloatArray, FloatArray]:
    r"""``(E, e)`` with :math:`G = \{g : E g = e\}` (see the module docstring), or an error."""
    if isinstance(force_set, L1):
        return np.ones((1, n)), np.ones(1)
    limits = force_set.contact_limits(n)
    if limits is None:
        raise InvalidGraspError(
            f"the distance to force closure is defined for the L1, L∞ and Weighted force sets, "
            f"not {force_set.name!r}"
        )
    return np.eye(n), np.asarray(limits, dtype=float)


FORMS = ("qp", "socp", "l1")
"""The programs of :func:`nearest_wrench_program`."""


def nearest_wrench_program(
    grasp: Grasp, force_set: ForceSet, form: str = "qp"
) -> tuple[ConicProgram, ForceVariables]:
    r"""One of three programs over a leading block of p variables and the force variables x.

    * ``"qp"``, variables ``(w, x)``: :math:`\min \tfrac12\|w\|^2` s.t. :math:`w = M x` — for
      QP solvers (OSQP);
    * ``"socp"``, variables ``(t, w, x)``: :math:`\min t` s.t. :math:`\|w\| \le t`, w = M x — its
      optimum is D itself, accurate to the solver's tolerance also near D = 0, where the QP's
      squared norm resolves D only to about the square root of its tolerance;
    * ``"l1"``, variables ``(s, x)``: :math:`\min \sum_k s_k` s.t. :math:`-s \le M x \le s`, the
      :math:`\ell_1` distance from the origin to S — an LP whose optimum is 0 exactly when the
      origin is in S, well posed also when the origin lies on S's boundary (where the QP's and
      a bare feasibility program's solutions sit on a degenerate face that ADMM approaches only
      slowly).

    All share :math:`N x \in G` and the friction cones :math:`x \in \mathcal K`.
    """
    check_option("form", form, FORMS)
    fv = ForceVariables.of(grasp)
    p, size = fv.wrench.shape
    E, e = normal_force_rows(force_set, grasp.n_contacts)
    friction = friction_rows(grasp, fv)
    lead = 1 + p if form == "socp" else p
    common = [
        np.hstack([np.zeros((E.shape[0], lead)), E @ fv.normal]),  # N x = g
        np.hstack([np.zeros((friction.size, lead)), friction.A]),  # the friction cones
    ]
    c = np.zeros(lead + size)
    P = None
    if form == "l1":  # M x - s <= 0, -M x - s <= 0
        rows = [common[0], np.hstack([-np.eye(p), fv.wrench]), np.hstack([-np.eye(p), -fv.wrench])]
        rows.append(common[1])
        b = np.concatenate([e, np.zeros(2 * p + friction.size)])
        cones = [Cone("zero", E.shape[0]), Cone("nonneg", 2 * p), *friction.cones]
        c[:p] = 1.0
    else:  # w - M x = 0
        w_rows = np.hstack([np.zeros((p, lead - p)), np.eye(p), -fv.wrench])
        rows = [w_rows, *common]
        b = np.concatenate([np.zeros(p), e, np.zeros(friction.size)])
        cones = [Cone("zero", p + E.shape[0]), *friction.cones]
        if form == "socp":  # -(t, w) in the Lorentz cone
            rows.append(np.hstack([-np.eye(1 + p), np.zeros((1 + p, size))]))
            b = np.concatenate([b, np.zeros(1 + p)])
            cones.append(Cone("soc", 1 + p))
            c[0] = 1.0
        else:
            P = sp.block_diag([sp.eye(p), sp.csc_matrix((size, size))], format="csc")
    return ConicProgram(c, sp.csc_matrix(np.vstack(rows)), b, merged(cones), P=P), fv


def separation_bound(oracle: SupportOracle, force_set: ForceSet, u: FloatArray) -> float:
    r""":math:`\min_{w \in S} u^\top w = -h_S(-u)` in closed form (see the module docstring)."""
    scores = oracle.scores(-u[None, :])[0]
    if isinstance(force_set, L1):
        return -float(np.max(scores))
    limits = force_set.contact_limits(scores.size)
    assert limits is not None
    return -float(np.asarray(limits) @ scores)


DISTANCE_ATOL = 1e-9
r"""When the nearest wrench and the hyperplane it defines leave a gap wider than this (times the
largest primitive wrench), the origin may be in S: the :math:`\ell_1`-distance LP settles it."""

POLISH_ACTIVE_RTOLS = (1e-8, 1e-6, 1e-4)
"""Generator weights below one of these fractions of the largest are taken as 0 by
:func:`face_polished` (each is tried: an interior-point answer's inactive weights are small, not
zero, and how small depends on the solve)."""


def face_polished(
    M: FloatArray, C: FloatArray, e: FloatArray, x: FloatArray, active_rtol: float
) -> FloatArray | None:
    r"""The nearest wrench on the face of S that the non-negligible weights of ``x`` span.

    An interior-point answer sits a little inside S: its distance is right to second order, but
    its direction, hence the hyperplane that certifies it, only to first. On the face F of the
    weights that are not negligible, :math:`\min \|M_F a\|^2` s.t. :math:`C_F a = e` is a least-squares
    problem (:math:`a = a_0 + Z\beta`, Z the null space of :math:`C_F`); its solution, when
    non-negative, is the exact nearest wrench of that face. ``None`` when it is not.
    """
    active = x > active_rtol * max(float(x.max(initial=0.0)), 1e-300)
    MF, CF = M[:, active], C[:, active]
    a = np.linalg.lstsq(CF, e, rcond=None)[0]
    Z = scipy.linalg.null_space(CF)
    if Z.size:
        a = a + Z @ np.linalg.lstsq(MF @ Z, -(MF @ a), rcond=None)[0]
    if a.size == 0 or a.min() < -NEGATIVE_WEIGHT or not np.allclose(CF @ a, e, atol=1e-12):
        return None
    out = np.zeros_like(x)
    out[active] = np.maximum(a, 0.0)
    return out


NEGATIVE_WEIGHT = 1e-12
"""A polished weight this far below 0 is rounding; further, the face guessed was wrong."""


def _hyperplane(
    directions: list[FloatArray], oracle: SupportOracle, fs: ForceSet
) -> tuple[float, FloatArray | None]:
    r"""The best lower bound :math:`\max_u \min_{w \in S} u^\top w` over the candidate unit normals.

    The result is 0 and ``None`` when none separates.
    """
    best, normal = 0.0, None
    for d in directions:
        length = float(np.linalg.norm(d))
        if not (np.isfinite(length) and length > 0):
            continue
        u = d / length
        bound = separation_bound(oracle, fs, u)
        if bound > best:
            best, normal = bound, u
    return best, normal


def default_distance_solver(grasp: Grasp) -> str:
    """OSQP for pyramids (a QP), Clarabel for exact cones (second-order cones)."""
    return "osqp" if grasp.is_polyhedral else "clarabel"


def closure_distance(
    grasp: Grasp, norm: ForceSet | str = "l1", solver: str | Backend | None = None
) -> ClosureDistance:
    """The distance from the origin to the 0-less wrench set S, and its nearest wrench.

    Parameters
    ----------
    grasp : Grasp
    norm : {"l1", "linf"}, Weighted
        Which set S (see the module docstring).
    solver : str or Backend, optional
        Default ``"osqp"`` for pyramids and ``"clarabel"`` for exact cones.

    Raises
    ------
    InvalidGraspError
        For a force set other than L1, L∞ or Weighted.
    SolverError
        If the solver gives no usable answer.

    Examples
    --------
    Two frictionless fingers pushing along the x axis from the same side miss force closure by
    their unit push:

    >>> from graspopt import Grasp
    >>> g = Grasp([[1, 0], [1, 0.5]], [[-1, 0], [-1, 0]], mu=0.0, contact="frictionless")
    >>> r = closure_distance(g, "l1")
    >>> round(r.distance, 9), round(r.lower, 9), r.separating_normal.round(6).tolist()
    (1.0, 1.0, [-1.0, 0.0, 0.0])
    """
    start = time.perf_counter()
    force_set = as_force_set(norm)
    force_set.check(grasp.n_contacts)
    backend = get_backend(default_distance_solver(grasp) if solver is None else solver)
    program, fv = nearest_wrench_program(grasp, force_set, "socp" if backend.handles_soc else "qp")
    sol = backend.open(program).solve()
    if sol.status not in (OPTIMAL, INACCURATE):
        raise SolverError(
            f"{sol.solver} could not solve the distance-to-force-closure program: {sol.status}"
        )
    x, iterations, residual = sol.x[-fv.size :], sol.iterations, sol.primal_residual
    if fv.polyhedral:  # generator weights: a solver's -1e-20 is a 0
        x = np.maximum(x, 0.0)
    points = [x]
    if fv.polyhedral:
        E, e = normal_force_rows(force_set, grasp.n_contacts)
        for rtol in POLISH_ACTIVE_RTOLS:
            polished = face_polished(fv.wrench, E @ fv.normal, e, x, rtol)
            if polished is not None:
                points.append(polished)
    x = min(points, key=lambda z: float(np.linalg.norm(fv.wrench @ z)))
    distance = float(np.linalg.norm(fv.wrench @ x))
    # hyperplanes: along each point's wrench, and along the dual of the rows w = M x (an
    # interior-point solver's dual is accurate where its primal direction is not)
    y = sol.duals[: fv.wrench.shape[0]]
    oracle = SupportOracle.of(grasp, force_set)
    lower, normal = _hyperplane([fv.wrench @ z for z in points] + [y, -y], oracle, force_set)
    tolerance = DISTANCE_ATOL * oracle.scale
    if distance - lower > tolerance:  # no certificate: is the origin in S?
        l1 = backend.open(nearest_wrench_program(grasp, force_set, "l1")[0]).solve()
        iterations += l1.iterations
        if l1.status in (OPTIMAL, INACCURATE) and l1.objective <= tolerance:
            x, residual = l1.x[-fv.size :], l1.primal_residual
            x = np.maximum(x, 0.0) if fv.polyhedral else x
            distance, lower, normal = float(np.linalg.norm(fv.wrench @ x)), 0.0, None
    # the bracket, not the solver's flag, says how good the answer is
    status = OPTIMAL if distance - lower <= tolerance else INACCURATE
    lower = min(lower, distance)
    local = (fv.local @ x).reshape(fv.n, fv.k)
    frame = np.concatenate([grasp.normals[:, None, :], grasp.tangents], axis=1)
    k_force = min(fv.k, grasp.dim)
    return ClosureDistance(
        distance=distance,
        lower=lower,
        nearest_wrench=fv.wrench @ x,
        weights=x.reshape(fv.n, -1).copy() if fv.polyhedral else None,
        forces=np.einsum("ik,ikd->id", local[:, :k_force], frame[:, :k_force, :]),
        normal_forces=fv.normal @ x,
        separating_normal=normal,
        norm=force_set.name,
        status=status,
        solver=sol.solver,
        iterations=iterations,
        seconds=time.perf_counter() - start,
        primal_residual=residual,
    )
