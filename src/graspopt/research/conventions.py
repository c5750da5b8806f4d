r"""Other tools' conventions, so that graspopt's numbers can be compared with theirs.

Hull-based tools compute the same measure as graspopt, :math:`Q = \min_{\|u\|=1} h_W(u)`, but they
build the wrench set with different choices. A :class:`Convention` names those choices:

``torque``
    How a torque :math:`\tau = (p - c) \times f` enters the wrench :math:`(f, s\,\tau)`:

    * ``"lambda"``: graspopt's :math:`s = \sqrt\lambda` with the given ``lam``;
    * ``"max_radius"``: GraspIt!'s :math:`s = 1/\rho_{\max}`, :math:`\rho_{\max}` the largest
      distance from the centre of gravity to a vertex of the object (``vertices``; the contacts
      when no vertices are given), so :math:`\lambda = 1/\rho_{\max}^2`;
    * ``"scaling"``: Dex-Net's :math:`s` = ``torque_scaling`` from its configuration,
      :math:`\lambda = s^2`;
    * ``"none"``: the raw torque, :math:`\lambda = 1`.

``edges``
    The number of friction-pyramid edges (GraspIt! and Dex-Net default to 8), all with unit normal
    component.

``cosine_weighted``
    Dex-Net multiplies every wrench of contact :math:`i` by
    :math:`c_i = \max(0, \hat a_i \cdot n_i)`, the cosine between the gripper's approach direction
    at that contact and the inward normal (its ``normal_force_magnitude``). For L∞ this is the
    per-contact limit :math:`b_i = c_i` (:class:`~graspopt.Weighted`); for L1 it is the bound
    :math:`\sum_i g_i / c_i \le 1` (:class:`~graspopt.Polyhedral`); a contact with :math:`c_i = 0`
    contributes nothing.

``non_closure``
    What the tool reports for a grasp that is not force closure: GraspIt!'s epsilon quality is
    :math:`-1`, Dex-Net's and graspopt's is 0.

Examples
--------
>>> from graspopt.conventions import CONVENTIONS
>>> CONVENTIONS["graspit"].edges, CONVENTIONS["graspit"].torque
(8, 'max_radius')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import FloatArray
from ..core.forcesets import L1, ForceSet, LInf, Polyhedral, Weighted, as_force_set
from ..core.grasp import Grasp, characteristic_length
from ..errors import InvalidGraspError

TORQUE_CONVENTIONS = ("lambda", "max_radius", "scaling", "none")

COSINE_ZERO = 1e-12
"""Cosine factors at or below this count as zero: the contact cannot push and is dropped."""


@dataclass(frozen=True)
class Convention:
    """How a tool builds its wrench set (see the module docstring).

    Parameters
    ----------
    name : str
    torque : {"lambda", "max_radius", "scaling", "none"}
    edges : int or None
        Pyramid edges the tool uses; ``None`` keeps what the grasp record says.
    cosine_weighted : bool
    non_closure : float
        The value the tool reports for a grasp that is not force closure.
    description : str
    """

    name: str
    torque: str = "lambda"
    edges: int | None = None
    cosine_weighted: bool = False
    non_closure: float = 0.0
    description: str = ""

    def __post_init__(self) -> None:
        if self.torque not in TORQUE_CONVENTIONS:
            raise InvalidGraspError(
                f"torque convention {self.torque!r} is not one of {', '.join(TORQUE_CONVENTIONS)}"
            )


CONVENTIONS: dict[str, Convention] = {
    "graspopt": Convention(
        "graspopt",
        torque="lambda",
        description="graspopt: torque times sqrt(lam), the record's edges, 0 if not force closure",
    ),
    "graspit": Convention(
        "graspit",
        torque="max_radius",
        edges=8,
        non_closure=-1.0,
        description="GraspIt!: torque / maxRadius (largest centre-to-vertex distance), 8 edges, "
        "-1 if not force closure",
    ),
    "dexnet": Convention(
        "dexnet",
        torque="scaling",
        edges=8,
        cosine_weighted=True,
        description="Dex-Net: torque * torque_scaling, 8 edges weighted by the approach cosine, "
        "0 if not force closure",
    ),
}


def get_convention(name: str | Convention) -> Convention:
    """A preset by name (``"graspopt"``, ``"graspit"``, ``"dexnet"``) or a :class:`Convention`."""
    if isinstance(name, Convention):
        return name
    key = str(name).lower().replace("-", "").replace("!", "")
    if key not in CONVENTIONS:
        raise InvalidGraspError(
            f"unknown convention {name!r}; choose one of {', '.join(map(repr, CONVENTIONS))}"
        )
    return CONVENTIONS[key]


def torque_lambda(
    torque: str,
    *,
    lam: float | None = None,
    torque_scaling: float | None = None,
    max_radius: float | None = None,
    vertices: ArrayLike | None = None,
    points: ArrayLike | None = None,
    center: ArrayLike | None = None,
) -> float:
    r"""graspopt's torque weight :math:`\lambda` for a tool's torque convention.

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
            source = vertices if vertices is not None else points
            if source is None:
                raise InvalidGraspError(
                    "torque convention 'max_radius' (GraspIt!) needs max_radius, vertices or points"
                )
            max_radius = characteristic_length(source, center)
        if not np.isfinite(max_radius) or max_radius <= 0:
            raise InvalidGraspError(f"max_radius must be positive and finite, got {max_radius}")
        return 1.0 / float(max_radius) ** 2
    raise InvalidGraspError(
        f"torque convention {torque!r} is not one of {', '.join(TORQUE_CONVENTIONS)}"
    )


def cosine_factors(
    points: ArrayLike, normals: ArrayLike, approach: ArrayLike | None = None
) -> FloatArray:
    r"""Dex-Net's per-contact factors :math:`c_i = \max(0, \hat a_i \cdot \hat n_i)`.

    Parameters
    ----------
    points, normals : array_like, shape (n, d)
        Contacts and their inward normals.
    approach : array_like, shape (n, d), optional
        The direction in which the gripper closes at each contact. Default for two contacts: along
        the grasp axis, from each contact towards the other (a parallel-jaw grasp).

    Examples
    --------
    >>> cosine_factors([[1, 0], [-1, 0]], [[-1, 1], [1, 0]]).round(4).tolist()
    [0.7071, 1.0]
    """
    pts = np.asarray(points, dtype=float)
    nrm = np.asarray(normals, dtype=float)
    nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    if approach is None:
        if pts.shape[0] != 2:
            raise InvalidGraspError(
                "cosine-weighted edges need approach directions unless the grasp has two contacts "
                f"(a parallel-jaw axis); this grasp has {pts.shape[0]}"
            )
        axis = pts[1] - pts[0]
        if np.linalg.norm(axis) == 0:
            raise InvalidGraspError(
                "the two contacts coincide: no grasp axis for the cosine factor"
            )
        app = np.stack([axis, -axis])
    else:
        app = np.asarray(approach, dtype=float)
        if app.shape != pts.shape:
            raise InvalidGraspError(f"approach must have shape {pts.shape}, got {app.shape}")
    app = app / np.linalg.norm(app, axis=1, keepdims=True)
    return np.maximum(np.sum(app * nrm, axis=1), 0.0)


class ScaledL1(Polyhedral):
    r"""L1 over contacts whose wrenches are scaled by :math:`c_i > 0`.

    The bound is :math:`\sum_i g_i / c_i \le 1`.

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
        super().__init__((1.0 / c)[None, :], [1.0])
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
        return g * c * (np.take_along_axis(weighted, best, axis=-1) > 0)


def cosine_force_set(norm: str | ForceSet, factors: FloatArray) -> ForceSet:
    r"""The force set of a grasp whose contact wrenches are scaled by ``factors`` (all > 0).

    L∞ becomes the box :math:`0 \le g_i \le c_i`; L1 becomes :class:`ScaledL1`,
    :math:`\sum_i g_i / c_i \le 1`.
    """
    force_set = as_force_set(norm)
    c = np.asarray(factors, dtype=float)
    if np.any(c <= COSINE_ZERO):
        raise InvalidGraspError("cosine factors must be > 0 here; drop contacts that cannot push")
    if isinstance(force_set, LInf):
        return Weighted(c)
    if isinstance(force_set, L1):
        return ScaledL1(c)
    raise InvalidGraspError(
        f"cosine-weighted edges are defined for the l1 and linf force sets, not {force_set.name!r}"
    )


def build(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike,
    *,
    convention: str | Convention = "graspopt",
    norm: str = "l1",
    edges: int = 8,
    center: ArrayLike | None = None,
    lam: float | None = None,
    torque_scaling: float | None = None,
    max_radius: float | None = None,
    vertices: ArrayLike | None = None,
    approach: ArrayLike | None = None,
    cosine: ArrayLike | None = None,
    **grasp_options: Any,
) -> tuple[Grasp, ForceSet]:
    """The graspopt grasp and force set that reproduce a tool's wrench set.

    The convention's ``edges`` (if set) overrides ``edges``. Cosine factors come from ``cosine``
    if given, else from ``approach`` (see :func:`cosine_factors`); contacts with a zero factor are
    dropped.

    Examples
    --------
    >>> g, fs = build([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5,
    ...               convention="graspit", vertices=[[2, 0, 0], [-1, 0, 0]])
    >>> g.edges, g.lam, fs.name
    (8, 0.25, 'l1')
    """
    conv = get_convention(convention)
    pts = np.asarray(points, dtype=float)
    nrm = np.asarray(normals, dtype=float)
    mu_arr = np.broadcast_to(np.asarray(mu, dtype=float), (pts.shape[0],)).copy()
    weight = torque_lambda(
        conv.torque,
        lam=1.0 if lam is None and conv.torque == "lambda" else lam,
        torque_scaling=torque_scaling,
        max_radius=max_radius,
        vertices=vertices,
        points=pts,
        center=center,
    )
    force_set = as_force_set(norm)
    if conv.cosine_weighted:
        c = (
            np.asarray(cosine, dtype=float).reshape(-1)
            if cosine is not None
            else cosine_factors(pts, nrm, approach)
        )
        if c.shape != (pts.shape[0],):
            raise InvalidGraspError(f"cosine needs one factor per contact ({pts.shape[0]})")
        keep = c > COSINE_ZERO
        if not np.any(keep):
            raise InvalidGraspError("every cosine factor is zero: no contact can push")
        pts, nrm, mu_arr, c = pts[keep], nrm[keep], mu_arr[keep], c[keep]
        force_set = cosine_force_set(force_set, c)
    grasp = Grasp(
        pts,
        nrm,
        mu_arr,
        edges=conv.edges if conv.edges is not None else edges,
        lam=weight,
        center=center,
        **grasp_options,
    )
    return grasp, force_set


__all__ = [
    "CONVENTIONS",
    "TORQUE_CONVENTIONS",
    "Convention",
    "ScaledL1",
    "build",
    "cosine_factors",
    "cosine_force_set",
    "get_convention",
    "torque_lambda",
]
