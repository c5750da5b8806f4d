r"""μ*, the smallest friction coefficient at which a grasp is force closure.

Force closure is monotone in μ (a larger μ only enlarges every friction cone), so
:math:`\mu^* = \inf\{\mu : \text{force closure}\}` is well defined and the grasp is force closure
exactly when :math:`\mu > \mu^*`.

**Two soft fingers, exact cones: a closed form.** Balance forces :math:`f` at :math:`p_1` and
:math:`-f` at :math:`p_2` (unit :math:`f`), torsional moments :math:`m_1 n_1 + m_2 n_2`. Torque balance
:math:`L\, e \times f = m_1 n_1 + m_2 n_2` (:math:`e` the unit vector from :math:`p_1` to
:math:`p_2`, :math:`L` their distance) holds only for :math:`f` in the plane spanned by :math:`e` and
a unit :math:`b \perp e` with :math:`e \times b \in \operatorname{span}(n_1, n_2)`:
:math:`f(\psi) = \cos\psi\, e + \sin\psi\, b`, and then :math:`m_i = L \alpha_i \sin\psi` with
:math:`e \times b = \alpha_1 n_1 + \alpha_2 n_2`. The normal forces
:math:`f_{n,1} = f^\top n_1`, :math:`f_{n,2} = -f^\top n_2` must be positive and the torsion
bounds :math:`|m_i| < \gamma_i f_{n,i}` hold: each of these six is :math:`P\cos\psi + Q\sin\psi > 0`,
an open half-circle, so together an arc :math:`T`. Contact :math:`i` needs
:math:`\mu > \tan\angle(f, \pm n_i)`, i.e. :math:`f_{n,i}` large, so

.. math:: \mu^* = \frac{\sqrt{1 - F^2}}{F}, \qquad F = \max_{\psi \in \bar T} \min(f_{n,1}(\psi), f_{n,2}(\psi)),

and :math:`\min(f_{n,1}, f_{n,2})` is concave on :math:`T` (each is a positive cosine there): its
maximum is at a peak of one of them, at their crossing or at an end of :math:`T` — a handful of
candidates, evaluated for every grasp at once. With :math:`\gamma = 0` (hard fingers) :math:`T` is
empty and :math:`\mu^* = \infty`. The antipodal test (the line :math:`p_1p_2` inside both cones,
Nguyen's criterion used by Dex-Net and GraspNet) is the value at :math:`\psi = 0`, an upper bound:
with torsion, tilting :math:`f` out of the line can lower the friction needed.

**Anything else** (face contacts, pyramids, more fingers): a program and two certificates
(:func:`program_mu_star`). The friction margin :math:`v(\mu)`
(:mod:`graspopt.programs._friction_margin`), how deep inside the cones balanced forces can be, is
positive exactly where the grasp is force closure; Brent's method finds where it crosses
:data:`MARGIN_LEVEL` in about a dozen solves of one program re-solved with new μ, and a bracket
``lower < μ* <= upper`` around that estimate is then proved in the verdict's own terms (the
scaled wrench set against :math:`\tau` =
:data:`~graspopt.core._tolerances.FORCE_CLOSURE_RTOL`):

* not force closure at ``lower`` (:func:`certified_miss`): the margin program's balance
  multipliers give a direction u whose closed-form support value, scaled, is at most τ;
* force closure at ``upper`` (:func:`certified_closure`): the local-quality programs along the
  2p scaled coordinate directions give points of W (each program's forces moved into the cones,
  :func:`~graspopt.programs._rigorous.feasible_forces`), and the ball inside their hull has a
  scaled radius above τ.

Each end steps out from the estimate by :data:`BRACKET_STEPS` until its certificate holds (the
lower end tries 0 last). Where neither holds — the program failed, or a step of
:math:`10^{-4}` was not enough — the grasp falls back to a bisection on the certified
force-closure verdict (:func:`graspopt.force_closure`), in batched rounds over all such grasps
at once (:func:`bisection_mu_stars`), which returns the bracket it certified. Exact cones are decided through the
pyramids that sandwich them (:func:`sandwich_verdicts`): the regular :math:`E`-edge pyramid of
friction :math:`\mu` lies inside the cone of :math:`\mu` and the one of friction
:math:`\mu / \cos(\pi/E)` contains it, so force closure of the inner pyramid proves it for the
cone and its failure on the outer pyramid disproves it — each a compiled, certified run of a few
milliseconds, where deciding the curved set itself near the boundary can take the exact loop's
whole time limit. With :math:`E` up to :data:`SANDWICH_EDGES` ``[-1]`` = 4,096 the undecided band
is :math:`1/\cos(\pi/E) - 1 \approx 3 \cdot 10^{-7}` of :math:`\mu`; a probe inside it
ends the bisection with the bracket certified so far.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..core._forcesets import L1
from ..core._grasp import Grasp
from ..core._support_function import SupportOracle
from ..core._tolerances import FORCE_CLOSURE_RTOL, RANK_RTOL, scaling_metric
from ..core._wrench import contact_wrench_basis
from ..errors import GraspOptError
from ..methods._pipeline import quality_many
from ..programs._friction_margin import FrictionMargin
from ._checks import bisection_rtol, contact_pairs, grasp_sequence, instance, torsion_pairs

MU_MAX = 1e3
"""μ* is reported as infinite when the grasp is certainly not force closure at this friction."""
MARGIN_LEVEL = 1e-9
"""The friction margin whose μ is the program's estimate of μ* (just above 0: the margin can be 0
over an interval below μ*)."""
ESTIMATE_RTOL = 1e-10
"""The relative accuracy of the estimate (Brent's ``rtol``), ten times finer than the first step."""
NEGLIGIBLE_MU = 1e-6
"""An estimate below this asks the exact verdict at μ = 0 for the lower end (flush pads on opposite
faces close with any friction: their margin is 0 at 0, where its multipliers vanish)."""
BRACKET_STEPS = (1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4)
"""The relative distances from the estimate at which each end of the bracket is tried in turn."""
BISECTION_RTOL = 1e-9
"""The bisection stops when upper - lower <= BISECTION_RTOL * upper."""
PARALLEL_TOL = 1e-12
SANDWICH_EDGES = (16, 128, 1024, 4096)
"""The pyramids tried in turn to decide an exact cone's force closure, coarse first."""


def _arc_intersection(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The arc ``{ψ : P_k cos ψ + Q_k sin ψ > 0 for all k}`` per row: (feasible, lo, hi).

    Each constraint is the open half-circle centred on ``φ_k = atan2(Q_k, P_k)``; the intersection
    is empty or one arc, whose ends are among the ``φ_k ± π/2``. The circle is cut at every end and
    each piece is tested at its middle.
    """
    phi = np.arctan2(Q, P)  # (n, k)
    ends = np.concatenate([phi - np.pi / 2, phi + np.pi / 2], axis=1)
    ends = np.sort(np.mod(ends, 2 * np.pi), axis=1)
    nxt = np.concatenate([ends[:, 1:], ends[:, :1] + 2 * np.pi], axis=1)
    mid = 0.5 * (ends + nxt)  # (n, 2k) middles of the pieces
    inside = np.all(
        P[:, None, :] * np.cos(mid)[:, :, None] + Q[:, None, :] * np.sin(mid)[:, :, None] > 0,
        axis=2,
    )
    feasible = inside.any(axis=1)
    # the feasible pieces form one arc: its start is the end of a feasible piece whose predecessor is not
    prev = np.roll(inside, 1, axis=1)
    start_piece = np.argmax(inside & ~prev, axis=1)
    stop_piece = np.argmax(inside & ~np.roll(inside, -1, axis=1), axis=1)
    rows = np.arange(len(P))
    lo = ends[rows, start_piece]
    hi = nxt[rows, stop_piece]
    hi = np.where(hi < lo, hi + 2 * np.pi, hi)
    return feasible, lo, hi


def soft_pair_mu_star(
    points: np.ndarray, normals: np.ndarray, torsion: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """μ* of two soft fingers with exact cones, in closed form, for many grasps.

    Parameters
    ----------
    points, normals : array_like, shape (n, 2, 3)
        Contact points (metres; finite) and inward normals (non-zero; normalised here) of the
        two contacts of each grasp.
    torsion : array_like, shape (n, 2)
        Torsional friction coefficients γ of the two contacts, in metres (finite, >= 0).

    Returns
    -------
    mu_star : ndarray, shape (n,)
        μ*; ``inf`` where no friction gives force closure, NaN where ``solved`` is False.
    solved : ndarray of bool, shape (n,)
        False where the closed form does not apply (the contacts coincide, or both normals are
        at right angles to the line between them): use :func:`bisection_mu_star` there.

    Raises
    ------
    InvalidGraspError
        If an array does not have its shape or is not finite, a normal is zero or a torsion
        negative.
    """
    points, normals = contact_pairs(points, normals)
    torsion = torsion_pairs(torsion, len(points))
    p = np.asarray(points, dtype=float)
    nrm = np.asarray(normals, dtype=float)
    nrm = nrm / np.linalg.norm(nrm, axis=2, keepdims=True)
    gam = np.asarray(torsion, dtype=float)
    n1, n2 = nrm[:, 0], nrm[:, 1]
    d = p[:, 1] - p[:, 0]
    L = np.linalg.norm(d, axis=1)
    e = d / np.where(L > 0, L, 1.0)[:, None]
    nu = np.cross(n1, n2)
    parallel = np.linalg.norm(nu, axis=1) <= PARALLEL_TOL
    w = np.cross(nu, e)
    wlen = np.linalg.norm(w, axis=1)
    solved = (L > 0) & (parallel | (wlen > PARALLEL_TOL * np.linalg.norm(nu, axis=1)))
    b = np.cross(w, e)
    blen = np.linalg.norm(b, axis=1)
    b = b / np.where(blen > 0, blen, 1.0)[:, None]
    alpha1, alpha2 = _plane_coordinates(np.cross(e, b), n1, n2, nu, parallel)
    A1, B1 = np.einsum("ij,ij->i", e, n1), np.einsum("ij,ij->i", b, n1)
    A2, B2 = -np.einsum("ij,ij->i", e, n2), -np.einsum("ij,ij->i", b, n2)
    La1, La2 = L * alpha1, L * alpha2
    P = np.stack([A1, A2, gam[:, 0] * A1, gam[:, 0] * A1, gam[:, 1] * A2, gam[:, 1] * A2], axis=1)
    Q = np.stack(
        [
            B1,
            B2,
            gam[:, 0] * B1 - La1,
            gam[:, 0] * B1 + La1,
            gam[:, 1] * B2 - La2,
            gam[:, 1] * B2 + La2,
        ],
        axis=1,
    )
    feasible, lo, hi = _arc_intersection(P, Q)
    cand = np.stack(
        [
            np.arctan2(B1, A1),
            np.arctan2(B2, A2),
            np.arctan2(A1 - A2, -(B1 - B2)),
            np.arctan2(A1 - A2, -(B1 - B2)) + np.pi,
            lo,
            hi,
        ],
        axis=1,
    )
    rel = np.mod(cand - lo[:, None], 2 * np.pi)
    inside = rel <= (hi - lo)[:, None] + 1e-15
    fn1 = A1[:, None] * np.cos(cand) + B1[:, None] * np.sin(cand)
    fn2 = A2[:, None] * np.cos(cand) + B2[:, None] * np.sin(cand)
    score = np.where(inside, np.minimum(fn1, fn2), -np.inf)
    best = np.argmax(score, axis=1)
    rows = np.arange(len(p))
    F = score[rows, best]
    psi = np.where(parallel, 0.0, cand[rows, best])
    # parallel normals: torque balance leaves only f = e, with zero torsion
    Fpar = np.minimum(A1, A2)
    par_ok = parallel & (Fpar > 0) & (gam.max(axis=1) > 0)
    F = np.where(parallel, np.where(par_ok, Fpar, -np.inf), np.where(feasible, F, -np.inf))
    # tan of each contact's angle as |f x n| / f.n (no cancellation when the angle is small)
    f = np.cos(psi)[:, None] * e + np.sin(psi)[:, None] * b
    t1 = np.linalg.norm(np.cross(f, n1), axis=1) / np.maximum(np.einsum("ij,ij->i", f, n1), 1e-300)
    t2 = np.linalg.norm(np.cross(f, n2), axis=1) / np.maximum(-np.einsum("ij,ij->i", f, n2), 1e-300)
    mu = np.where(F > 0, np.maximum(t1, t2), np.inf)
    return np.where(solved, mu, np.nan), solved


def _plane_coordinates(
    v: np.ndarray, n1: np.ndarray, n2: np.ndarray, nu: np.ndarray, parallel: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    r"""The :math:`\alpha` with :math:`v = \alpha_1 n_1 + \alpha_2 n_2` (``v`` in their plane).

    By Cramer's rule with cross products, :math:`\alpha_1 = (v \times n_2) \cdot \nu /
    |\nu|^2` and :math:`\alpha_2 = (n_1 \times v) \cdot \nu / |\nu|^2`, :math:`\nu = n_1
    \times n_2`: each product is accurate to rounding however nearly parallel the normals are,
    where the Gram form :math:`(r_1 - c\, r_2) / (1 - c^2)`, :math:`c = n_1 \cdot n_2`, loses
    every digit (:math:`1 - c^2` rounds to 0 once :math:`|\nu| < 10^{-8}`). ``parallel`` rows
    get 0 (their branch does not use them).
    """
    area = np.einsum("ij,ij->i", nu, nu)
    safe = np.where(parallel, 1.0, area)
    alpha1 = np.einsum("ij,ij->i", np.cross(v, n2), nu) / safe
    alpha2 = np.einsum("ij,ij->i", np.cross(n1, v), nu) / safe
    return np.where(parallel, 0.0, alpha1), np.where(parallel, 0.0, alpha2)


def antipodal_mu(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    r"""The friction the line between two contacts needs: :math:`\max_i \tan\angle(\pm e, n_i)`.

    This is the antipodal test's μ (Nguyen's criterion): :math:`e` is the unit vector from the
    first contact to the second, taken as :math:`+e` at the first and :math:`-e` at the second.
    It bounds μ* of two soft fingers of positive torsion from above (:func:`soft_pair_mu_star`).

    Parameters
    ----------
    points : array_like, shape (n, 2, 3)
        The two contact points of each grasp (finite).
    normals : array_like, shape (n, 2, 3)
        The inward normals at those contacts (non-zero; normalised here).

    Returns
    -------
    ndarray, shape (n,)
        The tangent of the larger of the two angles; ``inf`` where a normal makes a right or
        obtuse angle with its direction of the line.

    Raises
    ------
    InvalidGraspError
        If an array does not have its shape or is not finite, or a normal is zero.
    """
    points, normals = contact_pairs(points, normals)
    d = points[:, 1] - points[:, 0]
    e = d / np.linalg.norm(d, axis=1)[:, None]
    c1 = np.einsum("ij,ij->i", e, normals[:, 0])
    c2 = -np.einsum("ij,ij->i", e, normals[:, 1])
    c = np.minimum(c1, c2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(c > 0, np.sqrt(np.maximum(1 - c**2, 0)) / c, np.inf)


def sandwich_verdicts(grasps: Sequence[Grasp], mus: Sequence[float]) -> list[bool | None]:
    """Force closure of each grasp at its friction: ``True`` or ``False`` certified, else ``None``.

    Pyramid grasps get the exact method's verdict. Exact cones are decided by the pyramids that
    sandwich them (see the module docstring), from :data:`SANDWICH_EDGES` ``[0]`` edges up, each
    finer one only for the grasps the coarser could not tell. Every round is one batch
    (:func:`graspopt.quality_many`).
    """
    verdicts: list[bool | None] = [None] * len(grasps)
    plain = [k for k, g in enumerate(grasps) if g.cone != "exact" or mus[k] == 0.0]
    probes = [grasps[k].replace(mu=mus[k]) for k in plain]
    for k, v in zip(plain, closure_verdicts(probes), strict=True):
        verdicts[k] = v
    open_ = [k for k, g in enumerate(grasps) if g.cone == "exact" and mus[k] != 0.0]
    for edges in SANDWICH_EDGES:
        if not open_:
            break
        pairs = [grasps[k].sandwich_pyramids(edges, mus[k]) for k in open_]
        inner = closure_verdicts([i for i, _ in pairs])
        outer = closure_verdicts([o for _, o in pairs])
        for k, i, o in zip(open_, inner, outer, strict=True):
            verdicts[k] = True if i is True else False if o is False else None
        open_ = [k for k in open_ if verdicts[k] is None]
    return verdicts


def closure_verdicts(grasps: Sequence[Grasp]) -> list[bool | None]:
    """:func:`graspopt.force_closure` of each grasp, in one batch."""
    return [r.force_closure for r in quality_many(grasps, "l1")] if grasps else []


def bisection_mu_star(grasp: Grasp, *, rtol: float = BISECTION_RTOL) -> tuple[float, float]:
    """A certified bracket ``(lower, upper]`` of μ* of one grasp (:func:`bisection_mu_stars`).

    Parameters
    ----------
    grasp : Grasp
        The grasp; its friction is replaced by each probe's.
    rtol : float
        The relative width at which the bracket stops narrowing, in 1e-15 .. 0.5; default
        :data:`BISECTION_RTOL`.

    Returns
    -------
    lower, upper : float
        The bracket, as :func:`bisection_mu_stars` gives it.

    Raises
    ------
    InvalidGraspError
        If ``grasp`` is not a :class:`~graspopt.Grasp` or ``rtol`` is out of its range.
    """
    instance(grasp, Grasp, "grasp")
    (lower,), (upper,) = bisection_mu_stars([grasp], rtol=rtol)
    return float(lower), float(upper)


def bisection_mu_stars(
    grasps: Sequence[Grasp], *, rtol: float = BISECTION_RTOL
) -> tuple[np.ndarray, np.ndarray]:
    """Certified brackets ``(lower, upper]`` of μ* from the force-closure verdicts, for many grasps.

    The grasps are bracketed at once: each round of the bisection is one batch
    (:func:`sandwich_verdicts`).

    Force closure is certified true with ``μ = upper`` and false with ``μ = lower`` (``lower = 0``
    included: a grasp force closure without friction has ``upper = 0``). A bracket narrows
    until ``upper - lower <= rtol * upper`` or until a probe cannot be decided (then it is as
    narrow as the verdicts could certify); ``upper = inf`` where the grasp is not force closure
    at :data:`MU_MAX`.

    Parameters
    ----------
    grasps : sequence of Grasp
        The grasps; each one's friction is replaced by its probes'.
    rtol : float
        The relative width ``(upper - lower) / upper`` at which a bracket stops narrowing, in
        1e-15 .. 0.5 (a narrower bracket is below a double's resolution); default
        :data:`BISECTION_RTOL`.

    Returns
    -------
    lower, upper : ndarray, shape (n,)
        The brackets of the ``n`` grasps.

    Raises
    ------
    InvalidGraspError
        If ``grasps`` is not a sequence of :class:`~graspopt.Grasp` or ``rtol`` is out of its
        range.
    """
    grasps, rtol = grasp_sequence(grasps), bisection_rtol(rtol)
    n = len(grasps)
    lo, hi = np.zeros(n), np.ones(n)
    at_zero = sandwich_verdicts(grasps, [0.0] * n)
    hi[[k for k in range(n) if at_zero[k]]] = 0.0
    growing = [k for k in range(n) if not at_zero[k]]
    while growing:  # (doubling until force closure: lo keeps the last certified miss)
        verdicts = sandwich_verdicts([grasps[k] for k in growing], hi[growing].tolist())
        for k, v in zip(growing, verdicts, strict=True):
            if v is False:
                lo[k] = hi[k]
        growing = [k for k, v in zip(growing, verdicts, strict=True) if v is not True]
        hi[growing] *= 2.0
        beyond = [k for k in growing if hi[k] > MU_MAX]
        hi[beyond] = np.inf
        growing = [k for k in growing if hi[k] <= MU_MAX]
    halving = [k for k in range(n) if np.isfinite(hi[k]) and hi[k] - lo[k] > rtol * hi[k]]
    while halving:
        mid = 0.5 * (lo[halving] + hi[halving])
        verdicts = sandwich_verdicts([grasps[k] for k in halving], mid.tolist())
        for k, m, v in zip(halving, mid, verdicts, strict=True):
            if v is True:
                hi[k] = m
            elif v is False:
                lo[k] = m
        halving = [
            k
            for k, v in zip(halving, verdicts, strict=True)
            if v is not None and hi[k] - lo[k] > rtol * hi[k]
        ]
    return lo, hi


def mu_star_brackets(grasps: Sequence[Grasp]) -> tuple[np.ndarray, np.ndarray]:
    """Certified brackets ``(lower, upper]`` of μ* for many grasps: the program, else bisection.

    Each grasp of hard or soft contacts is first given to :func:`program_mu_star`; the grasps it
    cannot bracket (and frictionless ones) are bisected together (:func:`bisection_mu_stars`).

    Parameters
    ----------
    grasps : sequence of Grasp
        The grasps; each one's friction is replaced by its probes'.

    Returns
    -------
    lower, upper : ndarray, shape (n,)
        The brackets.
    """
    n = len(grasps)
    lower, upper = np.zeros(n), np.zeros(n)
    rest = []
    for k, g in enumerate(grasps):
        bracket = program_mu_star(g) if g.contact != "frictionless" else None
        if bracket is None:
            rest.append(k)
        else:
            lower[k], upper[k] = bracket
    if rest:
        lower[rest], upper[rest] = bisection_mu_stars([grasps[k] for k in rest])
    return lower, upper


def program_mu_star(grasp: Grasp, solver: str | None = None) -> tuple[float, float] | None:
    """A certified bracket ``(lower, upper]`` of μ* by the friction-margin program, or ``None``.

    See the module docstring. ``upper = inf`` when the grasp is certainly not force closure at
    :data:`MU_MAX`; ``lower = upper = 0`` when it is force closure without friction. ``None``
    where no bracket could be proved (the caller bisects).

    Parameters
    ----------
    grasp : Grasp
        A grasp of hard or soft contacts; its friction is replaced by every probe's.
    solver : str, optional
        The backend of the programs (default ``"clarabel"``).

    Returns
    -------
    tuple of float, or None
        ``(lower, upper)``.
    """
    import scipy.optimize

    margin = FrictionMargin(grasp, solver)

    def excess(mu: float) -> float:
        answer = margin.solve(mu)
        if answer is None:
            raise _Unsolved
        return answer.value - MARGIN_LEVEL

    if not spans_wrench_space(grasp):
        return MU_MAX, math.inf  # (no friction makes W full-dimensional)
    try:
        if excess(0.0) > 0:
            return (0.0, 0.0) if certified_closure(grasp, 0.0, solver) else None
        high = 1.0
        while excess(high) <= 0:
            if high >= MU_MAX:
                return (MU_MAX, math.inf) if certified_miss(grasp, margin, MU_MAX) else None
            high = min(2.0 * high, MU_MAX)
        estimate = float(scipy.optimize.brentq(excess, 0.0, high, xtol=1e-300, rtol=ESTIMATE_RTOL))
    except _Unsolved:
        return None
    lows = [estimate * (1 - d) for d in BRACKET_STEPS]
    lower = next((mu for mu in lows if certified_miss(grasp, margin, mu)), None)
    if lower is None and estimate < NEGLIGIBLE_MU and _misses(grasp, 0.0):
        lower = 0.0  # (pads that any friction closes: the margin is 0 at 0 and positive above)
    highs = [estimate * (1 + d) for d in BRACKET_STEPS]
    upper = next((mu for mu in highs if certified_closure(grasp, mu, solver)), None)
    return None if lower is None or upper is None else (lower, upper)


def spans_wrench_space(grasp: Grasp) -> bool:
    """Whether the contacts' local forces span wrench space (in the scaled coordinates).

    With friction, a grasp's wrench set spans what its contact wrench map spans, at any μ > 0;
    where that is less than wrench space no friction makes it force closure.
    """
    _, metric = _scaled_support(grasp, 1.0)
    scaled = metric[:, None] * np.hstack(list(contact_wrench_basis(grasp)))
    values = np.linalg.svd(scaled, compute_uv=False)
    return bool(values.size == grasp.wrench_dim and values[-1] > RANK_RTOL * values[0])


def _misses(grasp: Grasp, mu: float) -> bool:
    """The exact method's certified verdict at μ is "not force closure"."""
    return closure_verdicts([grasp.replace(mu=mu)])[0] is False


class _Unsolved(Exception):
    """The margin program gave no usable answer (the caller falls back to the bisection)."""


def _scaled_support(grasp: Grasp, mu: float) -> tuple[SupportOracle, np.ndarray]:
    """The closed-form support of the grasp at friction μ, and the metric of its scaled set."""
    oracle = SupportOracle.of(grasp.replace(mu=mu), L1())
    return oracle, scaling_metric(np.asarray(oracle.sample_wrenches))


def certified_miss(grasp: Grasp, margin: FrictionMargin, mu: float) -> bool:
    r"""Whether the grasp is certainly not force closure at friction μ.

    The margin program's balance multipliers y give :math:`u = \pm y / \|y\|`; the miss is
    certified when the closed-form support value of one of them, in the scaled coordinates, is
    at most τ (the exact method's certificate).

    Parameters
    ----------
    grasp : Grasp
        The grasp.
    margin : FrictionMargin
        Its margin program.
    mu : float
        The friction.

    Returns
    -------
    bool
        ``True`` only when the miss is proved.
    """
    answer = margin.solve(mu)
    if answer is None:
        return False
    y = answer.balance_duals
    length = float(np.linalg.norm(y))
    if not length > 0:
        return False
    oracle, metric = _scaled_support(grasp, mu)
    directions = np.vstack([y, -y]) / length
    scaled = oracle.support(directions) / np.linalg.norm(directions / metric, axis=1)
    return bool(np.min(scaled) <= FORCE_CLOSURE_RTOL)


def certified_closure(grasp: Grasp, mu: float, solver: str | None = None) -> bool:
    """Whether the grasp is certainly force closure at friction μ.

    The local-quality programs along the 2p scaled coordinate directions give points of W (their
    forces moved into the cones); force closure is certified when the ball inside their hull
    has a scaled radius above τ.

    Parameters
    ----------
    grasp : Grasp
        The grasp.
    mu : float
        The friction.
    solver : str, optional
        The backend of the programs.

    Returns
    -------
    bool
        ``True`` only when force closure is proved.
    """
    from ..methods._hull import nearest_facet
    from ..programs._direction import DirectionProgram

    probe = grasp.replace(mu=mu)
    _, metric = _scaled_support(grasp, mu)
    p = probe.wrench_dim
    program = DirectionProgram(probe, "l1", solver)
    points = []
    for axis in np.vstack([np.eye(p), -np.eye(p)]):
        point = program.solve(axis / metric).point
        if point is None:
            return False
        points.append(point * metric)
    try:
        radius, _, _ = nearest_facet(np.array(points))
    except GraspOptError:
        return False
    return radius > FORCE_CLOSURE_RTOL
