r"""Contact models: tangent bases, friction-cone generators, edge and face contacts.

Conventions
-----------
Contact :math:`i` has a point :math:`p_i`, a unit normal :math:`n_i` pointing **into** the object and a
friction coefficient :math:`\mu_i \ge 0`. A contact force is written in *local coordinates*

.. math::

    x_i = (f_n, f_{t_1}[, f_{t_2}][, \tau_n]), \qquad
    f_i = f_n n_i + f_{t_1} t_{1,i} [+ f_{t_2} t_{2,i}],

where :math:`\tau_n` is the torsional moment about :math:`n_i` of a soft finger.

Tangent basis
    Planar: :math:`t = (-n_y, n_x)`, the normal turned by +90°.
    Spatial: :math:`t_1` is the coordinate axis least aligned with :math:`n` (the first one on ties),
    made orthogonal to :math:`n` and normalised; :math:`t_2 = n \times t_1`, so :math:`(n, t_1, t_2)` is
    a right-handed frame.

Contact models
    ``"frictionless"``: :math:`f = f_n n,\ f_n \ge 0`.
    ``"hard"``: the hard finger with Coulomb friction, :math:`\|f_t\| \le \mu f_n` (the paper's model).
    ``"soft"``: a hard finger that can also apply a torsional moment about its normal,
    :math:`|\tau_n| \le \gamma f_n` with :math:`\gamma` the ``torsion`` coefficient (a length;
    spatial only).

Pyramid generators (the paper's §4.1 normalisation: unit normal component)
    .. math:: e_{ij} = \bigl(1,\ \mu_i\cos\theta_j,\ \mu_i\sin\theta_j\bigr),\qquad \theta_j = 2\pi j/m,

    i.e. :math:`f_{ij} = n_i + \mu_i(\cos\theta_j t_1 + \sin\theta_j t_2)`. A planar cone has its two
    exact edges :math:`n \pm \mu t`; a frictionless contact has the single generator :math:`n`; a soft
    finger has :math:`2m` generators, :math:`(e_{ij}, +\gamma_i)` then :math:`(e_{ij}, -\gamma_i)`.
    The pyramid is inscribed in the circular cone, so its wrench set lies inside the true one.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidGraspError
from ._arrays import FloatArray, numeric_array, real_number

CONTACT_MODELS = ("frictionless", "hard", "soft")
CONE_MODELS = ("pyramid", "exact")


def tangent_basis(normals: ArrayLike) -> FloatArray:
    """Orthonormal tangent vectors of unit normals.

    Parameters
    ----------
    normals : array_like, shape (n, d)
        Unit normals, d = 2 or 3.

    Returns
    -------
    ndarray, shape (n, d - 1, d)
        ``t[i, k]`` is the k-th tangent of contact i (see the module docstring for the convention).

    Examples
    --------
    >>> tangent_basis([[0.0, 0.0, 1.0]]).round(3).tolist()
    [[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]
    """
    if isinstance(normals, np.ndarray) and normals.dtype == np.float64:
        n: FloatArray = normals  # (the grasp's own unit normals: no copy, no finiteness pass)
    else:
        n = numeric_array(normals, "normals")
        if not np.all(np.isfinite(n)):
            raise InvalidGraspError("normals must be finite unit vectors")
    if n.ndim != 2 or n.shape[1] not in (2, 3):
        raise InvalidGraspError(f"normals must have shape (n, 2) or (n, 3), got {n.shape}")
    if n.shape[1] == 2:
        return np.stack([-n[:, 1], n[:, 0]], axis=1)[:, None, :]
    axis = _AXES[np.argmin(np.abs(n), axis=1)]
    basis = np.empty((n.shape[0], 2, 3))
    t1 = axis - (axis * n).sum(axis=1, keepdims=True) * n
    t1 /= np.sqrt((t1 * t1).sum(axis=1, keepdims=True))
    basis[:, 0] = t1
    basis[:, 1] = n[:, _NEXT] * t1[:, _AFTER] - n[:, _AFTER] * t1[:, _NEXT]  # n x t1
    return basis


_AXES = np.eye(3)
_NEXT, _AFTER = [1, 2, 0], [2, 0, 1]
"""(Index lists for the cross product (a x b)_k = a_(k+1) b_(k+2) - a_(k+2) b_(k+1): np.cross
costs more than the whole tangent basis of a few contacts.)"""


def local_dimension(contact: str, dim: int) -> int:
    """Number k of local force coordinates of one contact (see the module docstring)."""
    if contact == "frictionless":
        return 1
    if contact == "hard":
        return dim
    return 4  # soft, spatial only


def generator_count(contact: str, dim: int, edges: int) -> int:
    """The number m of pyramid generators of one contact (see :func:`local_generators`)."""
    if contact == "frictionless":
        return 1
    if dim == 2:
        return 2
    return edges if contact == "hard" else 2 * edges


@functools.lru_cache(maxsize=64)
def edge_directions(edges: int) -> FloatArray:
    r"""The unit tangent directions of a spatial pyramid's ``edges`` generators, shape (m, 2).

    They are :math:`(\cos\theta_j, \sin\theta_j)`, :math:`\theta_j = 2\pi j/m` (computed once per
    m, read-only: the compiled wrenches take the same table).
    """
    theta = 2.0 * np.pi * np.arange(edges) / edges
    table = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    table.setflags(write=False)
    return table


def local_generators(
    contact: str, mu: FloatArray, edges: int, dim: int, torsion: FloatArray
) -> FloatArray:
    r"""Friction-pyramid generators in local coordinates, shape (n, k, m).

    Every generator has unit normal component (first coordinate 1), so a non-negative combination
    :math:`\sum_j \alpha_{ij} e_{ij}` has normal force :math:`\sum_j \alpha_{ij}`.
    """
    n = mu.shape[0]
    if contact == "frictionless":
        return np.ones((n, 1, 1))
    if dim == 2:
        signs = np.array([1.0, -1.0])
        return np.stack([np.ones((n, 2)), mu[:, None] * signs], axis=1)
    directions = edge_directions(edges)
    cone = np.stack(
        [np.ones((n, edges)), mu[:, None] * directions[:, 0], mu[:, None] * directions[:, 1]],
        axis=1,
    )
    if contact == "hard":
        return cone
    twist = np.concatenate([np.ones(edges), -np.ones(edges)])
    return np.concatenate(
        [np.tile(cone, (1, 1, 2)), (torsion[:, None] * twist)[:, None, :]], axis=1
    )


@dataclass(frozen=True)
class Contact:
    """One point contact: a point, an inward normal, and optionally its own friction and torsion.

    ``mu`` or ``torsion`` left as ``None`` take the grasp-wide value given to
    :meth:`graspopt.Grasp.from_contacts`. The fields are checked when the contact is made (finite
    2- or 3-vectors of one dimension, a non-zero normal, ``mu`` and ``torsion`` finite and >= 0).
    """

    point: tuple[float, ...]
    normal: tuple[float, ...]
    mu: float | None = None
    torsion: float | None = None

    def __post_init__(self) -> None:
        point = _as_vector(self.point, "point")
        normal = _as_vector(self.normal, "normal")
        if len(point) != len(normal):
            raise InvalidGraspError(
                f"point and normal of a contact must have one dimension, got {len(point)} "
                f"and {len(normal)}"
            )
        if not any(normal):
            raise InvalidGraspError("the normal of a contact has zero length")
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "normal", normal)
        for name in ("mu", "torsion"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, real_number(value, name, minimum=0.0))


def _as_vector(value: ArrayLike, name: str) -> tuple[float, ...]:
    vec = numeric_array(value, name, max_size=3)
    if vec.ndim != 1 or vec.shape[0] not in (2, 3):
        raise InvalidGraspError(f"{name} must be a 2- or 3-vector, got shape {vec.shape}")
    if not np.all(np.isfinite(vec)):
        raise InvalidGraspError(f"{name} contains NaN or inf: {vec.tolist()}")
    return tuple(float(v) for v in vec)


def edge_contact(
    start: ArrayLike, end: ArrayLike, normal: ArrayLike, mu: float | None = None
) -> tuple[Contact, Contact]:
    """An edge contact as its two end-point contacts (paper §2).

    A force distributed along a flat edge is a convex combination of forces at its ends, so the two
    end-point contacts with the edge's normal span the same wrench set.

    Examples
    --------
    >>> a, b = edge_contact([0, 0], [1, 0], [0, 1], mu=0.3)
    >>> a.point, b.point, a.normal
    ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))
    """
    p0, p1, nrm = _as_vector(start, "start"), _as_vector(end, "end"), _as_vector(normal, "normal")
    if not len(p0) == len(p1) == len(nrm):
        raise InvalidGraspError("start, end and normal of an edge contact must have one dimension")
    if p0 == p1:
        raise InvalidGraspError(f"edge contact has zero length: start = end = {p0}")
    return Contact(p0, nrm, mu), Contact(p1, nrm, mu)


def face_contact(
    vertices: ArrayLike, normal: ArrayLike, mu: float | None = None
) -> tuple[Contact, ...]:
    """A flat face contact as one contact at each vertex of the face (paper §2).

    Parameters
    ----------
    vertices : array_like, shape (k, 3)
        The face's vertices, k >= 3.
    normal : array_like, shape (3,)
        The inward normal shared by the face.
    """
    verts = numeric_array(vertices, "vertices", max_size=3 * 2**16)
    if verts.ndim != 2 or verts.shape[0] < 3 or verts.shape[1] != 3:
        raise InvalidGraspError(
            f"a face contact needs at least 3 spatial vertices, shape (k, 3); got {verts.shape}"
        )
    nrm = _as_vector(normal, "normal")
    return tuple(Contact(_as_vector(v, f"vertices[{k}]"), nrm, mu) for k, v in enumerate(verts))
