r"""Closing directions: Dex-Net's cosine factors, its slip check, and the force sets they make.

Dex-Net's ``Contact3D`` knows the direction :math:`\hat a_i` in which the gripper closed on it
(``in_direction``). Two things follow from it:

*cosine factor* (``normal_force_magnitude``)
    :math:`c_i = \max(0, \hat a_i \cdot n_i)` with :math:`n_i` the inward normal; every wrench of
    contact i is multiplied by :math:`c_i` (1 when there is no closing direction).
*slip check* (``friction_cone``)
    the contact slips, and Dex-Net's ``grasp_quality`` returns 0 for the whole grasp, when
    :math:`\mu c_i < \|(\hat a_i \cdot t_1, \hat a_i \cdot t_2)\|`, i.e. when the closing
    direction lies outside the friction cone.

A wrench set whose contact i is scaled by :math:`c_i` is, in graspopt's terms, a force set: the
per-contact limits :math:`0 \le g_i \le c_i` for L∞ (:class:`~graspopt.Weighted`), and
:math:`\sum_i g_i / c_i \le 1` for L1 (:class:`ScaledL1`), whose wrench set is
:math:`\operatorname{conv}(\{0\} \cup \{c_i w_{ij}\})`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ...core._arrays import FloatArray, unit_rows
from ...core._forcesets import L1, ForceSet, LInf, Polyhedral, Weighted, as_force_set
from ...errors import InvalidGraspError

COSINE_ZERO = 1e-12
"""Cosine factors at or below this count as zero: the contact cannot push and is left out."""


def _unit(rows: ArrayLike, name: str) -> FloatArray:
    """Rows divided by their norms (as Dex-Net normalises ``in_direction``)."""
    a = np.asarray(rows, dtype=float)
    length = np.linalg.norm(a, axis=1, keepdims=True)
    if np.any(length <= 0):
        raise InvalidGraspError(f"a {name} has zero length")
    return a / length


def _normals(rows: ArrayLike) -> FloatArray:
    """Unit normals, kept as they are when already unit (as :class:`~graspopt.Grasp` keeps them)."""
    n = np.asarray(rows, dtype=float)
    units, length = unit_rows(n)
    if np.any(length <= 0):
        raise InvalidGraspError("a contact normal has zero length")
    return units


def cosine_factors(normals: ArrayLike, approach: ArrayLike | None) -> FloatArray:
    r"""Dex-Net's :math:`c_i = \max(0, \hat a_i \cdot n_i)` for inward normals (1 without ``approach``).

    Examples
    --------
    >>> cosine_factors([[-1, 0, 0], [1, 0, 0]], [[-1, 1, 0], [1, 0, 0]]).round(4).tolist()
    [0.7071, 1.0]
    """
    n = _normals(normals)
    if approach is None:
        return np.ones(n.shape[0])
    a = np.asarray(approach, dtype=float)
    if a.shape != n.shape:
        raise InvalidGraspError(f"approach must have the normals' shape {n.shape}, got {a.shape}")
    return np.maximum(np.einsum("ij,ij->i", _unit(a, "closing direction"), n), 0.0)


def slipping_contacts(
    normals: ArrayLike, approach: ArrayLike, mu: ArrayLike, tangents: ArrayLike
) -> FloatArray:
    r"""Dex-Net's slip check per contact: ``True`` where :math:`\mu_i c_i < \|\hat a_{i,t}\|`.

    ``tangents`` are the first tangents of Dex-Net's frame (its :math:`t_1`); the check uses
    :math:`t_2 = n \times t_1` as Dex-Net does.

    Examples
    --------
    >>> slipping_contacts([[0, 0, 1]], [[1, 0, 1]], [0.5], [[1, 0, 0]]).tolist()
    [True]
    """
    n = _normals(normals)
    a = _unit(approach, "closing direction")
    t1 = np.asarray(tangents, dtype=float)
    t2 = np.cross(n, t1)
    tangential = np.hypot(np.einsum("ij,ij->i", a, t1), np.einsum("ij,ij->i", a, t2))
    friction = np.asarray(mu, dtype=float) * cosine_factors(n, a)
    return np.asarray(friction < tangential)


class ScaledL1(Polyhedral):
    r"""L1 over contacts whose wrenches are scaled by :math:`c_i > 0`: :math:`\sum_i g_i / c_i \le 1`.

    Its wrench set is :math:`\operatorname{conv}(\{0\} \cup \{c_i w_{ij}\})`.

    Examples
    --------
    >>> fs = ScaledL1([0.5, 1.0])
    >>> float(fs.support(np.array([1.0, 0.8])))
    0.8
    """

    factors: tuple[float, ...]

    def __init__(self, factors: ArrayLike) -> None:
        c = np.asarray(factors, dtype=float).reshape(-1)
        if c.size == 0 or not np.all(np.isfinite(c)) or np.any(c <= COSINE_ZERO):
            raise InvalidGraspError(f"scale factors must be finite and > 0, got {c.tolist()}")
        # (Polyhedral's boundedness LP is not needed: c > 0 bounds every g_i by c_i)
        object.__setattr__(self, "A", (1.0 / c)[None, :])
        object.__setattr__(self, "b", np.ones(1))
        object.__setattr__(self, "factors", tuple(float(v) for v in c))
        object.__setattr__(self, "name", "l1-scaled")

    def support(self, scores: FloatArray) -> FloatArray:
        return np.maximum(np.max(scores * np.asarray(self.factors), axis=-1), 0.0)

    def maximizer(self, scores: FloatArray) -> FloatArray:
        c = np.asarray(self.factors)
        weighted = scores * c
        g = np.zeros_like(scores)
        best = np.argmax(weighted, axis=-1)[..., None]
        np.put_along_axis(g, best, 1.0, axis=-1)
        return np.asarray(g * c * (np.take_along_axis(weighted, best, axis=-1) > 0))


def cosine_force_set(norm: str | ForceSet, factors: ArrayLike) -> ForceSet:
    r"""The force set of a grasp whose contact wrenches are scaled by ``factors`` (all > 0).

    All factors 1 give the plain norm; otherwise L∞ becomes :math:`0 \le g_i \le c_i` and L1
    :class:`ScaledL1`.
    """
    force_set = as_force_set(norm)
    c = np.asarray(factors, dtype=float).reshape(-1)
    if np.any(c <= COSINE_ZERO):
        raise InvalidGraspError(
            "cosine factors must be > 0 here; leave out contacts that cannot push"
        )
    if np.all(c == 1.0):
        return force_set
    if isinstance(force_set, LInf):
        return Weighted(c)
    if isinstance(force_set, L1):
        return ScaledL1(c)
    raise InvalidGraspError(
        f"cosine-weighted edges are defined for the l1 and linf force sets, not {force_set.name!r}"
    )


__all__ = [
    "COSINE_ZERO",
    "ScaledL1",
    "cosine_factors",
    "cosine_force_set",
    "slipping_contacts",
]
