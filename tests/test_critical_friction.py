"""μ*, the least friction of force closure: the closed form stable for every pair of normals, and
every μ* certified by the verdicts on either side of it (issue 21)."""

from __future__ import annotations

import numpy as np
import pytest

from graspopt import Grasp
from graspopt.mesh._critical_friction import bisection_mu_stars, soft_pair_mu_star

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
