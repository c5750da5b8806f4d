r"""Primitive wrenches and the grasp matrix.

A force :math:`f` applied at :math:`p` gives the wrench (force first, then torque)

.. math:: w = \begin{pmatrix} f \\ \sqrt\lambda\,(p - c)\times f \end{pmatrix},

with :math:`c` the grasp's centre and :math:`\lambda` its torque weight. Planar wrenches are
:math:`(f_x, f_y, \sqrt\lambda\,\tau_z)` with :math:`\tau_z = (p-c)_x f_y - (p-c)_y f_x`. A soft
finger's torsional moment :math:`\tau_n` adds :math:`\sqrt\lambda\,\tau_n n` to the torque.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidGraspError
from ._arrays import FloatArray, numeric_array, real_number
from ._contacts import local_generators, tangent_basis
from ._grasp import Grasp, as_grasp

LEVI_CIVITA = np.zeros((3, 3, 3))
LEVI_CIVITA[[0, 1, 2], [1, 2, 0], [2, 0, 1]] = 1.0  # even permutations of (0, 1, 2)
LEVI_CIVITA[[0, 1, 2], [2, 0, 1], [1, 2, 0]] = -1.0  # odd ones


def _cross(r: FloatArray, f: FloatArray) -> FloatArray:
    r"""Torques :math:`r_i \times f_{ij}` of r (n, d) and f (n, k, d).

    Componentwise :math:`(r_i \times f_{ij})_a = \varepsilon_{abc} r_{ib} f_{ijc}`; planar vectors
    give the z-component, with a trailing axis of 1.
    """
    if r.shape[-1] == 2:
        return (r[:, None, 0] * f[..., 1] - r[:, None, 1] * f[..., 0])[..., None]
    rx, ry, rz = r[:, None, 0], r[:, None, 1], r[:, None, 2]
    fx, fy, fz = f[..., 0], f[..., 1], f[..., 2]
    return np.stack([ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx], axis=-1)


def contact_wrench_basis(grasp: Grasp) -> FloatArray:
    r"""The linear map from each contact's local force coordinates to wrench space.

    Returns
    -------
    ndarray, shape (n, p, k)
        ``B[i] @ x`` is the wrench of local force ``x = (f_n, f_t1[, f_t2][, tau_n])`` at contact i:
        column 0 is the wrench of the unit normal force, the next ones those of the unit tangent
        forces, and a soft finger's last column is :math:`(0, \sqrt\lambda\, n_i)`.
    """
    grasp = as_grasp(grasp)
    n = grasp.n_contacts
    return _basis(
        grasp.points - grasp.center,
        grasp.normals,
        grasp.tangents,
        np.full(n, np.sqrt(grasp.lam)),
        grasp.contact,
    )


def _basis(
    arms: FloatArray, normals: FloatArray, tangents: FloatArray, root_lam: FloatArray, contact: str
) -> FloatArray:
    """:func:`contact_wrench_basis` of contacts given as arrays, shape (N, p, k).

    The arrays are the lever arms p - c, normals, tangents and the square root of each contact's
    torque weight.
    """
    dirs = np.concatenate([normals[:, None, :], tangents], axis=1)  # (N, d, d)
    k_force = 1 if contact == "frictionless" else normals.shape[1]
    dirs = dirs[:, :k_force, :]
    torque = root_lam[:, None, None] * _cross(arms, dirs)
    basis = np.concatenate([dirs, torque], axis=2)  # (N, k_force, p)
    if contact == "soft":
        twist = np.concatenate([np.zeros_like(normals), root_lam[:, None] * normals], axis=1)
        basis = np.concatenate([basis, twist[:, None, :]], axis=1)
    return np.ascontiguousarray(np.swapaxes(basis, 1, 2))


@dataclass(frozen=True, eq=False)
class GraspStack:
    """Grasps of one shape as stacked arrays, G grasps of n contacts.

    The shape is :attr:`Grasp.wrench_shape <graspopt.Grasp.wrench_shape>`. The arrays are all
    :func:`primitive_wrenches_many` needs, and cheap to send to another process.

    ``arms`` are the lever arms p - c (G, n, d); ``tangents`` is ``None`` when every grasp uses
    the default tangent basis; ``torsion`` is ``None`` without soft contacts.
    """

    contact: str
    edges: int
    arms: FloatArray
    normals: FloatArray
    tangents: FloatArray | None
    mu: FloatArray
    torsion: FloatArray | None
    lam: FloatArray

    @classmethod
    def of(cls, grasps: Sequence[Grasp]) -> GraspStack:
        first = grasps[0]
        if len(grasps) == 1:  # (views of the grasp's own arrays: a single call's stack)
            return cls(
                first.contact,
                first.edges,
                (first.points - first.center)[None],
                first.normals[None],
                None if first.tangent is None else first.tangents[None],
                np.asarray(first.mu, dtype=float)[None],
                None if first.torsion is None else first.torsion[None],
                np.asarray(first.lam, dtype=float)[None],
            )
        shape = first.wrench_shape
        if any(g.wrench_shape != shape for g in grasps):
            raise InvalidGraspError("a grasp stack needs grasps of one shape")
        tangents = None
        if any(g.tangent is not None for g in grasps):
            tangents = np.stack([g.tangents for g in grasps])
        torsion = (
            None
            if first.torsion is None
            else np.stack([g.torsion for g in grasps if g.torsion is not None])
        )
        # (np.array of same-shape rows: faster than np.stack, which checks each one again)
        points = np.array([g.points for g in grasps])
        centers = np.array([g.center for g in grasps])
        return cls(
            first.contact,
            first.edges,
            points - centers[:, None, :],
            np.array([g.normals for g in grasps]),
            tangents,
            np.array([g.mu for g in grasps]),
            torsion,
            np.array([g.lam for g in grasps]),
        )

    def __len__(self) -> int:
        return int(self.arms.shape[0])

    def __getitem__(self, rows: slice) -> GraspStack:
        """The grasps ``rows`` (a slice) of the stack."""
        return GraspStack(
            self.contact,
            self.edges,
            self.arms[rows],
            self.normals[rows],
            None if self.tangents is None else self.tangents[rows],
            self.mu[rows],
            None if self.torsion is None else self.torsion[rows],
            self.lam[rows],
        )

    def wrenches(self) -> FloatArray:
        """The primitive wrenches of every grasp, shape (G, n, m, p)."""
        G, n, d = self.arms.shape
        normals = self.normals.reshape(-1, d)
        if self.tangents is None:
            tangents = tangent_basis(normals)
        else:
            tangents = self.tangents.reshape(G * n, d - 1, d)
        torsion = np.zeros(G * n) if self.torsion is None else self.torsion.reshape(-1)
        gens = local_generators(self.contact, self.mu.reshape(-1), self.edges, d, torsion)
        root_lam = np.repeat(np.sqrt(self.lam), n)
        basis = _basis(self.arms.reshape(-1, d), normals, tangents, root_lam, self.contact)
        w = np.matmul(basis, gens).transpose(0, 2, 1)  # (N, m, p)
        return w.reshape(G, n, *w.shape[1:])


def primitive_wrenches_many(grasps: Sequence[Grasp]) -> FloatArray:
    """:func:`primitive_wrenches` of many grasps of one shape at once, shape (G, n, m, p).

    The grasps must share their number of contacts, dimension, contact model and number of
    generators (:attr:`Grasp.wrench_shape <graspopt.Grasp.wrench_shape>`); the computation is one
    vectorised pass over all contacts (:class:`GraspStack`).
    """
    return GraspStack.of(grasps).wrenches()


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
