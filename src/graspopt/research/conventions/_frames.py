r"""Tangent frames: how each tool turns its friction pyramid about the contact normal.

A pyramid with m edges :math:`f_j = n + \mu(\cos\theta_j\, t_1 + \sin\theta_j\, t_2)`,
:math:`\theta_j = 2\pi j/m`, :math:`t_2 = n \times t_1`, depends on the first tangent
:math:`t_1`: two tools that agree on everything else but :math:`t_1` build different wrench sets
(their Q differs by 1e-6 to 40 %). Each rule below gives :math:`t_1` from the inward unit normal
:math:`n`:

``graspopt``
    graspopt's default (:func:`graspopt.core._contacts.tangent_basis`): the coordinate axis least
    aligned with :math:`n`, projected on the tangent plane.
``graspit``
    GraspIt!'s ``Contact`` constructor: :math:`t_1 = n \times \hat x / \|n \times \hat x\|`, or
    :math:`n \times \hat z` normalised when :math:`|n \cdot \hat x| > 1 - 10^{-9}`
    (its ``MACHINE_ZERO``); :math:`t_2 = n \times t_1`.
``dexnet``
    Dex-Net's ``Contact3D.tangents(align_axes=True)``: an orthonormal basis :math:`(x, y)` of the
    tangent plane from the SVD of :math:`n` (``numpy.linalg.svd``, columns 2 and 3 of U, ``y``
    flipped if :math:`(x \times y) \cdot n < 0`), then the first of 1,000 angles
    :math:`\theta_k = k \cdot 2\pi/1000` (accumulated by repeated addition, as its loop does) that
    maximises :math:`(\cos\theta_k x + \sin\theta_k y) \cdot \hat x` strictly above 0 (else
    :math:`\theta = 0`). It is *not* the exact projection of :math:`\hat x` (that is
    ``x_projection``): the two differ by up to :math:`\pi/1000` and the Q by up to 6e-3.
``x_projection``
    :math:`\hat x` projected on the tangent plane (what one might write for Dex-Net's rule); the
    least-aligned axis when :math:`n = \pm\hat x`.

Examples
--------
>>> n = np.array([[0.0, 0.0, 1.0]])
>>> (graspit_tangents(n) + 0.0).tolist()  # (+ 0.0: no signed zeros)
[[0.0, 1.0, 0.0]]
>>> (np.round(dexnet_tangents(n), 6) + 0.0).tolist()
[[1.0, 0.0, 0.0]]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...core._arrays import FloatArray, check_option, unit_rows
from ...core._contacts import tangent_basis
from ...errors import InvalidGraspError

FRAME_RULES = ("graspopt", "graspit", "dexnet", "x_projection")
"""The tangent-frame rules (see the module docstring)."""

GRASPIT_MACHINE_ZERO = 1e-9
"""GraspIt!'s ``MACHINE_ZERO``: the normal counts as parallel to x̂ when |n·x̂| > 1 − this."""

DEXNET_ANGLE_SAMPLES = 1000
"""``max_samples`` of Dex-Net's ``Contact3D.tangents``: the angles its search tries."""

X_AXIS = np.array([1.0, 0.0, 0.0])
Z_AXIS = np.array([0.0, 0.0, 1.0])


def _unit_normals(normals: ArrayLike) -> FloatArray:
    n = np.asarray(normals, dtype=float)
    if n.ndim != 2 or n.shape[1] != 3:
        raise InvalidGraspError(
            f"tangent frames are for spatial contacts, shape (n, 3); got {n.shape}"
        )
    units, length = unit_rows(n)
    if np.any(length <= 0):
        raise InvalidGraspError("a contact normal has zero length")
    return units


def graspit_tangents(normals: ArrayLike) -> FloatArray:
    r"""GraspIt!'s first tangents :math:`t_1` (``tangentX``) for inward unit normals, shape (n, 3).

    Examples
    --------
    >>> graspit_tangents([[1.0, 0.0, 0.0]]).tolist()
    [[0.0, -1.0, 0.0]]
    """
    n = _unit_normals(normals)
    along_x = np.abs(n @ X_AXIS) > 1.0 - GRASPIT_MACHINE_ZERO
    t = np.where(along_x[:, None], np.cross(n, Z_AXIS), np.cross(n, X_AXIS))
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def _dexnet_angles(samples: int) -> FloatArray:
    """The angles of Dex-Net's search, accumulated one step at a time as its loop does."""
    step = 2 * np.pi / float(samples)
    return np.cumsum(np.concatenate([[0.0], np.full(samples - 1, step)]))


def dexnet_tangents(normals: ArrayLike, samples: int = DEXNET_ANGLE_SAMPLES) -> FloatArray:
    r"""Dex-Net's first tangents :math:`t_1` (``Contact3D.tangents(align_axes=True)``), shape (n, 3).

    ``normals`` point into the object (Dex-Net's ``direction``, the negated ``Contact3D.normal``).
    The second tangent is :math:`n \times t_1`, as Dex-Net's ``w = cross(direction, v)``.
    """
    n = _unit_normals(normals)
    u = np.linalg.svd(n[:, :, None])[0]  # (n, 3, 3): Dex-Net's U of the 3 x 1 direction
    x, y = u[:, :, 1], u[:, :, 2]
    flip = np.einsum("ij,ij->i", np.cross(x, y), n) < 0
    y = np.where(flip[:, None], -y, y)
    theta = _dexnet_angles(samples)
    cos, sin = np.cos(theta), np.sin(theta)
    alignment = cos[None, :] * x[:, None, 0] + sin[None, :] * y[:, None, 0]  # v . x-hat
    best = np.argmax(alignment, axis=1)
    rows = np.arange(n.shape[0])
    chosen = np.where(alignment[rows, best] > 0.0, theta[best], 0.0)
    return np.cos(chosen)[:, None] * x + np.sin(chosen)[:, None] * y


def x_projection_tangents(normals: ArrayLike) -> FloatArray:
    r""":math:`\hat x` projected on each tangent plane and normalised, shape (n, 3).

    This is graspopt's default rule where :math:`n = \pm\hat x`.
    """
    n = _unit_normals(normals)
    t = X_AXIS - (n @ X_AXIS)[:, None] * n
    length = np.linalg.norm(t, axis=1)
    fallback = tangent_basis(n)[:, 0, :]
    flat = length <= 1e-12
    return np.where(flat[:, None], fallback, t / np.where(flat, 1.0, length)[:, None])


def frame_tangents(rule: str, normals: ArrayLike) -> FloatArray:
    """The first tangents of ``rule`` (one of :data:`FRAME_RULES`) for inward normals.

    Examples
    --------
    >>> frame_tangents("graspopt", [[0.0, 0.0, 1.0]]).tolist()
    [[1.0, 0.0, 0.0]]
    """
    check_option("frame", rule, FRAME_RULES)
    if rule == "graspit":
        return graspit_tangents(normals)
    if rule == "dexnet":
        return dexnet_tangents(normals)
    if rule == "x_projection":
        return x_projection_tangents(normals)
    return tangent_basis(_unit_normals(normals))[:, 0, :]


__all__ = [
    "DEXNET_ANGLE_SAMPLES",
    "FRAME_RULES",
    "GRASPIT_MACHINE_ZERO",
    "dexnet_tangents",
    "frame_tangents",
    "graspit_tangents",
    "x_projection_tangents",
]
