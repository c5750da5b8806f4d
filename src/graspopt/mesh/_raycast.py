r"""First hits of rays (segments) on a triangle mesh, in double precision.

Two engines give the same answer:

* ``"embree"`` (when ``embreex`` is installed): Intel Embree through trimesh finds the first
  triangle of each ray, in single precision;
* ``"numpy"`` (always available): candidate triangles from a k-d tree of triangle centres along
  each segment, then the Möller–Trumbore test on every candidate pair.

Either way the distance is then recomputed in double precision on the triangle found,

.. math:: t = \frac{n^\top (v_0 - o)}{n^\top d},

so a hit point lies on the triangle's plane to rounding, whatever the engine.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InvalidGeometryError

ENGINES = ("auto", "embree", "numpy")
BARYCENTRIC_SLACK = 1e-9
"""A hit may fall this far (in barycentric units) outside its triangle: edges shared by two
triangles are then hit by at least one of them."""


def embree_available() -> bool:
    """Whether the Embree engine can run: trimesh is installed and finds embreex.

    Returns
    -------
    bool
        ``True`` when ``RayCaster(..., engine="embree")`` works; ``"auto"`` then takes it.
    """
    try:
        import trimesh.ray.ray_pyembree  # noqa: F401
        from trimesh.ray import has_embree
    except ImportError:
        return False
    return bool(has_embree)


class RayCaster:
    """First-hit queries on one mesh (built once per object, reused for every batch).

    Parameters
    ----------
    vertices : array_like, shape (m, 3)
        The mesh's vertices, in metres (:attr:`MeshObject.vertices`).
    faces : array_like, shape (k, 3)
        The vertex indices of each triangle (:attr:`MeshObject.faces`); every triangle must have
        a positive area, as those of a :class:`MeshObject` have.
    engine : {"auto", "embree", "numpy"}
        ``"auto"`` (the default) takes Embree when it is installed (:func:`embree_available`),
        else NumPy.

    Attributes
    ----------
    engine : {"embree", "numpy"}
        The engine in use (``"auto"`` resolved).
    vertices : ndarray, shape (m, 3)
        The vertices, as floats.
    faces : ndarray, shape (k, 3)
        The triangles, as int64 indices.

    Raises
    ------
    InvalidGeometryError
        If ``engine`` is not one of the three, or is ``"embree"`` without embreex.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, engine: str = "auto") -> None:
        if engine not in ENGINES:
            raise InvalidGeometryError(f"ray engine {engine!r} is not one of {', '.join(ENGINES)}")
        if engine == "auto":
            engine = "embree" if embree_available() else "numpy"
        if engine == "embree" and not embree_available():
            raise InvalidGeometryError(
                "ray engine 'embree' needs embreex (pip install embreex); 'numpy' always works"
            )
        self.engine = engine
        self.vertices = np.asarray(vertices, dtype=float)
        self.faces = np.asarray(faces, dtype=np.int64)
        tri = self.vertices[self.faces]
        self._v0 = tri[:, 0]
        self._e1 = tri[:, 1] - tri[:, 0]
        self._e2 = tri[:, 2] - tri[:, 0]
        normal = np.cross(self._e1, self._e2)
        self._normal = normal / np.linalg.norm(normal, axis=1)[:, None]
        self._impl: Any = None
        if engine == "embree":
            import trimesh
            from trimesh.ray.ray_pyembree import RayMeshIntersector

            self._impl = RayMeshIntersector(
                trimesh.Trimesh(self.vertices, self.faces, process=False)
            )
        else:
            from scipy.spatial import cKDTree

            centers = tri.mean(axis=1)
            self._radius = float(np.max(np.linalg.norm(tri - centers[:, None, :], axis=2)))
            self._impl = cKDTree(centers)

    def first_hits(
        self, origins: np.ndarray, directions: np.ndarray, max_distance: np.ndarray | float
    ) -> tuple[np.ndarray, np.ndarray]:
        """The first triangle hit by each segment ``o + t d``, ``0 < t <= max_distance``.

        Parameters
        ----------
        origins : array_like, shape (n, 3)
            The start ``o`` of each segment, in metres.
        directions : array_like, shape (n, 3)
            The direction ``d`` of each segment, of any nonzero length (it is normalised).
        max_distance : float or array_like, shape (n,)
            The length of each segment in metres (one for all, or one per segment).

        Returns
        -------
        faces : (n,) int
            Triangle index, -1 where the segment hits nothing.
        distances : (n,) float
            ``t`` of the hit (``inf`` where there is none); ``d`` is normalised first.
        """
        o = np.asarray(origins, dtype=float).reshape(-1, 3)
        d = np.asarray(directions, dtype=float).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1)[:, None]
        limit = np.broadcast_to(np.asarray(max_distance, dtype=float), (o.shape[0],))
        if o.shape[0] == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        if self.engine == "embree":
            face = np.asarray(self._impl.intersects_first(o, d), dtype=np.int64)
            dist = np.full(o.shape[0], np.inf)
            hit = face >= 0
            dist[hit] = self._plane_distance(o[hit], d[hit], face[hit])
            miss = hit & ~(dist <= limit)
            face[miss], dist[miss] = -1, np.inf
            return face, dist
        return self._numpy_first_hits(o, d, limit)

    def _plane_distance(self, o: np.ndarray, d: np.ndarray, face: np.ndarray) -> np.ndarray:
        n = self._normal[face]
        return np.einsum("ij,ij->i", n, self._v0[face] - o) / np.einsum("ij,ij->i", n, d)

    def _candidates(
        self, o: np.ndarray, d: np.ndarray, limit: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(ray, triangle) pairs whose bounding sphere meets the segment (a superset of hits)."""
        step = max(self._radius, 1e-12)
        counts = np.maximum(np.ceil(limit / step).astype(np.int64), 0) + 1
        ray = np.repeat(np.arange(o.shape[0]), counts)
        offsets = np.arange(ray.size) - np.repeat(np.cumsum(counts) - counts, counts)
        t = np.minimum(offsets * step, limit[ray])
        points = o[ray] + t[:, None] * d[ray]
        found = self._impl.query_ball_point(
            points, r=self._radius + 0.5 * step, return_sorted=False
        )
        lengths = np.fromiter((len(f) for f in found), dtype=np.int64, count=len(found))
        if lengths.sum() == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        tri = np.concatenate([np.asarray(f, dtype=np.int64) for f in found if len(f)])
        pair_ray = np.repeat(ray, lengths)
        key = np.unique(pair_ray * len(self.faces) + tri)
        return key // len(self.faces), key % len(self.faces)

    def _numpy_first_hits(
        self, o: np.ndarray, d: np.ndarray, limit: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        n_rays = o.shape[0]
        face = np.full(n_rays, -1, dtype=np.int64)
        dist = np.full(n_rays, np.inf)
        ray, tri = self._candidates(o, d, limit)
        if ray.size == 0:
            return face, dist
        e1, e2 = self._e1[tri], self._e2[tri]
        dr = d[ray]
        p = np.cross(dr, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-300
        inv = np.zeros_like(det)
        inv[ok] = 1.0 / det[ok]
        s = o[ray] - self._v0[tri]
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = np.einsum("ij,ij->i", dr, q) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        eps = BARYCENTRIC_SLACK
        hit = ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps) & (t > 0) & (t <= limit[ray])
        ray, tri, t = ray[hit], tri[hit], t[hit]
        if ray.size == 0:
            return face, dist
        order = np.lexsort((t, ray))
        ray, tri, t = ray[order], tri[order], t[order]
        first = np.ones(ray.size, dtype=bool)
        first[1:] = ray[1:] != ray[:-1]
        face[ray[first]] = tri[first]
        dist[ray[first]] = self._plane_distance(o[ray[first]], d[ray[first]], tri[first])
        return face, dist
