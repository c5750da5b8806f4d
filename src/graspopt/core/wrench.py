r"""Primitive wrenches and the grasp matrix.

A force :math:`f` applied at :math:`p` gives the wrench (force first, then torque)

.. math:: w = \begin{pmatrix} f \\ \sqrt\lambda\,(p - c)\times f \end{pmatrix},

with :math:`c` the grasp's centre and :math:`\lambda` its torque weight. Planar wrenches are
:math:`(f_x, f_y, \sqrt\lambda\,\tau_z)` with :math:`\tau_z = (p-c)_x f_y - (p-c)_y f_x`. A soft
finger's torsional moment :math:`\tau_n` adds :math:`\sqrt\lambda\,\tau_n n` to the torque.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidGraspError
from .arrays import FloatArray, numeric_array, real_number
from .grasp import Grasp

LEVI_CIVITA = np.zeros((3, 3, 3))
LEVI_CIVITA[[0, 1, 2], [1, 2, 0], [2, 0, 1]] = 1.0  # even permutations of (0, 1, 2)
LEVI_CIVITA[[0, 1, 2], [2, 0, 1], [1, 2, 0]] = -1.0  # odd ones


def _cross(r: FloatArray, f: FloatArray) -> FloatArray:
    """Torques :math:`(r_i \\times f_{ij})_a = \\varepsilon_{abc} r_{ib} f_{ijc}` of r (n, d)
    and f (n, k, d); planar vectors give the z-component, with a trailing axis of 1."""
    if r.shape[-1] == 2:
        return (r[:, None, 0] * f[..., 1] - r[:, None, 1] * f[..., 0])[..., None]
    return np.einsum("abc,ib,ijc->ija", LEVI_CIVITA, r, f)


def contact_wrench_basis(grasp: Grasp) -> FloatArray:
    r"""The linear map from each contact's local force coordinates to wrench space.

    Returns
    -------
    ndarray, shape (n, p, k)
        ``B[i] @ x`` is the wrench of local force ``x = (f_n, f_t1[, f_t2][, tau_n])`` at contact i:
        column 0 is the wrench of the unit normal force, the next ones those of the unit tangent
        forces, and a soft finger's last column is :math:`(0, \sqrt\lambda\, n_i)`.
    """
    dirs = np.concatenate([grasp.normals[:, None, :], grasp.tangents], axis=1)  # (n, d, d)
    k_force = 1 if grasp.contact == "frictionless" else grasp.dim
    dirs = dirs[:, :k_force, :]
    torque = np.sqrt(grasp.lam) * _cross(grasp.points - grasp.center, dirs)
    basis = np.concatenate([dirs, torque], axis=2)  # (n, k_force, p)
    if grasp.contact == "soft":
        twist = np.concatenate(
            [np.zeros_like(grasp.normals), np.sqrt(grasp.lam) * grasp.normals], axis=1
        )
        basis = np.concatenate([basis, twist[:, None, :]], axis=1)
    return np.ascontiguousarray(np.swapaxes(basis, 1, 2))


def primitive_wrenches(grasp: Grasp) -> FloatArray:
    """The wrenches of the pyramid generators, shape (n, m, p).

    ``W[i, j]`` is the wrench of generator j of contact i (unit normal force). For ``cone="exact"``
    these are the generators of the inscribed pyramid with ``grasp.edges`` edges.

    Examples
    --------
    >>> from graspopt import Grasp
    >>> g = Grasp([[1.0, 0.0]], [[-1.0, 0.0]], mu=0.5)
    >>> primitive_wrenches(g).tolist()
    [[[-1.0, -0.5, -0.5], [-1.0, 0.5, 0.5]]]
    """
    return np.einsum("ipk,ikm->imp", contact_wrench_basis(grasp), grasp.local_generators)


def grasp_matrix(grasp: Grasp) -> FloatArray:
    """The p x (n m) matrix whose columns are the primitive wrenches, contact-major.

    Column ``i * m + j`` is generator j of contact i, so ``G @ alpha`` is the wrench of the
    generator weights ``alpha >= 0``.
    """
    w = primitive_wrenches(grasp)
    return np.ascontiguousarray(w.reshape(-1, w.shape[2]).T)


def wrench_from(
    force: ArrayLike, torque: ArrayLike | None = None, *, lam: float = 1.0
) -> FloatArray:
    r"""A wrench vector in graspopt's convention from a force and a torque.

    Parameters
    ----------
    force : array_like, shape (2,) or (3,)
    torque : float or array_like, shape (3,), optional
        Planar torques are scalars. Default zero.
    lam : float
        Torque weight; the torque enters as :math:`\sqrt\lambda\,\tau`.

    Examples
    --------
    >>> wrench_from([0, -9.81], 0.0).tolist()
    [0.0, -9.81, 0.0]
    """
    f = numeric_array(force, "force", max_size=3).reshape(-1)
    if f.shape[0] not in (2, 3) or not np.all(np.isfinite(f)):
        raise InvalidGraspError(f"force must be a finite 2- or 3-vector, got {f.tolist()}")
    size = 1 if f.shape[0] == 2 else 3
    tau = np.zeros(size) if torque is None else numeric_array(torque, "torque", max_size=3)
    tau = tau.reshape(-1)
    if tau.shape != (size,) or not np.all(np.isfinite(tau)):
        raise InvalidGraspError(f"torque must be a finite {'scalar' if size == 1 else '3-vector'}")
    weight = real_number(lam, "lam", minimum=0.0)
    with np.errstate(over="ignore"):
        w = np.concatenate([f, np.sqrt(weight) * tau])
    if not np.all(np.isfinite(w)):
        raise InvalidGraspError("the weighted torque sqrt(lam) * torque overflows a float")
    return w
