r"""Derivatives of a linear functional of the contact wrenches with respect to the contacts.

The quality's derivatives (:mod:`graspopt.methods.gradient`) end in the same chain rule: a fixed
unit wrench direction :math:`a = (a_F, a_T)` and, for each contact, the aggregate of its active
forces, and the derivative of :math:`\sum_{ij} \alpha_{ij}\, a^\top w_{ij}` with respect to each
contact's point, normal and friction, the weights :math:`\alpha` held fixed.

With :math:`r_i = p_i - c` and a force :math:`f = x_n n + \mu (y_1 t_1 + y_2 t_2)` plus a torsional
moment :math:`x_\tau` about :math:`n` (:mod:`._contacts`), the wrench is
:math:`w = (f,\ \sqrt\lambda\,(r \times f + x_\tau n))`, so

.. math::

    a^\top w = f^\top k + \sqrt\lambda\, x_\tau\, a_T^\top n, \qquad
    k = a_F + \sqrt\lambda\, a_T \times r

(planar: :math:`\tau = r_x f_y - r_y f_x`, :math:`k = a_F + \sqrt\lambda\, a_T (-r_y, r_x)`), and

.. math::

    \frac{\partial}{\partial p} = \sqrt\lambda\, f \times a_T, \qquad
    \frac{\partial}{\partial \mu} = (y_1 t_1 + y_2 t_2)^\top k, \qquad
    \frac{\partial}{\partial n} = P_n\Bigl(x_n k + \mu\, \bigl(\tfrac{\partial T}{\partial n}\bigr)^{\!\top} k
    + \sqrt\lambda\, x_\tau\, a_T\Bigr),

with :math:`T = y_1 t_1 + y_2 t_2` and :math:`P_n = I - n n^\top` (a normal is a unit vector: its
derivative is tangent to the sphere). How :math:`T` turns with :math:`n` is the tangent frame's
convention:

* ``frame="grasp"`` (pyramids): the frame of :func:`~._contacts.tangent_basis` or of the grasp's
  given ``tangent``, :math:`t_1 = s/\lVert s\rVert`, :math:`s = e - (e^\top n) n` with :math:`e`
  the fixed axis (or the given tangent), :math:`t_2 = n \times t_1`; planar :math:`t = R n`, R the
  turn by +90°;
* ``frame="free"`` (exact cones): the force leans along the unit tangential direction
  :math:`\hat t` of the optimal direction, which is defined without a frame; kept tangent as
  :math:`n` turns, :math:`d\hat t = -(\hat t^\top dn)\, n`.

The torque weight :math:`\lambda` and the centre :math:`c` are held fixed (for ``lam="auto"``,
the number the grasp resolved it to).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ._arrays import FloatArray
from ._contacts import tangent_basis
from ._grasp import Grasp

FRAMES = ("grasp", "free")


@dataclass(frozen=True)
class ActiveForces:
    r"""Each contact's aggregate of active forces, in the contact's local terms.

    Attributes
    ----------
    normal : ndarray, (n,)
        :math:`x_n = \sum_j \alpha_{ij}`, the normal force.
    tangential : ndarray, (n, d - 1)
        :math:`y = \sum_j \alpha_{ij} (\cos\theta_j, \sin\theta_j)` (planar: the sum of the
        signs), the tangential force divided by :math:`\mu`, in the tangent frame.
    torsion : ndarray, (n,)
        :math:`x_\tau`, the torsional moment (soft fingers; zeros otherwise).
    frame : {"grasp", "free"}
        How the tangential force turns with the normal (see the module docstring).
    """

    normal: FloatArray
    tangential: FloatArray
    torsion: FloatArray
    frame: str = "grasp"


@dataclass(frozen=True)
class ContactDerivatives:
    """Derivatives with respect to each contact's point (n, d), normal (n, d) and friction (n,)."""

    points: FloatArray
    normals: FloatArray
    mu: FloatArray

    def dot(self, points: FloatArray, normals: FloatArray, mu: FloatArray) -> float:
        """The directional derivative along a change of the points, normals and frictions."""
        return float(
            np.sum(self.points * points) + np.sum(self.normals * normals) + np.sum(self.mu * mu)
        )


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross products of (n, 3) arrays (np.cross costs more than the rest here)."""
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def _turn(v: FloatArray) -> FloatArray:
    """Planar vectors turned by +90°: (x, y) -> (-y, x), rows of (n, 2)."""
    return np.stack([-v[:, 1], v[:, 0]], axis=1)


def frame_axes(grasp: Grasp) -> FloatArray:
    r"""The fixed vector :math:`e` each spatial contact's :math:`t_1` is made from, (n, 3).

    It is the grasp's ``tangent`` where given, else the coordinate axis least aligned with the
    normal (the first on ties, as :func:`~._contacts.tangent_basis` picks it).
    """
    if grasp.tangent is not None:
        return np.asarray(grasp.tangent, dtype=float)
    return np.eye(3)[np.argmin(np.abs(grasp.normals), axis=1)]


@dataclass(frozen=True)
class ContactArrays:
    """The contacts of one or more grasps of one dimension, as the chain rule reads them.

    ``arms`` p - c, ``normals``, ``tangents`` (N, d - 1, d), ``mu`` and ``root`` (the square root
    of each contact's grasp's torque weight), ``axes`` (:func:`frame_axes`, spatial only).
    """

    arms: FloatArray
    normals: FloatArray
    tangents: FloatArray
    mu: FloatArray
    root: FloatArray
    axes: FloatArray | None

    @classmethod
    def of(cls, grasps: list[Grasp]) -> ContactArrays:
        """The contacts of ``grasps`` (one dimension), grasp after grasp."""
        spatial = grasps[0].dim == 3
        normals = np.concatenate([g.normals for g in grasps])
        if all(g.tangent is None for g in grasps):  # (one call: the grasps' own convention)
            tangents = tangent_basis(normals)
        else:
            tangents = np.concatenate([g.tangents for g in grasps])
        return cls(
            np.concatenate([g.points - g.center for g in grasps]),
            normals,
            tangents,
            np.concatenate([g.mu for g in grasps]),
            np.concatenate([np.full(g.n_contacts, np.sqrt(g.lam)) for g in grasps]),
            np.concatenate([frame_axes(g) for g in grasps]) if spatial else None,
        )


def wrench_functional_derivatives(
    grasp: Grasp, direction: FloatArray, forces: ActiveForces
) -> ContactDerivatives:
    r"""The derivatives of :math:`\sum_{ij}\alpha_{ij} a^\top w_{ij}` (see the module docstring).

    Parameters
    ----------
    grasp : Grasp
    direction : ndarray, (p,)
        The wrench direction :math:`a`.
    forces : ActiveForces
        The weights' aggregates per contact.
    """
    (out,) = derivatives_many([grasp], [direction], [forces])
    return out


def derivatives_many(
    grasps: list[Grasp], directions: list[FloatArray], forces: list[ActiveForces]
) -> list[ContactDerivatives]:
    """:func:`wrench_functional_derivatives` of many grasps of one dimension and frame, at once."""
    contacts = ContactArrays.of(grasps)
    d = grasps[0].dim
    counts = [g.n_contacts for g in grasps]
    a = np.repeat(np.array(directions), counts, axis=0)  # (N, p): each contact's grasp's a
    joined = ActiveForces(
        np.concatenate([f.normal for f in forces]),
        np.concatenate([f.tangential for f in forces]),
        np.concatenate([f.torsion for f in forces]),
        forces[0].frame,
    )
    d_points, d_normals, d_mu = contact_derivatives(contacts, a[:, :d], a[:, d:], joined)
    bounds = np.cumsum([0, *counts])
    return [
        ContactDerivatives(d_points[b:e], d_normals[b:e], d_mu[b:e])
        for b, e in itertools.pairwise(bounds)
    ]


def contact_derivatives(
    c: ContactArrays, a_force: FloatArray, a_torque: FloatArray, forces: ActiveForces
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The chain rule on contact arrays: derivatives by point, normal and friction of each."""
    d = c.normals.shape[1]
    n, r, root, mu = c.normals, c.arms, c.root, c.mu
    y = forces.tangential
    tangential = np.einsum("ik,ikd->id", y, c.tangents)  # T = y1 t1 + y2 t2
    force = forces.normal[:, None] * n + mu[:, None] * tangential
    if d == 2:
        k = a_force + (root * a_torque[:, 0])[:, None] * _turn(r)
        d_points = (root * a_torque[:, 0])[:, None] * np.stack([force[:, 1], -force[:, 0]], axis=1)
    else:
        k = a_force + root[:, None] * _cross(a_torque, r)
        d_points = root[:, None] * _cross(force, a_torque)
    d_mu = np.einsum("id,id->i", tangential, k)
    turned = _tangent_turn(c, forces, tangential, k)
    d_normals = forces.normal[:, None] * k + mu[:, None] * turned
    if d == 3:
        d_normals = d_normals + (root * forces.torsion)[:, None] * a_torque
    d_normals = d_normals - np.einsum("id,id->i", d_normals, n)[:, None] * n
    return d_points, d_normals, d_mu


def _tangent_turn(
    c: ContactArrays, forces: ActiveForces, tangential: FloatArray, k: FloatArray
) -> FloatArray:
    r""":math:`(\partial T/\partial n)^\top k` for each contact, (N, d)."""
    n = c.normals
    if forces.frame == "free":
        return -np.einsum("id,id->i", n, k)[:, None] * tangential
    y = forces.tangential
    if n.shape[1] == 2:  # t = R n, so T = y R n and (dT/dn)^T k = y R^T k
        return y[:, :1] * -_turn(k)
    assert c.axes is not None
    e = c.axes
    s = e - np.einsum("id,id->i", e, n)[:, None] * n
    length = np.linalg.norm(s, axis=1)
    t1 = s / length[:, None]

    def t1_transpose(v: FloatArray) -> FloatArray:
        # (dt1/dn)^T v with dt1/dn = (I - t1 t1^T)/|s| (-n e^T - (e.n) I)
        w = (v - np.einsum("id,id->i", t1, v)[:, None] * t1) / length[:, None]
        return -np.einsum("id,id->i", n, w)[:, None] * e - np.einsum("id,id->i", e, n)[:, None] * w

    # T = y1 t1 + y2 (n x t1): (dT/dn)^T k = y1 (dt1/dn)^T k + y2 (t1 x k + (dt1/dn)^T (k x n))
    return y[:, :1] * t1_transpose(k) + y[:, 1:2] * (_cross(t1, k) + t1_transpose(_cross(k, n)))


__all__ = [
    "FRAMES",
    "ActiveForces",
    "ContactArrays",
    "ContactDerivatives",
    "contact_derivatives",
    "derivatives_many",
    "frame_axes",
    "wrench_functional_derivatives",
]
