"""Built-in example grasps, used by ``graspopt demo``, the tests and the notebooks."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .core._arrays import bounded_repr
from .core._grasp import Grasp, characteristic_length, torque_weight
from .errors import InvalidGraspError


def paper_triangle(mu: float = 0.4) -> Grasp:
    """The paper's Figure 1: a triangle held by three point contacts, one on each side.

    The triangle has vertices (0, 0), (4, 0), (1, 3); the contacts sit at parameters 0.5, 0.3 and
    0.6 along its sides, normals point inwards, torques are taken about the centroid and
    λ = 1/ρ² with ρ the largest centroid-to-vertex distance.
    """
    verts = np.array([[0.0, 0.0], [4.0, 0.0], [1.0, 3.0]])
    centroid = verts.mean(axis=0)
    points, normals = [], []
    for k, t in enumerate((0.5, 0.3, 0.6)):
        a, b = verts[k], verts[(k + 1) % 3]
        edge = b - a
        points.append(a + t * edge)
        normals.append(np.array([-edge[1], edge[0]]))  # counter-clockwise polygon: left is inside
    lam = torque_weight(characteristic_length(verts, centroid))
    return Grasp(points, normals, mu, lam=lam, center=centroid)


def sphere_tetrahedron(mu: float = 0.5, edges: int = 8) -> Grasp:
    """Four contacts on the unit sphere at the vertices of a regular tetrahedron, normals inwards."""
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float) / np.sqrt(3)
    return Grasp(v, -v, mu, edges=edges)


def antipodal_pair(mu: float = 0.5, radius: float = 1.0, lam: float = 1.0) -> Grasp:
    """Two planar contacts at (±radius, 0) pushing towards each other."""
    return Grasp([[radius, 0.0], [-radius, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], mu, lam=lam)


def box_pinch(mu: float = 0.5, edges: int = 8) -> Grasp:
    """A parallel-jaw pinch of a unit cube: two square face contacts (eight vertex contacts)."""
    corners = np.array([[-0.5, 0.5, 0.5], [-0.5, -0.5, 0.5], [-0.5, -0.5, -0.5], [-0.5, 0.5, -0.5]])
    points = np.vstack([corners, corners * [-1, 1, 1]])
    normals = np.repeat([[1.0, 0, 0], [-1.0, 0, 0]], 4, axis=0)
    return Grasp(points, normals, mu, edges=edges, lam="auto")


EXAMPLES: dict[str, Callable[[], Grasp]] = {
    "paper-triangle": paper_triangle,
    "sphere-tetrahedron": sphere_tetrahedron,
    "antipodal-pair": antipodal_pair,
    "box-pinch": box_pinch,
}


NORMAL_TILT = 0.4
"""Spread of :func:`random_grasp`'s normals about the inward radius."""


def random_grasp(
    rng: np.random.Generator,
    n: int,
    dim: int = 3,
    mu: float | tuple[float, float] = (0.2, 1.0),
    edges: int = 8,
    *,
    tilt: float = NORMAL_TILT,
    **options: Any,
) -> Grasp:
    r"""``n`` random contacts on the unit sphere (``dim=3``) or circle, normals tilted inwards.

    Points :math:`p_i = z_i/\|z_i\|` and normals :math:`n_i = -p_i + t\,\xi_i` with
    :math:`z_i, \xi_i \sim N(0, I)` and :math:`t` = ``tilt``, so most grasps of three or more
    contacts are force closure and their torques are about the centre with :math:`\lambda = 1`.

    Parameters
    ----------
    rng
        The generator the contacts are drawn from (seed it for a reproducible grasp).
    n, dim
        Number of contacts; 2 (planar) or 3 (spatial).
    mu
        One friction coefficient for every contact, or a range ``(low, high)`` drawn per contact.
    edges
        Friction-pyramid edges.
    tilt
        How far the normals stray from the inward radius.
    **options
        Passed to :class:`~graspopt.Grasp` (``cone=``, ``contact=``, ``torsion=`` ...).
    """
    points = rng.normal(size=(n, dim))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    normals = -points + tilt * rng.normal(size=(n, dim))
    mus = rng.uniform(*mu, size=n) if isinstance(mu, tuple) else mu
    return Grasp(points, normals, mus, edges=edges, **options)


def example(name: str) -> Grasp:
    """A built-in example grasp by name (see :data:`EXAMPLES`)."""
    try:
        return EXAMPLES[name]()
    except (KeyError, TypeError):  # (TypeError: an unhashable name)
        raise InvalidGraspError(
            f"unknown example {bounded_repr(name)}; choose one of {', '.join(map(repr, EXAMPLES))}"
        ) from None
