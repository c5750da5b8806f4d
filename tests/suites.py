"""A seeded random suite of grasps for accuracy tests (planar and spatial, degenerate ones too)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

import graspopt

SPATIAL_L1_MAX_GENERATORS = 96
"""Keep the hull reference affordable: at most this many generators for spatial L1 grasps."""


def _contacts(
    rng: np.random.Generator, n: int, dim: int, kind: str
) -> tuple[np.ndarray, np.ndarray]:
    points = rng.normal(size=(n, dim))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    normals = -points + 0.5 * rng.normal(size=(n, dim))
    if kind == "coplanar" and dim == 3:  # contacts and normals in the plane z = 0
        points[:, 2] = 0.0
        normals[:, 2] = 0.0
        normals[np.linalg.norm(normals, axis=1) < 1e-6] = [1.0, 0.0, 0.0]
    if kind == "repeated":  # two contacts at the same place with the same normal
        points[-1], normals[-1] = points[0], normals[0]
    return points, normals


def accuracy_suite(seed: int, count: int) -> Iterator[tuple[str, graspopt.Grasp, str]]:
    """Yield ``(label, grasp, norm)``: planar and spatial, 2 to 12 contacts, 4 to 16 edges,
    friction 0 to 1.5, both norms, one in five degenerate (frictionless, coplanar, repeated)."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        dim = 3 if rng.random() < 0.6 else 2
        norm = "l1" if rng.random() < 0.6 else "linf"
        edges = int(rng.integers(4, 17))
        if dim == 3 and norm == "linf":  # the Minkowski hull is (m+1)^n points: keep it small
            edges = int(rng.integers(4, 6))
            n = int(rng.integers(2, 4))
        elif dim == 3:
            n = int(rng.integers(2, min(12, SPATIAL_L1_MAX_GENERATORS // edges) + 1))
        else:
            n = int(rng.integers(2, 13))
        kind = (
            ["frictionless", "coplanar", "repeated", "random", "random"][k % 5]
            if k % 4 == 0
            else "random"
        )
        mu = 0.0 if kind == "frictionless" else float(rng.uniform(0.0, 1.5))
        points, normals = _contacts(rng, n, dim, kind)
        center = 0.2 * rng.normal(size=dim)
        grasp = graspopt.Grasp(
            points, normals, mu, edges=edges, center=center, lam=float(rng.uniform(0.3, 3.0))
        )
        yield f"{k}:{kind}:{dim}d:n{n}:m{edges}:{norm}", grasp, norm
