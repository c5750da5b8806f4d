r"""Torque conventions: how a torque :math:`\tau = (p - c) \times f` enters a tool's wrench.

Every tool writes a wrench as :math:`(f, s\,\tau)` for some scale :math:`s`; graspopt's torque
weight is then :math:`\lambda = s^2` (it stores :math:`\sqrt\lambda\,\tau`):

``lambda``
    graspopt's own: :math:`s = \sqrt\lambda` with the given ``lam``.
``max_radius``
    GraspIt!: :math:`s = 1/\rho_{\max}`, with :math:`\rho_{\max}` its ``maxRadius``, the largest
    distance from the centre of gravity to a vertex of the object
    (``DynamicBody::computeDefaultMaxRadius``).
``scaling``
    Dex-Net: :math:`s` = ``torque_scaling`` from its configuration; when the configuration has
    none, ``PointGraspMetrics3D.grasp_quality`` uses :math:`1 / \operatorname{median}(b_{\max})`,
    the median coordinate of the upper corner of the mesh's bounding box
    (:func:`dexnet_torque_scaling`).
``none``
    The raw torque, :math:`s = 1`.

The reference point :math:`c` is each tool's centre: GraspIt!'s ``CoG`` (by default the
area-weighted centroid of the surface triangles, :func:`surface_centroid`), Dex-Net's
``mesh.center_of_mass``.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike

from ...core._arrays import FloatArray
from ...errors import InvalidGraspError

TORQUE_CONVENTIONS = ("lambda", "max_radius", "scaling", "none")
"""The torque conventions (see the module docstring)."""


def max_radius(vertices: ArrayLike, center: ArrayLike) -> float:
    r"""GraspIt!'s ``maxRadius``: :math:`\max_k \|v_k - c\|` over the object's vertices.

    Examples
    --------
    >>> max_radius([[2, 0, 0], [-1, 0, 0]], [0, 0, 0])
    2.0
    """
    v = np.atleast_2d(np.asarray(vertices, dtype=float))
    c = np.asarray(center, dtype=float).reshape(-1)
    if v.ndim != 2 or v.shape[1] != c.shape[0] or v.shape[0] == 0:
        raise InvalidGraspError(
            f"vertices must have shape (k, {c.shape[0]}) to measure maxRadius, got {v.shape}"
        )
    rho = float(np.max(np.linalg.norm(v - c, axis=1)))
    if not np.isfinite(rho) or rho <= 0:
        raise InvalidGraspError("maxRadius is zero: every vertex coincides with the centre")
    return rho


def surface_centroid(vertices: ArrayLike, faces: Iterable[Iterable[int]]) -> FloatArray:
    r"""The area-weighted centroid of a triangle mesh's surface.

    This is GraspIt!'s default centre of gravity (``computeDefaultCoG``),
    :math:`\sum_t A_t \bar v_t / \sum_t A_t`.

    Faces with more than three vertices are fanned into triangles from their first vertex.

    Examples
    --------
    >>> square = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]]
    >>> surface_centroid(square, [[0, 1, 2, 3]]).tolist()
    [1.0, 1.0, 0.0]
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3:
        raise InvalidGraspError(f"mesh vertices must have shape (k, 3), got {v.shape}")
    triangles = []
    for k, face in enumerate(faces):
        idx = np.asarray(list(face), dtype=np.int64).reshape(-1)
        if idx.size < 3 or np.any(idx < 0) or np.any(idx >= v.shape[0]):
            raise InvalidGraspError(
                f"face {k} must list at least 3 vertex indices in [0, {v.shape[0]}), got "
                f"{idx.tolist()}"
            )
        triangles += [(idx[0], idx[j], idx[j + 1]) for j in range(1, idx.size - 1)]
    tri = v[np.asarray(triangles, dtype=np.int64)]  # (t, 3, 3)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    if not np.sum(area) > 0:
        raise InvalidGraspError("the mesh has no area: its faces are degenerate")
    return np.asarray((area[:, None] * tri.mean(axis=1)).sum(axis=0) / area.sum())


def dexnet_torque_scaling(bounding_box_max: ArrayLike) -> float:
    r"""Dex-Net's fallback ``torque_scaling``, :math:`1/\operatorname{median}(b_{\max})`.

    :math:`b_{\max}` is the upper corner of the mesh's bounding box (``mesh.bounding_box()[1]``).

    Examples
    --------
    >>> dexnet_torque_scaling([0.02, 0.05, 0.04])
    25.0
    """
    upper = np.asarray(bounding_box_max, dtype=float).reshape(-1)
    if upper.shape != (3,) or not np.all(np.isfinite(upper)):
        raise InvalidGraspError(
            f"the bounding box's upper corner is a 3-vector, got {upper.tolist()}"
        )
    median = float(np.median(upper))
    if median == 0:
        raise InvalidGraspError(
            "Dex-Net's torque_scaling fallback 1 / median(bounding box max) divides by zero"
        )
    return 1.0 / median


def torque_lambda(
    torque: str,
    *,
    lam: float | None = None,
    torque_scaling: float | None = None,
    max_radius: float | None = None,
) -> float:
    r"""The graspopt torque weight :math:`\lambda = s^2` for a tool's torque convention.

    Examples
    --------
    >>> torque_lambda("max_radius", max_radius=2.0)
    0.25
    >>> torque_lambda("scaling", torque_scaling=10.0)
    100.0
    """
    if torque == "lambda":
        if lam is None:
            raise InvalidGraspError("torque convention 'lambda' needs lam")
        return float(lam)
    if torque == "none":
        return 1.0
    if torque == "scaling":
        if torque_scaling is None:
            raise InvalidGraspError("torque convention 'scaling' (Dex-Net) needs torque_scaling")
        return float(torque_scaling) ** 2
    if torque == "max_radius":
        if max_radius is None:
            raise InvalidGraspError("torque convention 'max_radius' (GraspIt!) needs max_radius")
        if not np.isfinite(max_radius) or max_radius <= 0:
            raise InvalidGraspError(f"max_radius must be positive and finite, got {max_radius}")
        return 1.0 / float(max_radius) ** 2
    raise InvalidGraspError(
        f"torque convention {torque!r} is not one of {', '.join(TORQUE_CONVENTIONS)}"
    )


__all__ = [
    "TORQUE_CONVENTIONS",
    "dexnet_torque_scaling",
    "max_radius",
    "surface_centroid",
    "torque_lambda",
]
