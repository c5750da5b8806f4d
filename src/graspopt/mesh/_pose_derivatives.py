r"""Derivatives of the jaw contacts with respect to the grasp pose (centre, axis, approach angle).

A jaw closing along the unit axis :math:`a` through the centre :math:`c` stops where the line
:math:`c + s a` meets the plane :math:`\nu^\top x = \beta` of the triangle it hits (:math:`\nu` its
outward unit normal): :math:`s = (\beta - \nu^\top c)/(\nu^\top a)`, so, on that triangle,

.. math::

    x = c + s a, \qquad
    \frac{\partial x}{\partial c} = I - \frac{a \nu^\top}{\nu^\top a}, \qquad
    \frac{\partial x}{\partial a} = s\Bigl(I - \frac{a \nu^\top}{\nu^\top a}\Bigr) P_a ,

with :math:`P_a = I - a a^\top` (an axis is a direction: its length does not count). The approach
angle turns the gripper about the closing line, so the contacts do not depend on it (it matters
to collisions only). The inward normal is :math:`-\nu`, constant on the triangle, unless the
object is declared smooth: then it is the interpolated vertex normal
:math:`n = -m/\lVert m\rVert`, :math:`m = \sum_v \beta_v(x) N_v` (barycentric weights of the hit
point), with :math:`\partial n/\partial x = -P_n \bigl(\sum_v N_v\, \partial\beta_v/\partial x\bigr)
/\lVert m\rVert`, chained through :math:`\partial x/\partial(c, a)`.

**At triangle edges.** The formulas hold on the triangle hit. Where the hit point lies on an
edge (or a vertex) of it, a move of the pose can carry the contact onto the neighbouring triangle,
whose plane and normal differ: the derivative is then one-sided (the side of this triangle), and
``one_sided`` says so (``edge_margin``, the distance from the hit point to the nearest edge, is
within :data:`EDGE_RTOL` of the object's size). An optimiser must cope: take a step, close the
jaws again, and re-evaluate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core._arrays import FloatArray, numeric_array
from ..errors import InvalidGraspError
from ._checks import MAX_ROWS, direction_rows, flag, instance, vector_rows
from ._closing import JawContacts
from ._objects import MeshObject

EDGE_RTOL = 1e-9
"""A hit point this close to an edge of its triangle (relative to the object's size) has
one-sided derivatives only."""


@dataclass(frozen=True)
class JawDerivatives:
    r"""The derivatives of the jaw contacts of ``n`` grasps with respect to their poses.

    Attributes
    ----------
    points_center, points_axis : ndarray, shape (n, 2, 3, 3)
        :math:`\partial x_k/\partial c` and :math:`\partial x_k/\partial a` for jaw k = 1, 2
        (rows: the point's coordinates; columns: the centre's or the axis's).
    points_angle : ndarray, shape (n, 2, 3)
        :math:`\partial x_k/\partial\theta`: zero (the closing line does not turn with θ).
    normals_center, normals_axis : ndarray, shape (n, 2, 3, 3)
        The same for the inward normals (zero unless the object is smooth).
    edge_margin : ndarray, shape (n, 2)
        The distance from each hit point to the nearest edge of its triangle, in metres.
    one_sided : ndarray, shape (n, 2)
        Whether that distance is within :data:`EDGE_RTOL` of the object's size: the derivatives
        are those of this triangle's side only.
    """

    points_center: FloatArray
    points_axis: FloatArray
    points_angle: FloatArray
    normals_center: FloatArray
    normals_axis: FloatArray
    edge_margin: FloatArray
    one_sided: np.ndarray

    def __post_init__(self) -> None:
        n = _grasp_count(self.edge_margin)
        shapes = {
            "points_center": (n, 2, 3, 3),
            "points_axis": (n, 2, 3, 3),
            "points_angle": (n, 2, 3),
            "normals_center": (n, 2, 3, 3),
            "normals_axis": (n, 2, 3, 3),
            "edge_margin": (n, 2),
            "one_sided": (n, 2),
        }
        for name, shape in shapes.items():
            value = getattr(self, name)
            if not isinstance(value, np.ndarray) or value.shape != shape:
                raise InvalidGraspError(
                    f"JawDerivatives.{name} must be an array of shape {shape} (n = {n} grasps)"
                )

    def pose_gradient(
        self, d_points: Any, d_normals: Any
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        r"""A function's gradient with respect to the poses, from its gradient at the contacts.

        Parameters
        ----------
        d_points, d_normals : array_like, shape (n, 2, 3)
            :math:`\partial f/\partial x_k` and :math:`\partial f/\partial n_k` (e.g. a
            :class:`~graspopt.methods.QualityGradient`'s ``points`` and ``normals`` of each
            grasp's two contacts).

        Returns
        -------
        d_center, d_axis, d_angle : ndarray, shapes (n, 3), (n, 3), (n,)
            :math:`\sum_k (\partial x_k/\partial c)^\top \partial f/\partial x_k + (\partial
            n_k/\partial c)^\top \partial f/\partial n_k`, the same for the axis (tangent to its
            sphere), and the angle's (zero).
        """
        gp = _contact_rows(d_points, "d_points", self.points_center.shape[0])
        gn = _contact_rows(d_normals, "d_normals", self.points_center.shape[0])
        center = np.einsum("nkij,nki->nj", self.points_center, gp) + np.einsum(
            "nkij,nki->nj", self.normals_center, gn
        )
        axis = np.einsum("nkij,nki->nj", self.points_axis, gp) + np.einsum(
            "nkij,nki->nj", self.normals_axis, gn
        )
        angle = np.einsum("nki,nki->n", self.points_angle, gp)
        return center, axis, angle


def _grasp_count(value: Any) -> int:
    """The number of grasps an ``edge_margin`` array describes (-1 when it is not one)."""
    return value.shape[0] if isinstance(value, np.ndarray) and value.ndim == 2 else -1


def _contact_rows(value: Any, name: str, n: int) -> FloatArray:
    arr = numeric_array(value, name, max_size=MAX_ROWS * 6)
    if arr.shape != (n, 2, 3) or not np.all(np.isfinite(arr)):
        raise InvalidGraspError(
            f"{name} must be a finite array of shape ({n}, 2, 3), got shape {arr.shape}"
        )
    return arr


def jaw_derivatives(
    obj: MeshObject, jaws: JawContacts, centers: Any, axes: Any, *, smooth: bool = False
) -> JawDerivatives:
    r"""The derivatives of the contacts :func:`~._closing.close_jaws` found, w.r.t. the poses.

    Parameters
    ----------
    obj : MeshObject
        The object the jaws closed on.
    jaws : JawContacts
        The contacts of ``n`` grasps (every grasp must have closed: ``jaws.ok``).
    centers : array_like, shape (n, 3)
        The grasp centres the jaws closed from, in metres.
    axes : array_like, shape (n, 3)
        The closing axes the jaws closed along (normalised).
    smooth : bool
        Take the normals as the interpolated vertex normals of the mesh (trimesh's
        ``vertex_normals``) instead of the triangles' own (constant on each).

    Returns
    -------
    JawDerivatives

    Raises
    ------
    InvalidGraspError
        If an argument has the wrong type or shape, or a grasp did not close on the mesh.

    Examples
    --------
    >>> import trimesh
    >>> from graspopt.mesh import load_object, RayCaster, close_jaws
    >>> box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]))
    >>> jaws = close_jaws(box, RayCaster(box.vertices, box.faces), [[0, 0.01, 0]], [[1, 0, 0]], 0.085)
    >>> d = jaw_derivatives(box, jaws, [[0, 0.01, 0]], [[1, 0, 0]])
    >>> d.points_center[0, 0].round(12).tolist()  # (a move along the axis does not move a contact)
    [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    instance(obj, MeshObject, "obj")
    instance(jaws, JawContacts, "jaws")
    n = jaws.width.shape[0]
    c = vector_rows(centers, "centers")
    if c.shape[0] != n:
        raise InvalidGraspError(f"centers has {c.shape[0]} rows for {n} grasps")
    a = direction_rows(axes, "axes", n=n)
    if not np.all(jaws.ok):
        bad = int(np.flatnonzero(~jaws.ok)[0])
        raise InvalidGraspError(
            f"grasp {bad} did not close on the mesh ({jaws.reason[bad]}): it has no contacts to "
            "differentiate"
        )
    flag(smooth, "smooth")
    faces = jaws.faces  # (n, 2)
    if faces.max(initial=0) >= obj.n_faces:
        raise InvalidGraspError(
            f"jaws hit triangle {int(faces.max())}, but the object has {obj.n_faces}: they were "
            "closed on another mesh"
        )
    nu = obj.face_normals[faces]  # (n, 2, 3): outward
    axis = np.broadcast_to(a[:, None, :], nu.shape)
    along = np.einsum("nki,nki->nk", nu, axis)  # (nonzero: a jaw meets the front of its triangle)
    oblique = np.eye(3) - axis[..., :, None] * nu[..., None, :] / along[..., None, None]
    s = np.einsum("nki,nki->nk", jaws.offsets - (c - obj.center)[:, None, :], axis)
    project = np.eye(3) - a[:, :, None] * a[:, None, :]  # (n, 3, 3)
    points_axis = s[..., None, None] * oblique @ project[:, None]
    normals_center = np.zeros_like(oblique)
    normals_axis = np.zeros_like(oblique)
    if smooth:
        dn_dx = smooth_normal_jacobians(obj, faces, jaws.offsets)
        normals_center = dn_dx @ oblique
        normals_axis = dn_dx @ points_axis
    margin = edge_margins(obj, faces, jaws.offsets)
    return JawDerivatives(
        oblique.copy(),
        points_axis,
        np.zeros((n, 2, 3)),
        normals_center,
        normals_axis,
        margin,
        margin <= EDGE_RTOL * obj.length_scale,
    )


def barycentric(
    obj: MeshObject, faces: np.ndarray, points: FloatArray
) -> tuple[FloatArray, FloatArray]:
    r"""Barycentric weights (…, 3) of points on their triangles, and their Jacobians (…, 3, 3).

    The points are relative to the object's centre; :math:`x = v_0 + \beta_1 e_1 + \beta_2 e_2`
    with :math:`(\beta_1, \beta_2) = G^{-1}E^\top (x - v_0)`, :math:`E = [e_1, e_2]`,
    :math:`G = E^\top E`, and :math:`\beta_0 = 1 - \beta_1 - \beta_2`.
    """
    tri = obj.local_triangles[faces]  # (..., 3, 3): vertices as rows
    E = np.stack([tri[..., 1, :] - tri[..., 0, :], tri[..., 2, :] - tri[..., 0, :]], axis=-1)
    G = np.swapaxes(E, -1, -2) @ E
    map_ = np.linalg.solve(G, np.swapaxes(E, -1, -2))  # (..., 2, 3)
    b12 = np.einsum("...ij,...j->...i", map_, points - tri[..., 0, :])
    weights = np.concatenate([1.0 - b12.sum(axis=-1, keepdims=True), b12], axis=-1)
    jac = np.concatenate([-map_.sum(axis=-2, keepdims=True), map_], axis=-2)
    return weights, jac


def edge_margins(obj: MeshObject, faces: np.ndarray, points: FloatArray) -> FloatArray:
    r"""The distance from each point to the nearest edge of its triangle, in its plane.

    Barycentric weight :math:`\beta_v` times the triangle's height over the edge opposite v.
    """
    weights, _ = barycentric(obj, faces, points)
    tri = obj.local_triangles[faces]
    area2 = np.linalg.norm(
        np.cross(tri[..., 1, :] - tri[..., 0, :], tri[..., 2, :] - tri[..., 0, :]), axis=-1
    )
    heights = []
    for v in range(3):
        p, q = tri[..., (v + 1) % 3, :], tri[..., (v + 2) % 3, :]
        heights.append(area2 / np.linalg.norm(q - p, axis=-1))
    return np.min(weights * np.stack(heights, axis=-1), axis=-1)


def smooth_normals(obj: MeshObject, faces: np.ndarray, points: FloatArray) -> FloatArray:
    """The inward interpolated vertex normals at points on their triangles (…, 3)."""
    weights, _ = barycentric(obj, faces, points)
    N = np.asarray(obj.mesh.vertex_normals, dtype=float)[obj.faces[faces]]  # (..., 3, 3)
    m = np.einsum("...v,...vi->...i", weights, N)
    return -m / np.linalg.norm(m, axis=-1, keepdims=True)


def smooth_normal_jacobians(obj: MeshObject, faces: np.ndarray, points: FloatArray) -> FloatArray:
    r""":math:`\partial n/\partial x` of :func:`smooth_normals` on each triangle (…, 3, 3)."""
    weights, jac = barycentric(obj, faces, points)
    N = np.asarray(obj.mesh.vertex_normals, dtype=float)[obj.faces[faces]]
    m = np.einsum("...v,...vi->...i", weights, N)
    length = np.linalg.norm(m, axis=-1)
    unit = m / length[..., None]
    dm_dx = np.einsum("...vi,...vj->...ij", N, jac)  # sum_v N_v (d beta_v / dx)^T
    project = np.eye(3) - unit[..., :, None] * unit[..., None, :]
    return -(project @ dm_dx) / length[..., None, None]


__all__ = [
    "EDGE_RTOL",
    "JawDerivatives",
    "barycentric",
    "edge_margins",
    "jaw_derivatives",
    "smooth_normal_jacobians",
    "smooth_normals",
]
