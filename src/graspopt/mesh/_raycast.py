r"""First hits of rays (segments) on a triangle mesh, in double precision, in a local frame.

Two engines give the same answer:

* ``"numpy"`` (always available): candidate triangles from a k-d tree of triangle centres along
  each segment, then the Möller–Trumbore test on every candidate pair, in double precision;
* ``"embree"`` (when ``embreex`` is installed): Intel Embree through trimesh finds the first
  triangle of each ray, in single precision. Each triangle it names is then tested again in double
  precision — the ray must meet it (:data:`BARYCENTRIC_SLACK`), at ``0 < t <= max_distance``, and
  it must not be the ray's excluded triangle — and a ray whose answer fails is cast again by the
  NumPy engine. So a ray that starts on the surface (the sampler's, from a point of its triangle)
  can never report the triangle it starts on, with either engine.

Either way the distance is computed in double precision on the triangle found,

.. math:: t = \frac{n^\top (v_0 - o)}{n^\top d},

so a hit point lies on the triangle's plane to rounding, whatever the engine.

Everything runs in the mesh's local, normalised frame (:mod:`._local_frame`): coordinates
relative to the middle of its bounding box, times a power of two. A mesh far from the origin, or
far from a metre in size, gives the same hits as the same mesh near the origin at unit size.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core._arrays import (
    FloatArray,
    IntArray,
    bounded_repr,
    check_option,
    numeric_array,
    real_number,
)
from ..errors import InvalidGeometryError, InvalidGraspError
from ._checks import MAX_ROWS, direction_rows, geometry_errors, vector_rows
from ._cleaning import checked_arrays
from ._local_frame import LocalFrame
from ._triangles import triangle_normals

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

    Examples
    --------
    >>> isinstance(embree_available(), bool)
    True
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
        The mesh's vertices, in metres (:attr:`MeshObject.vertices`; finite).
    faces : array_like, shape (k, 3)
        The vertex indices of each triangle (:attr:`MeshObject.faces`); every triangle should
        have a positive area, as those of a :class:`MeshObject` have (one of zero area is never
        hit).
    engine : {"auto", "embree", "numpy"}
        ``"auto"`` (the default) takes Embree when it is installed (:func:`embree_available`),
        else NumPy. Both give the same hits (see :mod:`._raycast`).

    Attributes
    ----------
    engine : {"embree", "numpy"}
        The engine in use (``"auto"`` resolved).
    vertices : ndarray, shape (m, 3)
        The vertices, as floats.
    faces : ndarray, shape (k, 3)
        The triangles, as int64 indices.
    frame : LocalFrame
        The local, normalised frame the rays are cast in (:mod:`._local_frame`).

    Raises
    ------
    InvalidGeometryError
        If ``engine`` is not one of the three, or is ``"embree"`` without embreex; if the
        vertices or faces do not have those shapes, a vertex is not finite or a face refers to a
        vertex that does not exist.

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box([1.0, 1.0, 1.0])
    >>> caster = RayCaster(box.vertices, box.faces, "numpy")
    >>> face, t = caster.first_hits([[-2.0, 0.1, 0.2]], [[1.0, 0.0, 0.0]], 5.0)
    >>> float(t[0])
    1.5
    """

    def __init__(self, vertices: Any, faces: Any, engine: str = "auto") -> None:
        with geometry_errors():
            check_option("engine", engine, ENGINES)
        if engine == "auto":
            engine = "embree" if embree_available() else "numpy"
        if engine == "embree" and not embree_available():
            raise InvalidGeometryError(
                "ray engine 'embree' needs embreex (pip install embreex); 'numpy' always works"
            )
        self.engine = engine
        self.vertices, self.faces = checked_arrays(vertices, faces, "the ray caster's mesh")
        self.frame = LocalFrame.around(self.vertices)
        local = self.frame.to_local(self.vertices)
        tri = local[self.faces]
        self._v0 = tri[:, 0]
        self._e1 = tri[:, 1] - tri[:, 0]
        self._e2 = tri[:, 2] - tri[:, 0]
        self._normal = triangle_normals(tri)
        centers = tri.mean(axis=1)
        self._centers = centers
        self._radius = float(np.max(np.linalg.norm(tri - centers[:, None, :], axis=2)))
        self._tree: Any = None
        self._embree: Any = None
        if engine == "embree":
            import trimesh
            from trimesh.ray.ray_pyembree import RayMeshIntersector

            self._embree = RayMeshIntersector(trimesh.Trimesh(local, self.faces, process=False))
        else:
            self._kd_tree()

    def _kd_tree(self) -> Any:
        if self._tree is None:
            from scipy.spatial import cKDTree

            self._tree = cKDTree(self._centers)
        return self._tree

    def first_hits(
        self,
        origins: Any,
        directions: Any,
        max_distance: Any,
        *,
        exclude: Any = None,
        relative_to: Any = None,
    ) -> tuple[IntArray, FloatArray]:
        """The first triangle hit by each segment ``o + t d``, ``0 < t <= max_distance``.

        Parameters
        ----------
        origins : array_like, shape (n, 3)
            The start ``o`` of each segment, in metres (world coordinates, or relative to
            ``relative_to``).
        directions : array_like, shape (n, 3)
            The direction ``d`` of each segment, of any nonzero length (it is normalised).
        max_distance : float or array_like, shape (n,)
            The length of each segment in metres, ``>= 0`` (one for all, or one per segment;
            ``inf``: no limit).
        exclude : array_like of int, shape (n,), optional
            A triangle per segment that does not count as a hit (``-1``: none): the one a ray
            that starts on the surface starts on. Neither engine can return it.
        relative_to : array_like, shape (3,), optional
            The point ``origins`` are given relative to, in metres (default the world origin):
            coordinates relative to a point near the object keep their digits however far the
            object is from the origin.

        Returns
        -------
        faces : (n,) int
            Triangle index, -1 where the segment hits nothing.
        distances : (n,) float
            ``t`` of the hit in metres (``inf`` where there is none); ``d`` is normalised first.

        Raises
        ------
        InvalidGraspError
            If an argument does not have its shape, holds NaN (or inf, but for
            ``max_distance``), a direction is zero, a distance negative, or an excluded index
            is not a triangle of the mesh.
        """
        o = vector_rows(origins, "origins")
        d = direction_rows(directions, "directions", n=len(o))
        limit = _distances(max_distance, len(o))
        skip = _excluded(exclude, len(o), len(self.faces))
        shift = None if relative_to is None else vector_rows(relative_to, "relative_to", n=1)[0]
        if o.shape[0] == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        k = self.frame.scale
        local = self.frame.to_local(o, shift)
        far = np.flatnonzero(~np.all(np.isfinite(local), axis=1))
        if far.size:
            raise InvalidGraspError(
                f"origins row {far[0]} is too far from the mesh to cast from "
                f"({bounded_repr(o[far[0]].tolist())} m; the mesh is "
                f"{1 / k:.3g} m across near {bounded_repr(self.frame.origin.tolist())})"
            )
        with np.errstate(over="ignore"):
            local_limit = limit * k
        if self.engine == "embree":
            face, t = self._embree_first_hits(local, d, local_limit, skip)
        else:
            face, t = self._numpy_first_hits(local, d, local_limit, skip)
        return face, t / k

    def _embree_first_hits(
        self, o: FloatArray, d: FloatArray, limit: FloatArray, skip: IntArray
    ) -> tuple[IntArray, FloatArray]:
        face = np.asarray(self._embree.intersects_first(o, d), dtype=np.int64)
        dist = np.full(o.shape[0], np.inf)
        hit = np.flatnonzero(face >= 0)
        ok, t = self._meets(o[hit], d[hit], face[hit])
        ok &= (t > 0) & (face[hit] != skip[hit])
        dist[hit[ok]] = self._plane_distance(o[hit[ok]], d[hit[ok]], face[hit[ok]])
        again = hit[~ok]  # (Embree's single precision named a triangle the ray does not meet)
        if again.size:
            face[again], dist[again] = self._numpy_first_hits(
                o[again], d[again], limit[again], skip[again]
            )
        miss = ~(dist <= limit)
        face[miss], dist[miss] = -1, np.inf
        return face, dist

    def _plane_distance(self, o: FloatArray, d: FloatArray, face: IntArray) -> FloatArray:
        n = self._normal[face]
        return np.einsum("ij,ij->i", n, self._v0[face] - o) / np.einsum("ij,ij->i", n, d)

    def _meets(self, o: FloatArray, d: FloatArray, tri: IntArray) -> tuple[np.ndarray, FloatArray]:
        """Möller–Trumbore for ray ``i`` against triangle ``tri[i]``: (hit within slack, t)."""
        e1, e2 = self._e1[tri], self._e2[tri]
        p = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-300
        inv = np.zeros_like(det)
        inv[ok] = 1.0 / det[ok]
        s = o - self._v0[tri]
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = np.einsum("ij,ij->i", d, q) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        eps = BARYCENTRIC_SLACK
        return ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps), t

    def _candidates(
        self, o: FloatArray, d: FloatArray, limit: FloatArray
    ) -> tuple[IntArray, IntArray]:
        """(ray, triangle) pairs whose bounding sphere meets the segment (a superset of hits).

        Each segment is first clipped to the mesh's bounding box grown by the largest triangle's
        radius, then sampled every radius along its length: a ball query at each sample finds the
        triangles whose centre is near enough.
        """
        step = max(self._radius, 1e-12)
        start, stop = self._clip(o, d, limit, step)
        inside = stop >= start
        counts = np.where(inside, np.ceil((stop - start) / step), -1).astype(np.int64) + 1
        ray = np.repeat(np.arange(o.shape[0]), counts)
        offsets = np.arange(ray.size) - np.repeat(np.cumsum(counts) - counts, counts)
        t = np.minimum(start[ray] + offsets * step, stop[ray])
        points = o[ray] + t[:, None] * d[ray]
        found = self._kd_tree().query_ball_point(
            points, r=self._radius + 0.5 * step, return_sorted=False
        )
        lengths = np.fromiter((len(f) for f in found), dtype=np.int64, count=len(found))
        if lengths.sum() == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        tri = np.concatenate([np.asarray(f, dtype=np.int64) for f in found if len(f)])
        pair_ray = np.repeat(ray, lengths)
        key = np.unique(pair_ray * len(self.faces) + tri)
        return key // len(self.faces), key % len(self.faces)

    def _clip(
        self, o: FloatArray, d: FloatArray, limit: FloatArray, pad: float
    ) -> tuple[FloatArray, FloatArray]:
        """The part ``[start, stop]`` of each segment inside the padded bounding box (slabs)."""
        low = self._centers.min(axis=0) - 2 * pad
        high = self._centers.max(axis=0) + 2 * pad
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            inv = 1.0 / d
            t1, t2 = (low - o) * inv, (high - o) * inv
            enter = np.fmax.reduce(np.fmin(t1, t2), axis=1)
            leave = np.fmin.reduce(np.fmax(t1, t2), axis=1)
        return np.maximum(np.nan_to_num(enter, nan=0.0), 0.0), np.minimum(leave, limit)

    def _numpy_first_hits(
        self, o: FloatArray, d: FloatArray, limit: FloatArray, skip: IntArray
    ) -> tuple[IntArray, FloatArray]:
        n_rays = o.shape[0]
        face = np.full(n_rays, -1, dtype=np.int64)
        dist = np.full(n_rays, np.inf)
        ray, tri = self._candidates(o, d, limit)
        if ray.size == 0:
            return face, dist
        meets, t = self._meets(o[ray], d[ray], tri)
        hit = meets & (t > 0) & (t <= limit[ray]) & (tri != skip[ray])
        ray, tri, t = ray[hit], tri[hit], t[hit]
        if ray.size == 0:
            return face, dist
        order = np.lexsort((tri, t, ray))
        ray, tri, t = ray[order], tri[order], t[order]
        first = np.ones(ray.size, dtype=bool)
        first[1:] = ray[1:] != ray[:-1]
        face[ray[first]] = tri[first]
        dist[ray[first]] = self._plane_distance(o[ray[first]], d[ray[first]], tri[first])
        return face, dist


def _distances(value: Any, n: int) -> FloatArray:
    """``max_distance`` as ``n`` lengths >= 0 (``inf``: no limit)."""
    if not isinstance(value, (list, tuple, np.ndarray)):
        return np.full(n, real_number(value, "max_distance", minimum=0.0, finite=False))
    arr = numeric_array(value, "max_distance", max_size=MAX_ROWS).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, arr[0])
    if arr.shape != (n,) or np.any(np.isnan(arr)) or np.any(arr < 0):
        raise InvalidGraspError(
            f"max_distance must be a length >= 0 or one per ray ({n}), got {arr.size} value(s) "
            "with NaN or a negative one"
            if arr.shape == (n,)
            else f"max_distance must be a length >= 0 or one per ray ({n}), got shape {arr.shape}"
        )
    return arr


def _excluded(value: Any, n: int, n_faces: int) -> IntArray:
    """``exclude`` as ``n`` triangle indices (-1 for none)."""
    if value is None:
        return np.full(n, -1, dtype=np.int64)
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError, RecursionError, OverflowError):
        arr = np.zeros(0, dtype=object)
    if arr.dtype.kind not in "iu" or arr.reshape(-1).shape != (n,):
        raise InvalidGraspError(
            f"exclude must be one triangle index per ray ({n} integers), got {arr.dtype} {arr.shape}"
        )
    arr = arr.reshape(-1).astype(np.int64)
    if np.any((arr < -1) | (arr >= n_faces)):
        raise InvalidGraspError(f"exclude holds an index outside -1 .. {n_faces - 1}")
    return arr
