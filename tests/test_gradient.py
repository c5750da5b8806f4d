"""Issue 22: certified derivatives of Q (``quality(..., gradient=True)``).

Three independent references:

* central finite differences of the certified value on random smooth points, for Q1 and Q∞,
  pyramids (hard, soft, planar, frictionless), exact cones and soft fingers, force closure or not;
* the closed forms of the planar antipodal pair (``closed_forms.py``), differentiated by hand;
* an exact rational hull: every facet of a planar grasp's wrench set over ``fractions.Fraction``,
  its nearest facets, their foot points and barycentric weights, with no rounding.

Step sizes: :data:`STEP` (1e-6) for pyramids, whose Q is evaluated exact to rounding
(``tol=0``), so the central difference errs by about ``eps * Q / STEP`` ≈ 1e-10 relative plus
``STEP**2`` truncation; :data:`CURVED_STEP` (1e-5) for exact cones, whose values are the
Newton-refined Q the derivative reports (checked to lie in the run's certified bracket; the bracket
itself is only 1e-13 wide, which would leave 1e-8 / 1e-5 of noise).
"""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import combinations, product
from typing import Any

import numpy as np
import pytest
from hypothesis import event, given, note
from hypothesis import strategies as st

import graspopt
from closed_forms import antipodal_grasp, antipodal_q1, antipodal_qinf
from graspopt import Grasp, InvalidGraspError, quality, quality_many
from graspopt.core._support_function import SupportOracle
from graspopt.core._wrench import primitive_wrenches
from graspopt.examples import random_grasp
from graspopt.methods import GRADIENT_STATUSES, QualityGradient
from graspopt.methods.gradient._curved import refine
from hostile import grasp_arguments
from tolerances import Tolerance

STEP = 1e-6
CURVED_STEP = 1e-5

FINITE_DIFFERENCES = Tolerance("gradient against central finite differences", rtol=1e-6)
HAND_DERIVED = Tolerance("gradient against a derivative taken by hand", rtol=1e-9, atol=1e-12)
RATIONAL = Tolerance("foot-point weights against the exact rational hull", rtol=0, atol=1e-12)

FIELDS = ("points", "normals", "mu")


def value_of(grasp: Grasp, norm: str, curved: bool) -> float:
    """The value the finite differences take: exact to rounding, or Newton-refined (curved)."""
    if curved:  # (the refinement alone: the derivative's certificate is not needed here)
        r = quality(grasp, norm, tol=1e-8)  # (Newton closes the rest)
        if not r.force_closure:  # (a miss: the refined -D of its derivative)
            missed = quality(grasp, norm, gradient=True).gradient
            assert missed is not None
            return missed.value
        oracle = SupportOracle.of(grasp, norm)
        refined = refine(oracle, r.worst_direction, r.value, norm == "linf", oracle.scale)
        assert not isinstance(refined, str), refined
        return refined[1]
    return quality(grasp, norm, tol=0.0, signed=True).value


def finite_differences(grasp: Grasp, norm: str, step: float, curved: bool) -> dict[str, Any]:
    """Central differences of the value in every coordinate of the points, normals, frictions.

    The normals' differences are projected on the tangent space of the sphere (a normal is
    normalised when the grasp is built, so its radial change does nothing).
    """
    out = {}
    for name in FIELDS:
        base = np.array(getattr(grasp, name), dtype=float)
        diff = np.zeros_like(base)
        for idx in np.ndindex(base.shape):
            up, down = base.copy(), base.copy()
            up[idx] += step
            down[idx] -= step
            diff[idx] = (
                value_of(grasp.replace(**{name: up}), norm, curved)
                - value_of(grasp.replace(**{name: down}), norm, curved)
            ) / (2 * step)
        if name == "normals":
            diff -= np.einsum("id,id->i", diff, grasp.normals)[:, None] * grasp.normals
        out[name] = diff
    return out


def relative_error(gradient: QualityGradient, fd: dict[str, Any]) -> float:
    top = max(float(np.abs(getattr(gradient, k)).max()) for k in FIELDS)
    err = max(float(np.abs(getattr(gradient, k) - fd[k]).max()) for k in FIELDS)
    return err / max(top, 1e-300)


CASES = {
    "planar": dict(dim=2),
    "spatial hard": dict(dim=3, edges=6),
    "spatial soft": dict(dim=3, edges=5, contact="soft", torsion=0.2),
    "spatial frictionless": dict(dim=3, contact="frictionless", n=8, tilt=1.5),
    "exact cone": dict(dim=3, cone="exact"),
    "soft exact cone": dict(dim=3, cone="exact", contact="soft", torsion=0.2),
}


def grasps_of(case: str, seed: int, count: int, closure: bool = True) -> list[Grasp]:
    """``count`` random grasps of a case that are (or are not) force closure."""
    options = dict(CASES[case])
    dim = int(options.pop("dim"))
    n = int(options.pop("n", 4 if dim == 3 else 3))
    tilt = float(options.pop("tilt", 0.3))
    rng = np.random.default_rng(seed)
    out: list[Grasp] = []
    for _ in range(500):
        extra: dict[str, Any] = {}
        if dim == 3 and options.get("contact") != "frictionless":
            extra["tangent"] = rng.normal(size=(n, 3))  # (the default frame's axis switches)
        grasp = random_grasp(rng, n, dim, (0.4, 0.9), tilt=tilt, **options, **extra)
        if graspopt.force_closure(grasp) is closure:
            out.append(grasp)
            if len(out) == count:
                return out
    raise AssertionError(f"fewer than {count} {case} grasps with force closure {closure}")


@pytest.mark.parametrize("closure", [True, False], ids=["closure", "miss"])
@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("case", list(CASES))
def test_gradient_matches_central_differences(case: str, norm: str, closure: bool) -> None:
    """Force-closure grasps differentiate Q, misses their signed quality -D."""
    curved = CASES[case].get("cone") == "exact"
    step = CURVED_STEP if curved else STEP
    checked, count = 0, 3
    for grasp in grasps_of(case, seed=22, count=count, closure=closure):
        r = quality(grasp, norm, gradient=True)
        g = r.gradient
        assert g is not None and g.status in GRADIENT_STATUSES
        if g.status != "differentiable":
            continue
        fd = finite_differences(grasp, norm, step, curved)
        error = relative_error(g, fd)
        assert error <= FINITE_DIFFERENCES.rtol, (case, norm, r, g, error)
        checked += 1
    assert checked >= 2, f"only {checked} of {count} {case} grasps were differentiable ({norm})"


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_misses_report_the_signed_quality(norm: str) -> None:
    for grasp in grasps_of("spatial hard", seed=5, count=2, closure=False):
        r = quality(grasp, norm, gradient=True)
        assert r.value == 0.0 and r.gradient is not None
        assert r.gradient.value == pytest.approx(quality(grasp, norm, signed=True).value, rel=1e-9)
        assert r.gradient.value < 0


@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("case", ["planar", "spatial hard", "spatial soft"])
def test_wolfe_nearest_point_is_the_distance_programs(case: str, norm: str) -> None:
    """Wolfe's algorithm finds the distance QP's nearest point of S, and its bracket holds."""
    from graspopt.programs._nearest_wrench import closure_distance
    from graspopt.programs._wolfe import nearest_point

    for grasp in grasps_of(case, seed=11, count=4, closure=False):
        qp = closure_distance(grasp, norm)
        found = nearest_point(primitive_wrenches(grasp), norm == "linf")
        assert found is not None, (case, norm, qp)
        assert found.distance == pytest.approx(qp.distance, rel=1e-9)
        rounding = 1e-12 * qp.distance  # (the brackets overlap: each is certified)
        assert found.lower <= qp.distance + rounding and qp.lower <= found.distance + rounding
        np.testing.assert_allclose(found.point, qp.nearest_wrench, atol=1e-9 * qp.distance)
        w = primitive_wrenches(grasp)
        np.testing.assert_allclose(
            np.einsum("ij,ijp->p", found.weights, w), found.point, atol=1e-12
        )


def test_wolfe_certifies_no_distance_when_the_origin_is_in_the_set() -> None:
    """An L1 force-closure grasp has the origin inside the hull S of its primitive wrenches: no
    positive distance, only the bracket [0, |x|] of a point x of S at the origin's rounding."""
    from graspopt.programs._wolfe import CERTIFIED_RTOL, nearest_point

    for grasp in grasps_of("spatial hard", seed=11, count=3):
        w = primitive_wrenches(grasp)
        found = nearest_point(w, linf=False)
        if found is not None:
            assert found.lower == 0 and found.distance <= CERTIFIED_RTOL * np.abs(w).max()
            rebuilt = np.einsum("ij,ijp->p", found.weights, w)
            np.testing.assert_allclose(rebuilt, found.point, atol=1e-12 * np.abs(w).max())
            assert found.weights.min() >= 0 and found.weights.sum() == pytest.approx(1.0)


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_a_miss_has_one_derivative_by_wolfe_and_by_the_distance_program(
    norm: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    from graspopt.methods.gradient import _driver

    grasps = grasps_of("spatial hard", seed=7, count=4, closure=False)
    results = list(quality_many(grasps, norm))
    batch = _driver.batched_misses(
        results, grasps, _driver.stacked_wrenches(grasps), norm == "linf"
    )
    assert sum(face is not None for _, face in batch.values()) >= 3  # (the batched faces)
    fast = quality_many(grasps, norm, gradient=True)
    monkeypatch.setattr(_driver, "nearest_points", lambda stack, linf: [None] * len(stack))
    slow = quality_many(grasps, norm, gradient=True)  # (the QP, face_of, the exact foot)
    for a, b in zip(fast, slow, strict=True):
        assert a.gradient is not None and b.gradient is not None
        assert a.gradient.status == b.gradient.status
        assert a.gradient.value == pytest.approx(b.gradient.value, rel=1e-12)
        for name in FIELDS:
            np.testing.assert_allclose(
                getattr(a.gradient, name), getattr(b.gradient, name), rtol=1e-8, atol=1e-12
            )


def test_a_miss_touching_the_origin_has_the_distance_programs_verdict(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Seeds whose 0-less set S reaches the origin (to rounding): Wolfe's point there gives the
    verdict of the distance QP's (nondifferentiable, value 0) without solving the QP."""
    from graspopt.methods.gradient import _driver

    grasps = [random_grasp(np.random.default_rng(s), 4, 3, 0.6, 8, tilt=0.3) for s in (76, 276)]
    fast = quality_many(grasps, "l1", gradient=True)
    monkeypatch.setattr(_driver, "nearest_points", lambda stack, linf: [None] * len(stack))
    slow = quality_many(grasps, "l1", gradient=True)
    for a, b in zip(fast, slow, strict=True):
        assert a.force_closure is False and a.gradient is not None and b.gradient is not None
        assert (a.gradient.status, a.gradient.value) == (b.gradient.status, b.gradient.value)
        assert a.gradient.status == "nondifferentiable" and a.gradient.value == 0.0


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_a_miss_at_the_origin_gets_a_status_not_a_numpy_error(norm: str) -> None:
    """Two frictionless contacts at one point pushing against each other: S holds the origin, so
    Wolfe's point is 0 and no face is solved at it (found by the fuzz property below: the batch
    divided by the zero distance and NumPy's eigenvalue solver raised)."""
    grasp = Grasp([[0.0, 0, 0], [0, 0, 0]], [[1.0, 0, 0], [-1, 0, 0]], mu=0.0, edges=3)
    r = quality(grasp, norm, gradient=True)
    assert r.force_closure is False and r.gradient is not None
    assert r.gradient.status in GRADIENT_STATUSES and r.gradient.status != "differentiable"


def test_gradient_is_the_same_from_quality_and_quality_many() -> None:
    grasps = grasps_of("spatial hard", seed=3, count=3)
    batch = quality_many(grasps, "linf", gradient=True)
    for grasp, r in zip(grasps, batch, strict=True):
        one = quality(grasp, "linf", gradient=True)
        assert one.gradient is not None and r.gradient is not None
        assert one.gradient.status == r.gradient.status
        np.testing.assert_allclose(one.gradient.points, r.gradient.points, rtol=1e-12, atol=1e-15)
    assert list(batch.to_frame().columns)[:3] == ["index", "value", "lower"]


def test_coupled_contacts_have_one_derivative() -> None:
    """Q∞'s nearest facet can hold two contacts' whole wrench sets (the direction is the torque
    about the line through them): their forces along that line trade off, so the foot point's
    forces are not unique, yet every split gives the same derivative, and Q is differentiable."""
    found = 0
    for seed in range(200):
        grasp = random_grasp(np.random.default_rng(seed), 4, 3, 0.6, 8, tilt=0.3)
        r = quality(grasp, "linf", gradient=True)
        if r.force_closure is not True or r.gradient is None:
            continue
        scores = primitive_wrenches(grasp) @ r.worst_direction
        if np.sum(np.abs(scores).max(axis=1) <= 1e-9) < 2:  # (not two whole contacts)
            continue
        assert r.gradient.status == "differentiable", r.gradient.reason
        fd = finite_differences(grasp, "linf", STEP, False)
        assert relative_error(r.gradient, fd) <= FINITE_DIFFERENCES.rtol
        found += 1
        if found == 2:
            return
    raise AssertionError("no grasp with two coupled contacts among the seeds")


def test_coupled_faces_of_a_batch_have_face_ofs_derivative() -> None:
    """The batch solves a coupled face (two whole contacts: its forces not unique) on its
    least-norm forces, once ``inert`` shows the trade-off changes no derivative: its derivative is
    that of face_of's forces (an LP's), and a face whose trade-off matters is not taken."""
    from graspopt.core._wrench_derivatives import wrench_functional_derivatives
    from graspopt.methods.gradient import _driver
    from graspopt.methods.gradient._aggregate_faces import aggregate_faces
    from graspopt.methods.gradient._faces import face_of
    from graspopt.methods.gradient._forces import generator_units, pyramid_forces

    grasps = [random_grasp(np.random.default_rng(s), 4, 3, 0.6, 8, tilt=0.3) for s in range(300)]
    grasps = [g for g in grasps if graspopt.force_closure(g)]
    results = list(quality_many(grasps, "linf"))
    coupled = []
    for g, r in zip(grasps, results, strict=True):
        scores = primitive_wrenches(g) @ r.worst_direction
        if np.sum(np.abs(scores).max(axis=1) <= 1e-9) >= 2:
            coupled.append((g, r))
    stack = np.array([primitive_wrenches(g) for g, _ in coupled])
    scales = np.abs(stack).max(axis=(1, 2, 3))
    tols = np.maximum(1e-9 * scales, 2 * np.array([r.gap for _, r in coupled]))
    directions = np.array([r.worst_direction for _, r in coupled])
    values = np.array([r.value for _, r in coupled])
    inert = _driver.inert_among([g for g, _ in coupled], directions)
    found = aggregate_faces(stack, directions, values, tols, True, inert=inert)
    assert not any(aggregate_faces(stack, directions, values, tols, True))  # (no inert: none)
    refused = aggregate_faces(stack, directions, values, tols, True, inert=lambda g, c: False)
    assert not any(refused)
    taken = 0
    for k, face in enumerate(found):
        if face is None:
            continue
        g = coupled[k][0]
        one = face_of(
            stack[k],
            generator_units(g),
            directions[k],
            values[k],
            linf=True,
            with_origin=True,
            tol=tols[k],
            scale=scales[k],
            inert=_driver.inert_for(g, directions[k]),
        )
        assert one is not None and one.unique and face.weights.min() >= 0
        mine = wrench_functional_derivatives(g, directions[k], pyramid_forces(g, face.weights))
        theirs = wrench_functional_derivatives(g, directions[k], pyramid_forces(g, one.weights))
        for name in FIELDS:
            np.testing.assert_allclose(
                getattr(mine, name), getattr(theirs, name), rtol=1e-8, atol=1e-11
            )
        taken += 1
    assert taken >= 2, f"only {taken} of {len(coupled)} coupled faces solved in the batch"


def test_batched_faces_are_those_of_one_grasp_at_a_time() -> None:
    from graspopt.methods.gradient import _driver
    from graspopt.methods.gradient._faces import face_of
    from graspopt.methods.gradient._forces import generator_units, pyramid_forces

    grasps = grasps_of("spatial hard", seed=9, count=12)
    results = list(quality_many(grasps, "l1"))
    wrenches = _driver.stacked_wrenches(grasps)
    fast = _driver.batched_faces(results, grasps, wrenches, linf=False)
    assert fast, "no simplicial face among the grasps"
    for k, face in fast.items():
        r, w = results[k], wrenches[k]
        assert w is not None
        scale = float(np.abs(w).max())
        one = face_of(
            w,
            generator_units(grasps[k]),
            r.worst_direction,
            r.value,
            linf=False,
            with_origin=True,
            tol=max(1e-9 * scale, 2 * r.gap),
            scale=scale,
        )
        assert one is not None and one.unique and face.unique
        if np.count_nonzero(one.weights) == w.shape[-1]:  # (a simplex: unique weights)
            np.testing.assert_allclose(face.weights, one.weights, atol=1e-10)
            assert face.radius == pytest.approx(one.radius, rel=1e-9)
        else:  # (a whole pyramid base: unique forces; see the next test)
            mine = pyramid_forces(grasps[k], face.weights)
            theirs = pyramid_forces(grasps[k], one.weights)
            np.testing.assert_allclose(mine.normal, theirs.normal, atol=1e-10)
            np.testing.assert_allclose(mine.tangential, theirs.tangential, atol=1e-10)


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_faces_on_aggregates_are_those_of_one_grasp_at_a_time(norm: str) -> None:
    """A face that holds a whole pyramid base, solved on the contacts' aggregate forces, has the
    forces, gap and status of face_of's; its positive weights rebuild the foot point, and its
    inner radius is one: the points at that distance from the foot in the facet are in the face."""
    from scipy.optimize import nnls

    from graspopt.methods.gradient._aggregate_faces import aggregate_faces
    from graspopt.methods.gradient._faces import face_of, inner_radius
    from graspopt.methods.gradient._forces import generator_units, pyramid_forces

    linf = norm == "linf"
    grasps = [random_grasp(np.random.default_rng(s), 4, 3, 0.6, 8, tilt=0.3) for s in range(40)]
    grasps = [g for g in grasps if graspopt.force_closure(g)][:16]
    results = list(quality_many(grasps, norm))
    stack = np.array([primitive_wrenches(g) for g in grasps])
    scales = np.abs(stack).max(axis=(1, 2, 3))
    tols = np.maximum(1e-9 * scales, 2 * np.array([r.gap for r in results]))
    directions = np.array([r.worst_direction for r in results])
    values = np.array([r.value for r in results])
    found = aggregate_faces(stack, directions, values, tols, linf)
    rng = np.random.default_rng(0)
    whole = 0
    for k, face in enumerate(found):
        if face is None:
            continue
        w, a, q = stack[k], directions[k], values[k]
        one = face_of(
            w,
            generator_units(grasps[k]),
            a,
            q,
            linf=linf,
            with_origin=True,
            tol=tols[k],
            scale=scales[k],
        )
        assert one is not None and one.unique and face.unique
        mine, theirs = (
            pyramid_forces(grasps[k], face.weights),
            pyramid_forces(grasps[k], one.weights),
        )
        np.testing.assert_allclose(mine.normal, theirs.normal, atol=1e-10)
        np.testing.assert_allclose(mine.tangential, theirs.tangential, atol=1e-10)
        assert face.gap == pytest.approx(one.gap, rel=1e-12)
        assert face.weights.min() >= 0
        np.testing.assert_allclose(np.einsum("ij,ijp->p", face.weights, w), q * a, atol=1e-9)
        scores = w @ a
        top = np.maximum(scores.max(axis=1), 0) if linf else np.full(4, scores.max())
        chosen = scores >= top[:, None] - tols[k]
        origins = top <= tols[k]
        contacts, generators = np.nonzero(chosen)  # (the radius by face_of's own formula)
        holes = np.flatnonzero(origins)
        columns = np.hstack([w[contacts, generators].T, np.zeros((w.shape[-1], holes.size))])
        shares = np.concatenate(
            [face.weights[contacts, generators], 1 - face.weights[holes].sum(1)]
        )
        groups = np.concatenate([contacts, holes]) if linf else np.zeros(shares.size, dtype=int)
        assert face.radius == pytest.approx(
            inner_radius(columns, shares, groups, w.shape[-1]), rel=1e-9
        )
        whole += int(np.any(chosen.sum(axis=1) == w.shape[1]))
        for _ in range(16):  # (a point of the facet at the inner radius: in the face)
            v = rng.normal(size=a.size)
            v -= (v @ a) * a
            x = q * a + 0.999 * face.radius * v / np.linalg.norm(v)
            assert in_face(w, chosen, origins, x, linf, nnls), (k, face.radius)
    assert whole >= 3, "too few faces with a whole pyramid base among the seeds"


def in_face(
    w: np.ndarray, chosen: np.ndarray, origins: np.ndarray, x: np.ndarray, linf: bool, nnls: Any
) -> bool:
    """Whether x is a combination of the face's candidates with its group sums (NNLS)."""
    n = w.shape[0]
    cols, sums = [], []
    for i, j in zip(*np.nonzero(chosen), strict=True):
        cols.append(w[i, j])
        sums.append(np.eye(n)[i] if linf else np.ones(1))
    if linf:  # (a contact's origin, where it is a candidate: a zero wrench in its group)
        for i in np.flatnonzero(origins):
            cols.append(np.zeros(w.shape[-1]))
            sums.append(np.eye(n)[i])
    A = np.vstack([np.array(cols).T, 1e3 * np.array(sums).T])
    b = np.concatenate([x, 1e3 * np.ones(n if linf else 1)])
    _, residual = nnls(A, b)
    return bool(residual <= 1e-9 * max(1.0, float(np.abs(w).max())))


# -- the planar antipodal pair, by hand -------------------------------------------------------


def antipodal_derivatives(norm: str, mu: float, s: float) -> tuple[float, float]:
    r"""dQ/dμ and dQ/ds of the closed forms, differentiated by hand.

    With :math:`D = 1 + s^2 + c^2\mu^2 s^2` (c = 1 for Q1, 2 for Q∞) and
    :math:`Q = c\mu s/\sqrt D`:

    .. math:: \frac{\partial Q}{\partial\mu} = \frac{c s (1 + s^2)}{D^{3/2}}, \qquad
              \frac{\partial Q}{\partial s} = \frac{c\mu}{D^{3/2}}.
    """
    c = 1.0 if norm == "l1" else 2.0
    D = 1.0 + s**2 + c**2 * mu**2 * s**2
    return c * s * (1 + s**2) / D**1.5, c * mu / D**1.5


@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize(
    ("mu", "radius", "lam"), [(0.5, 1.0, 1.0), (0.3, 2.0, 0.5), (1.2, 0.7, 3.0)]
)
def test_antipodal_pair_against_its_closed_form(
    norm: str, mu: float, radius: float, lam: float
) -> None:
    """Its nearest facets tie (the wrench set is symmetric): every subgradient found has the
    hand-derived derivative along the symmetric changes (both frictions, both contacts outwards),
    along which Q is differentiable."""
    grasp = antipodal_grasp(mu, radius, lam)
    s = math.sqrt(lam) * radius
    closed = antipodal_q1 if norm == "l1" else antipodal_qinf
    r = quality(grasp, norm, gradient=True)
    g = r.gradient
    assert g is not None
    HAND_DERIVED.assert_close(g.value, closed(mu, s), "Q")
    assert g.status == "nondifferentiable"
    assert len(g.subgradients) >= 2
    if norm == "l1":
        assert g.complete and len(g.subgradients) == 4  # (the tetrahedron's four faces)
    d_mu, d_s = antipodal_derivatives(norm, mu, s)
    outwards = np.array([[1.0, 0.0], [-1.0, 0.0]])
    for piece in g.subgradients:
        HAND_DERIVED.assert_close(piece.dot(mu=np.ones(2)), d_mu, "dQ/dmu")
        HAND_DERIVED.assert_close(piece.dot(points=outwards), math.sqrt(lam) * d_s, "dQ/dR")


def test_antipodal_pair_is_not_differentiable_across_its_ties() -> None:
    """The status is right to refuse: one-sided differences in a contact's friction disagree."""
    grasp = antipodal_grasp(0.5, 1.0, 1.0)
    q = quality(grasp, "l1", tol=0.0).value
    h = 1e-6
    up = (quality(grasp.replace(mu=[0.5 + h, 0.5]), "l1", tol=0.0).value - q) / h
    down = (q - quality(grasp.replace(mu=[0.5 - h, 0.5]), "l1", tol=0.0).value) / h
    assert abs(up - down) > 1e-3
    pieces = quality(grasp, "l1", gradient=True).gradient
    assert pieces is not None
    slopes = sorted(p.mu[0] for p in pieces.subgradients)
    assert slopes[0] == pytest.approx(min(up, down), abs=1e-5)
    assert slopes[-1] == pytest.approx(max(up, down), abs=1e-5)


def test_a_symmetric_spatial_grasp_lists_all_its_nearest_facets() -> None:
    """The sphere tetrahedron (tangents given, so no frame switch): Q1 is a minimum of the
    pieces of its tied facets, so a one-sided slope along any direction is the least (forward)
    or the greatest (backward) of the subgradients' slopes: the list is complete."""
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
    tangents = np.cross(v, [0.0, 0.0, 1.0])
    grasp = Grasp(v, -v, 0.5, edges=6, tangent=tangents, lam=1.0)
    g = quality(grasp, "l1", gradient=True).gradient
    assert g is not None and g.status == "nondifferentiable" and g.complete
    assert len(g.subgradients) >= 2
    rng = np.random.default_rng(4)
    q0 = quality(grasp, "l1", tol=0.0).value
    h = 1e-7
    for _ in range(3):
        dp = rng.normal(size=(4, 3))

        def moved(t: float, dp: np.ndarray = dp) -> float:
            return quality(grasp.replace(points=grasp.points + t * dp), "l1", tol=0.0).value

        slopes = [piece.dot(points=dp) for piece in g.subgradients]
        forward, backward = (moved(h) - q0) / h, (q0 - moved(-h)) / h
        size = max(abs(x) for x in slopes)
        assert forward == pytest.approx(min(slopes), abs=1e-5 * size)
        assert backward == pytest.approx(max(slopes), abs=1e-5 * size)


# -- an exact rational hull ---------------------------------------------------------------------


def rational_wrenches(
    points: list[tuple[Fraction, ...]],
    normals: list[tuple[Fraction | int, ...]],
    mu: list[Fraction],
) -> list[list[tuple[Fraction, ...]]]:
    """Planar primitive wrenches over the rationals (lam = 1), from their definition."""
    out = []
    for (px, py), (nx, ny), m in zip(points, normals, mu, strict=True):
        tx, ty = -ny, nx
        row = []
        for sign in (1, -1):
            fx, fy = nx + sign * m * tx, ny + sign * m * ty
            row.append((Fraction(fx), Fraction(fy), px * fy - py * fx))
        out.append(row)
    return out


def exact_facets(points: list[tuple[Fraction, ...]]) -> list[tuple[Fraction, tuple[Fraction, ...]]]:
    """Every facet plane a'.x = 1 of the hull of ``points`` (3-D, origin inside), exactly.

    Brute force: each triple's plane, kept when no point lies beyond it. The squared distance
    from the origin is 1/|a'|^2.
    """
    facets = {}
    for tri in combinations(points, 3):
        A = [list(p) for p in tri]
        a = solve3(A, [Fraction(1)] * 3)
        if a is None:
            continue
        if all(sum(ai * xi for ai, xi in zip(a, x, strict=True)) <= 1 for x in points):
            facets[a] = 1 / sum(ai * ai for ai in a)
    return [(d2, a) for a, d2 in facets.items()]


def solve3(A: list[list[Fraction]], b: list[Fraction]) -> tuple[Fraction, ...] | None:
    """Cramer's rule over the rationals (None when singular)."""

    def det(M: list[list[Fraction]]) -> Fraction:
        return (
            M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1])
            - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
            + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])
        )

    d = det(A)
    if d == 0:
        return None
    out = []
    for k in range(3):
        M = [row[:] for row in A]
        for i in range(3):
            M[i][k] = b[i]
        out.append(det(M) / d)
    return tuple(out)


RATIONAL_GRASPS = {
    "three contacts": (
        [(Fraction(1), Fraction(0)), (Fraction(-1), Fraction(1, 2)), (Fraction(0), Fraction(-1))],
        [(-1, 0), (1, 0), (0, 1)],
        [Fraction(1, 2), Fraction(1, 3), Fraction(2, 5)],
    ),
    "skew triangle": (
        [(Fraction(2), Fraction(0)), (Fraction(-1), Fraction(1)), (Fraction(0), Fraction(-2))],
        [(-1, 0), (0, -1), (0, 1)],
        [Fraction(3, 4), Fraction(1, 2), Fraction(3, 5)],
    ),
    "pythagorean normal": (
        [(Fraction(1), Fraction(1)), (Fraction(-1), Fraction(0)), (Fraction(1, 2), Fraction(-1))],
        [(Fraction(-4, 5), Fraction(-3, 5)), (1, 0), (0, 1)],
        [Fraction(1, 2), Fraction(1, 4), Fraction(3, 4)],
    ),
    "antipodal pair": (
        [(Fraction(1), Fraction(0)), (Fraction(-1), Fraction(0))],
        [(-1, 0), (1, 0)],
        [Fraction(1, 2), Fraction(1, 2)],
    ),
}


@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("name", list(RATIONAL_GRASPS))
def test_against_the_exact_rational_hull(name: str, norm: str) -> None:
    """The nearest facets of the exact hull decide the status; a unique one's foot point
    :math:`Q^2 a'` and barycentric weights are the derivative's direction and weights."""
    pts, nrm, mu = RATIONAL_GRASPS[name]
    W = rational_wrenches(pts, nrm, mu)
    zero = (Fraction(0),) * 3
    if norm == "l1":
        cloud = [zero] + [w for row in W for w in row]
    else:
        cloud = [
            tuple(sum(c[k] for c in choice) for k in range(3))
            for choice in product(*[[zero, *row] for row in W])
        ]
    facets = exact_facets(list(set(cloud)))  # (every one of these grasps is force closure)
    nearest = min(d2 for d2, _ in facets)
    ties = [a for d2, a in facets if d2 == nearest]
    grasp = Grasp(
        [[float(c) for c in p] for p in pts],
        [list(n) for n in nrm],
        [float(m) for m in mu],
        lam=1.0,
    )
    r = quality(grasp, norm, gradient=True)
    g = r.gradient
    assert g is not None
    RATIONAL.assert_close(g.value**2, float(nearest), "Q^2")
    if len(ties) > 1:
        assert g.status == "nondifferentiable"
        if g.complete:
            assert len(g.subgradients) >= len(ties)
        return
    (a,) = ties
    foot = [nearest * ai for ai in a]  # (Q a = Q^2 a', exactly)
    on = [x for x in set(cloud) if sum(ai * xi for ai, xi in zip(a, x, strict=True)) == 1]
    if norm == "l1":  # (three vertices: a simplex; more: two whole contacts, by accident)
        assert g.status == ("differentiable" if len(on) == 3 else "nondifferentiable")
    else:  # (a sum of segments is a parallelogram for any contacts: differentiable)
        assert g.status == "differentiable"
    np.testing.assert_allclose(g.value * g.direction, [float(f) for f in foot], atol=1e-12)
    if norm == "l1" and len(on) == 3:  # the weights of the three vertices, exactly
        lam = solve3([[x[k] for x in on] for k in range(3)], foot)
        assert lam is not None and min(lam) > 0
        wrenches = primitive_wrenches(grasp)
        for x, weight in zip(on, lam, strict=True):
            i, j = next((i, j) for i, row in enumerate(W) for j, w in enumerate(row) if w == x)
            RATIONAL.assert_close(g.weights[i, j], float(weight), f"weight of w[{i}, {j}]")
            np.testing.assert_allclose(wrenches[i, j], [float(c) for c in x], atol=1e-15)


# -- the status never claims too much --------------------------------------------------------


@pytest.mark.fuzz
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 4),
    dim=st.sampled_from([2, 3]),
    norm=st.sampled_from(["l1", "linf"]),
    symmetric=st.booleans(),
)
def test_differentiable_means_one_sided_differences_agree(
    seed: int, n: int, dim: int, norm: str, symmetric: bool
) -> None:
    """Where the status says differentiable, forward and backward differences along a random
    direction close in on each other as the step shrinks (at a kink they stay apart) and their
    mean is the gradient's slope; symmetric grasps (ties) included."""
    rng = np.random.default_rng(seed)
    if symmetric:
        angles = 2 * np.pi * np.arange(n) / n
        base = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        pts = base if dim == 2 else np.hstack([base, np.zeros((n, 1))])
        grasp = Grasp(
            pts,
            -pts,
            0.5,
            lam=1.0,
            edges=4,
            **({} if dim == 2 else {"tangent": np.tile([0, 0, 1.0], (n, 1))}),
        )
    else:
        extra = {} if dim == 2 else {"tangent": rng.normal(size=(n, 3))}
        grasp = random_grasp(rng, n, dim, (0.2, 0.9), 5, tilt=0.5, **extra)
    r = quality(grasp, norm, gradient=True)
    g = r.gradient
    assert g is not None
    note(f"{r} {g} {g.reason}")
    if g.status != "differentiable":
        return
    dp, dn, dm = (
        rng.normal(size=grasp.points.shape),
        rng.normal(size=grasp.points.shape),
        rng.normal(size=n),
    )
    h = 1e-5
    q0 = quality(grasp, norm, tol=0.0, signed=True).value

    def moved(t: float) -> float:
        return quality(
            grasp.replace(
                points=grasp.points + t * dp,
                normals=grasp.normals + t * dn,
                mu=np.maximum(grasp.mu + t * dm, 0.0),
            ),
            norm,
            tol=0.0,
            signed=True,
        ).value

    gaps, central = [], 0.0
    for step in (h, h / 10):  # (a kink keeps the one-sided slopes apart; curvature, by O(h))
        forward, backward = (moved(step) - q0) / step, (q0 - moved(-step)) / step
        gaps.append(abs(forward - backward))
        central = 0.5 * (forward + backward)
    tangent = dn - np.einsum("id,id->i", dn, grasp.normals)[:, None] * grasp.normals
    slope = g.dot(points=dp, normals=tangent, mu=dm)
    size = max(abs(slope), float(np.abs(g.points).max()), 1e-12)
    assert gaps[1] <= 0.2 * gaps[0] + 1e-6 * size, (gaps, slope)
    assert abs(central - slope) <= 1e-4 * size, (central, slope)


@pytest.mark.fuzz
@pytest.mark.filterwarnings("ignore::graspopt.UnitsWarning")
@given(args=grasp_arguments(hostile=False), norm=st.sampled_from(["l1", "linf"]))
def test_gradients_of_any_grasp_return_or_raise_a_graspopt_error(
    args: dict[str, Any], norm: str
) -> None:
    """Extreme but valid grasps (degenerate, frictionless, huge or tiny): the derivative comes
    back with a status, or a graspopt error is raised; nothing else escapes, and a
    differentiable one has finite arrays."""
    try:
        grasp = Grasp(**args)
    except graspopt.GraspOptError:
        return
    wrenches = primitive_wrenches(grasp)
    if not np.all(np.isfinite(wrenches)) or np.max(np.abs(wrenches), initial=0.0) > 1e100:
        return  # (the methods' scale-free numerics are fuzzed in test_fuzz.py)
    try:
        r = quality(grasp, norm, gradient=True, time_limit=2.0)
    except graspopt.GraspOptError:
        return
    g = r.gradient
    assert g is not None and g.status in GRADIENT_STATUSES, r
    note(f"{r} {g} {g.reason}")
    if g.status == "differentiable":
        assert all(np.all(np.isfinite(getattr(g, k))) for k in FIELDS)
        for piece in g.subgradients:
            assert np.all(np.isfinite(piece.points))


@pytest.mark.fuzz
@pytest.mark.filterwarnings("ignore::graspopt.UnitsWarning")
@given(args=grasp_arguments(hostile=False), linf=st.booleans())
def test_wolfe_never_claims_a_distance_the_qp_refutes(args: dict[str, Any], linf: bool) -> None:
    """Extreme but valid pyramid grasps: Wolfe's nearest point of S is a point of S (its weights
    rebuild it), and its certified bracket overlaps the distance QP's; or it gives none."""
    from graspopt.programs._nearest_wrench import closure_distance
    from graspopt.programs._wolfe import nearest_point

    try:
        grasp = Grasp(**args)
    except graspopt.GraspOptError:
        return
    if not grasp.is_polyhedral:
        return
    w = primitive_wrenches(grasp)
    scale = float(np.max(np.abs(w), initial=0.0))
    if not np.all(np.isfinite(w)) or not 1e-100 < scale < 1e100:
        return
    found = nearest_point(w, linf)
    if found is None:
        return
    note(f"{found.distance} {found.lower}")
    assert found.weights.min() >= 0
    sums = found.weights.sum(axis=1) if linf else found.weights.sum()
    np.testing.assert_allclose(sums, 1.0, rtol=1e-9)
    rebuilt = np.einsum("ij,ijp->p", found.weights, w)
    np.testing.assert_allclose(rebuilt, found.point, atol=1e-9 * scale)
    try:
        qp = closure_distance(grasp, "linf" if linf else "l1")
    except graspopt.GraspOptError:
        return
    event("compared with the distance QP")
    slack = 1e-8 * scale
    assert found.lower <= qp.distance + slack and qp.lower <= found.distance + slack, qp


@pytest.mark.fuzz
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 5),
    edges=st.integers(3, 8),
    mu=st.floats(0.05, 1.5),
    linf=st.booleans(),
)
def test_batched_faces_agree_with_face_of(
    seed: int, n: int, edges: int, mu: float, linf: bool
) -> None:
    """Random spatial pyramid grasps: a face the batch solves is one face_of calls unique, with its
    gap and a derivative equal to that of face_of's weights."""
    from graspopt.core._wrench_derivatives import wrench_functional_derivatives
    from graspopt.methods.gradient import _driver
    from graspopt.methods.gradient._faces import face_of
    from graspopt.methods.gradient._forces import generator_units, pyramid_forces

    grasp = random_grasp(np.random.default_rng(seed), n, 3, mu, edges, tilt=0.3)
    r = quality(grasp, "linf" if linf else "l1")
    if not (r.force_closure and r.status == "optimal"):
        return
    w = primitive_wrenches(grasp)
    faces = _driver.batched_faces([r], [grasp], [w], linf)
    if not faces:
        return
    face = faces[0]
    scale = float(np.abs(w).max())
    one = face_of(
        w,
        generator_units(grasp),
        r.worst_direction,
        r.value,
        linf=linf,
        with_origin=True,
        tol=max(1e-9 * scale, 2 * r.gap),
        scale=scale,
        inert=_driver.inert_for(grasp, r.worst_direction),
    )
    note(f"{r} {face} {one}")
    event("a batched face compared")
    assert one is not None and one.unique and face.unique
    assert face.gap == pytest.approx(one.gap, rel=1e-9, abs=1e-12 * scale)
    a = wrench_functional_derivatives(grasp, r.worst_direction, pyramid_forces(grasp, face.weights))
    b = wrench_functional_derivatives(grasp, r.worst_direction, pyramid_forces(grasp, one.weights))
    for name in FIELDS:
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-7, atol=1e-10)


@pytest.mark.fuzz
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 5),
    edges=st.integers(3, 8),
    mu=st.floats(0.05, 1.5),
    linf=st.booleans(),
)
def test_a_batched_miss_has_the_distance_programs_derivative(
    seed: int, n: int, edges: int, mu: float, linf: bool
) -> None:
    """Random spatial pyramid misses: Wolfe's point and the batch's face give the status, the
    signed value and the derivative of the distance QP, face_of and the exact foot."""
    from graspopt.core import as_force_set
    from graspopt.methods.gradient import _driver

    grasp = random_grasp(np.random.default_rng(seed), n, 3, mu, edges, tilt=0.3)
    norm = "linf" if linf else "l1"
    r = quality(grasp, norm)
    if r.force_closure is not False:
        return
    w = primitive_wrenches(grasp)
    point, face = _driver.batched_misses([r], [grasp], [w], linf).get(0, (None, None))
    if point is None or face is None:
        return
    force_set = as_force_set(norm)
    fast = _driver.start(r, grasp, force_set, linf, w, face, point)
    slow = _driver.start(r, grasp, force_set, linf, w)  # (the QP: no point given)
    assert fast is not None and slow is not None
    note(f"{r} {fast.status} {slow.status} {fast.value} {slow.value}")
    event("a batched miss compared")
    assert fast.status == slow.status
    assert fast.value == pytest.approx(slow.value, rel=1e-9, abs=1e-12)
    a, b = _driver.finished(fast), _driver.finished(slow)
    for name in FIELDS:
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-6, atol=1e-9)


# -- arguments ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"gradient": "yes"}, "gradient must be True or False"),
        ({"gradient": True, "method": "hull"}, "method='exact'"),
        ({"gradient": True, "norm": graspopt.Weighted([1.0, 2.0])}, "'l1' and 'linf'"),
        ({"gradient": True, "solver": "osqp"}, "leave solver= unset"),
    ],
)
def test_bad_gradient_requests_are_refused(options: dict[str, Any], message: str) -> None:
    grasp = antipodal_grasp(0.5, 1.0, 1.0)
    norm = options.pop("norm", "l1")
    with pytest.raises(InvalidGraspError, match=message):
        quality(grasp, norm, **options)
    with pytest.raises(InvalidGraspError, match=message):
        quality_many([grasp], norm, **options)


def test_a_remembered_request_does_not_answer_one_of_another_type() -> None:
    """Requests are remembered by value: ``signed=1`` equals ``signed=True`` as a key, and was
    answered by it without its check."""
    grasp = antipodal_grasp(0.5, 1.0, 1.0)
    for name in ("signed", "gradient"):
        quality_many([grasp], **{name: True})  # (remembered)
        with pytest.raises(InvalidGraspError, match="must be True or False"):
            quality_many([grasp], **{name: 1})


def test_no_gradient_unless_asked() -> None:
    r = quality(antipodal_grasp(0.5, 1.0, 1.0), "l1")
    assert r.gradient is None
