"""μ*, the least friction of force closure: the closed form stable for every pair of normals, and
every μ* certified by the verdicts on either side of it (issue 21)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspopt import Grasp, quality
from graspopt.examples import random_grasp
from graspopt.mesh import ParallelJawGripper, load_object, sample_grasps
from graspopt.mesh import _critical_friction as critical_friction
from graspopt.mesh._closing import close_jaws
from graspopt.mesh._contact_models import mesh_grasps
from graspopt.mesh._critical_friction import (
    MU_MAX,
    bisection_mu_stars,
    certified_closure,
    certified_miss,
    program_mu_star,
    soft_pair_mu_star,
)
from graspopt.mesh._raycast import RayCaster
from graspopt.programs._friction_margin import FrictionMargin
from tolerances import MU_STAR_BRACKET

MESHES = Path(__file__).resolve().parents[1] / "examples" / "meshes"

TORSION = 0.005
"""The soft fingers' torsional friction (m) of these pairs."""

NEAR_PARALLEL_LIPSCHITZ = 100.0
r"""Two soft fingers whose normals tilt by :math:`\theta` from antiparallel have a μ* within
:math:`100\,\theta` (relative) of the antiparallel pair's: the feasible arc of force directions
narrows like :math:`\gamma\theta / L` (measured constant: 17)."""


def tilted_pairs(seed: int, count: int, tilts: np.ndarray) -> tuple[np.ndarray, ...]:
    """``count`` random soft pairs, each with its normals antiparallel and then tilted by each
    of ``tilts``: points (count, 2, 3), normals (count, len(tilts) + 1, 2, 3), tilt 0 first."""
    rng = np.random.default_rng(seed)
    points = np.zeros((count, 2, 3))
    normals = np.zeros((count, len(tilts) + 1, 2, 3))
    for k in range(count):
        e = rng.normal(size=3)
        e /= np.linalg.norm(e)
        points[k, 1] = rng.uniform(0.02, 0.08) * e
        q = rng.normal(size=3)
        q -= (q @ e) * e
        n1 = np.cos(a := rng.uniform(0.05, 0.6)) * e + np.sin(a) * q / np.linalg.norm(q)
        normals[k, :, 0] = n1
        normals[k, 0, 1] = -n1
        for j, t in enumerate(tilts, start=1):
            r = rng.normal(size=3)
            r -= (r @ n1) * n1
            normals[k, j, 1] = -(np.cos(t) * n1 + np.sin(t) * r / np.linalg.norm(r))
    return points, normals


TILTS = 10.0 ** -np.arange(4, 14, dtype=float)


def test_the_closed_form_is_continuous_as_the_normals_turn_antiparallel() -> None:
    points, normals = tilted_pairs(7, 30, TILTS)
    for k in range(len(points)):
        pts = np.repeat(points[k][None], len(TILTS) + 1, axis=0)
        mu, solved = soft_pair_mu_star(pts, normals[k], np.full((len(pts), 2), TORSION))
        assert solved.all() and np.isfinite(mu).all(), (k, mu)
        drift = np.abs(mu[1:] - mu[0]) / mu[0]
        assert np.all(drift <= NEAR_PARALLEL_LIPSCHITZ * TILTS), (k, drift / TILTS)


def test_the_closed_form_lies_in_the_certified_bracket_of_near_parallel_normals() -> None:
    points, normals = tilted_pairs(8, 3, np.array([1e-11, 1e-8, 1e-6]))
    cases = [(k, j) for k in range(3) for j in (1, 2, 3)][::2]
    pts = np.stack([points[k] for k, _ in cases])
    nrm = np.stack([normals[k, j] for k, j in cases])
    mu, _ = soft_pair_mu_star(pts, nrm, np.full((len(cases), 2), TORSION))
    grasps = [
        Grasp(p, n, 0.5, contact="soft", torsion=TORSION, cone="exact", lam=1.0)
        for p, n in zip(pts, nrm, strict=True)
    ]
    lower, upper = bisection_mu_stars(grasps)
    assert np.all(lower <= mu * (1 + 1e-12)) and np.all(mu <= upper * (1 + 1e-12)), (mu, lower)


def test_unnormalised_normals_give_the_same_mu_star() -> None:
    points, normals = tilted_pairs(9, 5, np.array([1e-3]))
    tor = np.full((5, 2), TORSION)
    unit, _ = soft_pair_mu_star(points, normals[:, 1], tor)
    scaled, _ = soft_pair_mu_star(points, normals[:, 1] * np.array([3.0, 1e-3])[:, None], tor)
    np.testing.assert_allclose(scaled, unit, rtol=1e-12)


@pytest.mark.parametrize("tilt", [0.0, 1e-13, 1e-9])
def test_a_line_square_to_both_normals(tilt: float) -> None:
    """Antiparallel normals square to the line can only squeeze along it: no friction closes
    them. Tilted, the plane of the normals is square to the line and the closed form does not
    apply (the bisection decides)."""
    n1 = np.array([1.0, 0.0, 0.0])
    n2 = -np.array([np.cos(tilt), np.sin(tilt), 0.0])
    pts = np.array([[[0, 0, 0], [0, 0, 0.05]]])  # the line along z
    mu, solved = soft_pair_mu_star(pts, np.array([[n1, n2]]), np.array([[TORSION, TORSION]]))
    if tilt <= 1e-12:  # (the parallel branch)
        assert solved[0] and mu[0] == np.inf
    else:
        assert not solved[0] and np.isnan(mu[0])


# -- the program and its certificates ------------------------------------------------------------


def face_contact_grasps() -> list[Grasp]:
    """Grasps with pads lying flush on flat regions of a machined part (4 to 6 contacts)."""
    obj = load_object(MESHES / "angle_block.STL", scale=0.05)  # (a 7 cm part)
    sample = sample_grasps(obj, ParallelJawGripper(), 40, seed=7)
    caster = RayCaster(obj.vertices, obj.faces)
    jaws = close_jaws(obj, caster, sample.poses.centers, sample.poses.axes, 0.085)
    items = [m for m in mesh_grasps(obj, jaws, sample.poses.frames(), ParallelJawGripper()) if m]
    faces = {m.grasp.points.tobytes(): m.grasp for m in items if not m.is_soft_pair}
    return list(faces.values())[:6]


def random_grasps() -> list[Grasp]:
    """Pyramids, exact cones and soft fingers of 3 and 4 contacts, and planar grasps."""
    rng = np.random.default_rng(31)
    out = [random_grasp(rng, n, dim=3, edges=8, mu=0.5) for n in (3, 4, 4)]
    out += [g.replace(cone="exact") for g in out[:2]]
    out += [out[1].replace(contact="soft", torsion=0.05)]
    out += [random_grasp(rng, 3, dim=2, mu=0.5) for _ in range(2)]
    return out


@pytest.fixture(scope="module")
def faces() -> list[Grasp]:
    return face_contact_grasps()


def assert_certified(grasp: Grasp, lower: float, upper: float) -> None:
    """The exact method agrees with the bracket: not force closure at lower, force closure at
    upper (where they are finite and the verdict is asked about a friction)."""
    assert 0 <= lower <= upper
    if np.isfinite(upper):
        assert quality(grasp.replace(mu=upper), "l1", tol=0.5).force_closure is True
    if lower > 0 or upper > 0:
        assert quality(grasp.replace(mu=lower), "l1", tol=0.5).force_closure is not True


def test_face_contacts_get_a_narrow_certified_bracket(faces: list[Grasp]) -> None:
    assert len(faces) >= 3
    for g in faces:
        bracket = program_mu_star(g)
        assert bracket is not None
        lower, upper = bracket
        assert_certified(g, lower, upper)
        assert upper - lower <= MU_STAR_BRACKET * upper


@pytest.mark.parametrize("k", range(8))
def test_the_program_agrees_with_the_bisection(k: int) -> None:
    g = random_grasps()[k]
    bracket = program_mu_star(g)
    assert bracket is not None, g
    (lo,), (hi,) = bisection_mu_stars([g])
    lower, upper = bracket
    assert_certified(g, lower, upper)
    assert lower <= hi * (1 + 1e-12) and lo <= upper * (1 + 1e-12)  # (the brackets overlap)


def test_a_grasp_that_no_friction_closes_is_infinite() -> None:
    pair = Grasp([[0, 0, -1], [0, 0, 1]], [[0, 0, 1], [0, 0, -1]], 0.5, lam=1.0)
    assert program_mu_star(pair) == (MU_MAX, np.inf)  # (hard fingers cannot resist the twist)


def test_pads_that_any_friction_closes_have_mu_star_zero() -> None:
    x = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]]) * 0.01
    points = np.vstack(
        [np.column_stack([np.full(4, -0.02), x]), np.column_stack([np.full(4, 0.02), x])]
    )
    normals = np.repeat([[1.0, 0, 0], [-1.0, 0, 0]], 4, axis=0)
    pads = Grasp(points, normals, 0.5, cone="exact", lam=1.0)
    bracket = program_mu_star(pads)
    assert bracket is not None and bracket[0] == 0.0 and bracket[1] < 1e-6
    assert_certified(pads, *bracket)


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.45, 0.6, 1.0])
def test_the_certificates_never_contradict_the_exact_verdict(faces: list[Grasp], mu: float) -> None:
    for g in [*faces[:3], *random_grasps()]:
        margin = FrictionMargin(g)
        verdict = quality(g.replace(mu=mu), "l1", tol=0.5).force_closure
        if certified_miss(g, margin, mu):
            assert verdict is not True, (g, mu)
        if certified_closure(g, mu):
            assert verdict is not False, (g, mu)


def test_labels_take_the_program_for_face_contacts(faces: list[Grasp], monkeypatch: Any) -> None:
    def refuse(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("the bisection was asked")

    monkeypatch.setattr(critical_friction, "bisection_mu_stars", refuse)
    lower, upper = critical_friction.mu_star_brackets(faces[:2])
    assert np.all(lower <= upper) and np.all(upper > 0)
