r"""The grasp model: contacts on an object, their friction and the wrench-space metric.

A :class:`Grasp` is immutable and validated when built: a bad argument raises
:class:`~graspopt.InvalidGraspError` naming the argument and, where it applies, the contact index.
Text, booleans, ``None`` and ragged lists are refused where numbers are expected (see
:func:`graspopt.core._arrays.numeric_array`), and a grasp too large for its arrays to fit the
documented bounds (:data:`MAX_EDGES`, :data:`MAX_GENERATORS`) is refused before they are made.

Wrench-space metric (paper §4): :math:`\|w\|^2 = \|F\|^2 + \lambda\|\tau\|^2`. graspopt stores the
torque multiplied by :math:`\sqrt\lambda`, so that the plain Euclidean norm of a stored wrench is the
paper's norm. The usual choice is :math:`\lambda = 1/\rho^2`, with :math:`\rho` a characteristic
length of the object (see :func:`torque_weight`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidGraspError, ProblemTooLargeError, UnitsWarning
from ._arrays import (
    UNIT_RTOL,
    FloatArray,
    check_option,
    numeric_array,
    real_number,
    unit_rows,
    whole_number,
)
from ._contacts import (
    CONE_MODELS,
    CONTACT_MODELS,
    Contact,
    generator_count,
    local_dimension,
    local_generators,
    tangent_basis,
)

MIN_SPATIAL_EDGES = 3

MAX_EDGES = 2**16
"""Largest number of pyramid edges per contact (65,536: a pyramid of 4,096 edges is already within
3e-7 of its circular cone)."""

MAX_GENERATORS = 2**20
r"""Largest number of friction-cone generators of one grasp, :math:`n` contacts times the
generators per contact (1 frictionless, 2 planar, ``edges`` hard spatial, ``2 * edges`` soft).
It bounds the memory of a grasp's arrays before any is allocated: the primitive wrenches
(:func:`~graspopt.core._wrench.primitive_wrenches`, 6 floats per generator) take at most 48 MiB."""

MAX_FRICTION = 1e150
r"""Largest friction or torsion coefficient: a generator :math:`(1, \mu)` then has a squared length
that is still a float (the quality metric is Euclidean)."""

GRASP_FIELDS = (
    "points",
    "normals",
    "mu",
    "contact",
    "cone",
    "edges",
    "lam",
    "center",
    "torsion",
    "tangent",
)
"""The constructor arguments of :class:`Grasp`, in order: the fields of :meth:`Grasp.to_dict`."""


def _point_rows(value: ArrayLike, name: str) -> FloatArray:
    """Points as a finite (n, d) array, d = 2 or 3 (a single d-vector is one row)."""
    arr = numeric_array(value, name, max_size=3 * MAX_GENERATORS)
    if arr.ndim == 1 and arr.shape[0] in (2, 3):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] not in (2, 3) or arr.shape[0] == 0:
        raise InvalidGraspError(
            f"{name} must have shape (n, 2) or (n, 3) with n >= 1, got {arr.shape}"
        )
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if bad.size:
        raise InvalidGraspError(
            f"{name} of contact {bad[0]} contains NaN or inf: {arr[bad[0]].tolist()}"
        )
    return arr


class _DefaultWeight(float):
    """The default torque weight, 1: a float that tells it was not given."""


DEFAULT_LAM: float = _DefaultWeight(1.0)
"""The default ``lam`` of a :class:`Grasp` (1; a grasp far from unit size then warns)."""

UNIT_SCALE_RANGE = (0.1, 10.0)
"""Contacts whose largest distance from the centre lies in this range are near unit size: the
default torque weight of 1 is then a reasonable one, and no :class:`~graspopt.UnitsWarning` is
issued."""


def _warn_if_unit_dependent(points: FloatArray, center: FloatArray) -> None:
    """Warn (:class:`~graspopt.UnitsWarning`) when the default ``lam=1`` meets contacts far from unit size.

    A size that overflows gets nothing here: the grasp's own checks say so.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        rho = float(np.max(np.linalg.norm(points - center, axis=1)))
    low, high = UNIT_SCALE_RANGE
    if math.isfinite(rho) and rho > 0 and not low <= rho <= high:
        warnings.warn(
            f"lam defaults to 1, but the contacts lie up to {rho:.3g} from the centre: Q depends "
            f"on the unit of length. Give lam='auto' (1/rho^2 = {1 / rho**2:.3g}, the same in "
            "any unit) or lam=1 to keep this weight",
            UnitsWarning,
            stacklevel=3,
        )


def characteristic_length(points: ArrayLike, center: ArrayLike | None = None) -> float:
    """The largest distance from ``center`` (default the origin) to ``points``: a size ρ of the object.

    Distances are taken without overflow (each row scaled by its largest entry first); a size that
    is zero or not a finite float is an error.

    Examples
    --------
    >>> characteristic_length([[3.0, 4.0], [1.0, 0.0]])
    5.0
    """
    pts = _point_rows(points, "points")
    dim = pts.shape[1]
    if center is None:
        c = np.zeros(dim)
    else:
        c = numeric_array(center, "center").reshape(-1)
        if c.shape != (dim,) or not np.all(np.isfinite(c)):
            raise InvalidGraspError(f"center must be a finite {dim}-vector, got {c.tolist()}")
    with np.errstate(over="ignore", invalid="ignore"):
        offsets = pts - c
        peak = np.max(np.abs(offsets), axis=1)
        rho = float(np.max(peak * unit_rows(offsets)[1]))
    if not np.isfinite(rho):
        raise InvalidGraspError(
            "characteristic length overflows: the points are too far from the centre for a float"
        )
    if rho <= 0.0:
        raise InvalidGraspError(
            "characteristic length is zero: all points coincide with the centre"
        )
    return rho


ROTATION_ATOL = 1e-9
"""How far from orthogonal (entrywise, in R^T R - I) a rotation given to :meth:`Grasp.transformed`
may be."""


TORQUE_WEIGHT_RANGE = (float(np.finfo(float).tiny), float(np.finfo(float).max))
r"""The torque weights :math:`\lambda = 1/\rho^2` that are normal floats: sizes :math:`\rho`
from about 1e-154 to 1e154."""


def torque_weight(rho: float) -> float:
    r"""The torque weight :math:`\lambda = 1/\rho^2` for a characteristic length :math:`\rho`.

    With it, a force of magnitude 1 applied at distance :math:`\rho` from the centre has a torque of
    wrench-space magnitude 1: forces and torques weigh the same at the object's scale, and the
    quality becomes invariant to the unit of length. A :math:`\rho` whose :math:`\lambda` is not a
    normal float (:data:`TORQUE_WEIGHT_RANGE`: :math:`\rho` outside about [1e-154, 1e154]) is
    refused rather than rounded to 0 or inf.

    Examples
    --------
    >>> torque_weight(0.5)
    4.0
    """
    length = real_number(rho, "characteristic length", positive=True)
    with np.errstate(over="ignore", under="ignore"):
        lam = float(np.float64(1.0) / np.float64(length) / np.float64(length))
    low, high = TORQUE_WEIGHT_RANGE
    if not low <= lam <= high:
        raise InvalidGraspError(
            f"characteristic length {length:g}: the torque weight 1/rho^2 = "
            f"{'inf' if lam > high else 'zero'} is not representable as a float; express the "
            "grasp in a unit of length nearer its size, or give lam explicitly"
        )
    return lam


def _per_contact(value: ArrayLike, n: int, name: str) -> FloatArray:
    arr = numeric_array(value, name, max_size=MAX_GENERATORS)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InvalidGraspError(
            f"{name} must be a scalar or one value per contact ({n}), got {arr.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(arr) | (arr < 0) | (arr > MAX_FRICTION))
    if bad.size:
        raise InvalidGraspError(
            f"{name} of contact {bad[0]} is {arr[bad[0]]}: it must be finite, >= 0 and at most "
            f"MAX_FRICTION = {MAX_FRICTION:g}"
        )
    return arr


def _tangent_array(tangent: ArrayLike, normals: FloatArray) -> FloatArray:
    t = _point_rows(tangent, "tangent")
    if t.shape != normals.shape or t.shape[1] != 3:
        raise InvalidGraspError(
            f"tangent must have shape {normals.shape} and is for spatial grasps only, got {t.shape}"
        )
    t, length = unit_rows(t)
    if np.any(length == 0):
        raise InvalidGraspError(f"tangent of contact {np.flatnonzero(length == 0)[0]} is zero")
    along = np.sum(t * normals, axis=1, keepdims=True)  # (already orthogonal: keep it exactly)
    t = np.where(np.abs(along) > UNIT_RTOL, t - along * normals, t)
    length = np.linalg.norm(t, axis=1)  # (<= 1: no overflow)
    t = np.where(
        np.abs(length - 1.0)[:, None] > UNIT_RTOL, t / np.maximum(length, 1e-300)[:, None], t
    )
    bad = np.flatnonzero(length <= 1e-9)
    if bad.size:
        raise InvalidGraspError(f"tangent of contact {bad[0]} is parallel to its normal")
    t.setflags(write=False)
    return t


def _check_torques(
    points: FloatArray, center: FloatArray, lam: float, mu: FloatArray, torsion: FloatArray | None
) -> None:
    r"""Refuse a grasp whose wrenches overflow a float.

    Every entry of a primitive wrench is at most
    :math:`\max(1, \sqrt\lambda)\,(\|p - c\|\,(1 + \mu) + \gamma)`, which must be finite.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        offsets = points - center
        reach = float(np.max(np.max(np.abs(offsets), axis=1) * unit_rows(offsets)[1]))
        twist = 0.0 if torsion is None else float(np.max(torsion))
        bound = max(1.0, math.sqrt(lam)) * (reach * (1.0 + float(np.max(mu))) + twist)
    if not math.isfinite(bound):
        raise InvalidGraspError(
            f"the torques of this grasp overflow a float (contacts up to {reach:g} from the "
            f"centre, mu up to {float(np.max(mu)):g}, lam = {lam:g}); express it in a unit of "
            "length nearer its size"
        )


def generators_per_contact(contact: str, dim: int, edges: int) -> int:
    """Friction-cone generators of one contact (1 frictionless, 2 planar, m or 2m spatial)."""
    if contact == "frictionless":
        return 1
    if dim == 2:
        return 2
    return 2 * edges if contact == "soft" else edges


def _check_size(n: int, contact: str, dim: int, edges: int) -> None:
    total = n * generators_per_contact(contact, dim, edges)
    if total > MAX_GENERATORS:
        raise ProblemTooLargeError(
            f"{n:,} contacts with {generators_per_contact(contact, dim, edges):,} friction-cone "
            f"generators each make {total:,} generators, more than MAX_GENERATORS = "
            f"{MAX_GENERATORS:,}; use fewer contacts or fewer edges"
        )


@dataclass(frozen=True, eq=False, init=False)
class Grasp:
    r"""A set of contacts on an object.

    Parameters
    ----------
    points : array_like, shape (n, 2) or (n, 3)
        Contact points; 2 columns make a planar grasp (wrench space of dimension 3), 3 a spatial one
        (dimension 6).
    normals : array_like, same shape as ``points``
        Normals pointing **into** the object; normalised on input.
    mu : float or array_like, shape (n,)
        Coulomb friction coefficient(s), >= 0.
    contact : {"frictionless", "hard", "soft"}
        Contact model (see :mod:`graspopt.core`). ``"soft"`` is spatial only.
    cone : {"pyramid", "exact"}
        ``"pyramid"`` inscribes a pyramid with ``edges`` generators in each friction cone (a planar
        cone always uses its two exact edges); ``"exact"`` keeps the circular cone, for the conic
        programs.
    edges : int
        Number m of pyramid generators of a spatial cone, 3 to :data:`MAX_EDGES` (an integral
        float such as ``8.0`` is accepted). All contacts together may have at most
        :data:`MAX_GENERATORS` generators, checked before any array is allocated
        (:class:`~graspopt.ProblemTooLargeError`).
    lam : float or "auto", optional
        Torque weight :math:`\lambda` in :math:`\|w\|^2 = \|F\|^2 + \lambda\|\tau\|^2`, >= 0.
        ``"auto"`` takes :math:`1/\rho^2` with :math:`\rho` the largest contact distance from
        ``center`` (see :func:`torque_weight`): Q is then the same in any unit of length. The
        default is 1, with a :class:`~graspopt.UnitsWarning` when the contacts lie outside
        :data:`UNIT_SCALE_RANGE` from the centre (a grasp in metres a few centimetres across,
        say, where torques would count for little).
    center : array_like, optional
        Reference point of torques (the paper: the centre of mass). Default the origin.
    torsion : float or array_like, optional
        Torsional friction coefficient :math:`\gamma` of soft contacts (a length):
        :math:`|\tau_n| \le \gamma f_n`. Required for ``contact="soft"``.
    tangent : array_like, shape (n, 3), optional
        The first tangent :math:`t_1` of each spatial contact (projected onto the tangent plane
        and normalised), which fixes how the pyramid sits around the normal. Default: the
        convention of :func:`graspopt.core.tangent_basis`. :meth:`transformed` rotates it with the
        grasp, so that a pyramid grasp's quality is invariant under rigid motion.

    Examples
    --------
    >>> g = Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    >>> g.dim, g.wrench_dim, g.n_contacts, g.n_generators
    (2, 3, 2, 2)
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    contact: str
    cone: str
    edges: int
    lam: float
    center: FloatArray
    torsion: FloatArray | None
    tangent: FloatArray | None

    def __init__(
        self,
        points: ArrayLike,
        normals: ArrayLike,
        mu: ArrayLike = 0.5,
        *,
        contact: str = "hard",
        cone: str = "pyramid",
        edges: int = 8,
        lam: float | str = DEFAULT_LAM,
        center: ArrayLike | None = None,
        torsion: ArrayLike | None = None,
        tangent: ArrayLike | None = None,
    ) -> None:
        pts = _point_rows(points, "points")
        nrm = _point_rows(normals, "normals")
        if nrm.shape != pts.shape:
            raise InvalidGraspError(
                f"normals have shape {nrm.shape} but points have shape {pts.shape}: one normal per point"
            )
        n, dim = pts.shape
        nrm, lengths = unit_rows(nrm)
        zero = np.flatnonzero(lengths == 0)
        if zero.size:
            raise InvalidGraspError(f"normal of contact {zero[0]} has zero length")
        check_option("contact", contact, CONTACT_MODELS)
        check_option("cone", cone, CONE_MODELS)
        if contact == "soft" and dim == 2:
            raise InvalidGraspError(
                "contact='soft' needs a spatial grasp: torsion about the normal of a planar contact "
                "would leave the plane"
            )
        edges = whole_number(edges, "edges", minimum=1, maximum=MAX_EDGES)
        if (
            dim == 3
            and contact != "frictionless"
            and cone == "pyramid"
            and edges < MIN_SPATIAL_EDGES
        ):
            raise InvalidGraspError(
                f"edges={edges}: a spatial friction pyramid needs at least {MIN_SPATIAL_EDGES} edges"
            )
        _check_size(n, contact, dim, edges)
        mu_arr = _per_contact(mu, n, "mu")
        if center is None:
            c = np.zeros(dim)
        else:
            c = numeric_array(center, "center", max_size=3).reshape(-1)
            if c.shape != (dim,) or not np.all(np.isfinite(c)):
                raise InvalidGraspError(
                    f"center must be a finite {dim}-vector for a {dim}-D grasp, got {c.tolist()}"
                )
        if lam is DEFAULT_LAM:
            _warn_if_unit_dependent(pts, c)
        if isinstance(lam, str):
            if lam != "auto":
                raise InvalidGraspError(f"lam={lam!r}: give a number >= 0 or 'auto'")
            lam_value = torque_weight(characteristic_length(pts, c))
        else:
            try:
                lam_value = real_number(lam, "lam", minimum=0.0)
            except InvalidGraspError as exc:
                raise InvalidGraspError(f"{exc} (give a number >= 0 or 'auto')") from None
        if contact == "soft":
            if torsion is None:
                raise InvalidGraspError(
                    "contact='soft' needs torsion=, the torsional friction coefficient"
                )
            tors = _per_contact(torsion, n, "torsion")
        else:
            if torsion is not None:
                raise InvalidGraspError(
                    f"torsion= is only used with contact='soft', not {contact!r}"
                )
            tors = None
        _check_torques(pts, c, lam_value, mu_arr, tors)
        t1 = None if tangent is None else _tangent_array(tangent, nrm)
        object.__setattr__(self, "tangent", t1)
        for name, value in (("points", pts), ("normals", nrm), ("mu", mu_arr), ("center", c)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if tors is not None:
            tors.setflags(write=False)
        object.__setattr__(self, "torsion", tors)
        object.__setattr__(self, "contact", contact)
        object.__setattr__(self, "cone", cone)
        object.__setattr__(self, "edges", edges)
        object.__setattr__(self, "lam", lam_value)

    # -- construction helpers -------------------------------------------------------------------

    @classmethod
    def from_contacts(cls, contacts: Iterable[Contact], mu: float = 0.5, **options: Any) -> Grasp:
        """Build a grasp from :class:`~graspopt.Contact` objects (e.g. from :func:`edge_contact`).

        A contact whose ``mu`` (or ``torsion``) is ``None`` takes the grasp-wide ``mu``
        (or ``torsion=``).

        Examples
        --------
        >>> from graspopt import edge_contact, Contact
        >>> g = Grasp.from_contacts([*edge_contact([-1, 1], [1, 1], [0, -1]), Contact((0, -1), (0, 1))])
        >>> g.n_contacts
        3
        """
        bad = f"contacts must be an iterable of graspopt.Contact, got {type(contacts).__name__}"
        if isinstance(contacts, (str, bytes, Contact)) or not isinstance(contacts, Iterable):
            raise InvalidGraspError(bad)
        try:
            items = list(contacts)
        except TypeError:  # (a 0-d array is Iterable but cannot be iterated)
            raise InvalidGraspError(bad) from None
        if not items:
            raise InvalidGraspError("a grasp needs at least one contact")
        for k, item in enumerate(items):
            if not isinstance(item, Contact):
                raise InvalidGraspError(
                    f"contacts[{k}] is a {type(item).__name__}, not a graspopt.Contact"
                )
        default_torsion = options.pop("torsion", None)
        mus = [mu if c.mu is None else c.mu for c in items]
        if any(c.torsion is not None for c in items) or default_torsion is not None:
            options["torsion"] = [
                (default_torsion if c.torsion is None else c.torsion) for c in items
            ]
            if any(t is None for t in options["torsion"]):
                raise InvalidGraspError("torsion is missing for some contacts: give torsion=")
        return cls([c.point for c in items], [c.normal for c in items], mus, **options)

    def arguments(self) -> dict[str, Any]:
        """The constructor arguments that rebuild this grasp (arrays as they are stored)."""
        return {field: getattr(self, field) for field in GRASP_FIELDS}

    def sandwich_pyramids(self, edges: int, mu: float | None = None) -> tuple[Grasp, Grasp]:
        r"""The regular ``edges``-edge pyramid grasps inside and around this grasp's exact cones.

        The inner one has friction :math:`\mu`, so its cones lie inside the exact ones; the outer
        one :math:`\mu / \cos(\pi/E)`, so its polygon of friction forces circumscribes the
        circle of radius :math:`\mu` (soft fingers keep their torsion: both sets are products).
        Force closure of the inner grasp proves it for this one; its failure on the outer grasp
        disproves it. ``mu`` replaces the grasp's friction first.
        """
        friction = self.mu if mu is None else mu
        inner = self.replace(mu=friction, cone="pyramid", edges=edges)
        outer = self.replace(
            mu=np.asarray(friction) / math.cos(math.pi / edges), cone="pyramid", edges=edges
        )
        return inner, outer

    def replace(self, **changes: Any) -> Grasp:
        """A copy with some arguments changed, validated anew (e.g. ``g.replace(mu=0.2)``)."""
        unknown = sorted(set(changes) - set(GRASP_FIELDS))
        if unknown:
            raise InvalidGraspError(
                f"unknown grasp field(s) {', '.join(map(repr, unknown))}; "
                f"a grasp has {', '.join(GRASP_FIELDS)}"
            )
        args = self.arguments()
        args.update(changes)
        if args["contact"] != "soft" and "contact" in changes:
            args["torsion"] = None
        points, normals = args.pop("points"), args.pop("normals")
        mu = args.pop("mu")
        return Grasp(points, normals, mu, **args)

    def to_dict(self) -> dict[str, Any]:
        """The grasp as plain JSON-ready data: lists and numbers, ``None`` for unset fields.

        :meth:`from_dict` is its inverse (``Grasp.from_dict(g.to_dict())`` equals ``g`` field by
        field); :mod:`graspopt.io` writes these fields to JSON, CSV and Parquet.

        Examples
        --------
        >>> Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5).to_dict()["mu"]
        [0.5, 0.5]
        """
        out: dict[str, Any] = {}
        for field, value in self.arguments().items():
            out[field] = value.tolist() if isinstance(value, np.ndarray) else value
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Grasp:
        """A grasp from the fields of :meth:`to_dict`.

        ``points`` and ``normals`` are required; the rest default as in the constructor. An
        unknown field is an error that lists the known ones.
        """
        if not isinstance(data, Mapping):
            raise InvalidGraspError(
                f"a grasp record must be a mapping of fields, got {type(data).__name__}"
            )
        unknown = sorted(map(str, set(data) - set(GRASP_FIELDS)))
        if unknown:
            raise InvalidGraspError(
                f"unknown grasp field(s) {', '.join(map(repr, unknown))}; "
                f"a grasp has {', '.join(GRASP_FIELDS)}"
            )
        missing = [k for k in ("points", "normals") if data.get(k) is None]
        if missing:
            raise InvalidGraspError(f"a grasp needs {' and '.join(missing)}")
        options = {k: v for k, v in data.items() if v is not None}
        return cls(options.pop("points"), options.pop("normals"), **options)

    def transformed(self, rotation: ArrayLike, translation: ArrayLike | None = None) -> Grasp:
        """The same grasp after a rigid motion x -> R x + t of the object (centre included)."""
        rot = numeric_array(rotation, "rotation", max_size=9)
        if rot.shape != (self.dim, self.dim) or not np.all(np.isfinite(rot)):
            raise InvalidGraspError(
                f"rotation must be a finite {self.dim}x{self.dim} matrix, got shape {rot.shape}"
            )
        if not np.allclose(rot.T @ rot, np.eye(self.dim), rtol=0.0, atol=ROTATION_ATOL):
            raise InvalidGraspError("rotation must be orthogonal (R^T R = I): a rigid motion")
        if translation is None:
            t = np.zeros(self.dim)
        else:
            t = numeric_array(translation, "translation", max_size=3).reshape(-1)
            if t.shape != (self.dim,) or not np.all(np.isfinite(t)):
                raise InvalidGraspError(
                    f"translation must be a finite {self.dim}-vector, got {t.tolist()}"
                )
        tangent = self.tangents[:, 0, :] @ rot.T if self.dim == 3 else None
        return self.replace(
            points=self.points @ rot.T + t,
            normals=self.normals @ rot.T,
            center=rot @ self.center + t,
            tangent=tangent,
        )

    # -- derived quantities ---------------------------------------------------------------------

    @property
    def n_contacts(self) -> int:
        """Number n of contacts."""
        return int(self.points.shape[0])

    @property
    def dim(self) -> int:
        """Dimension of the object's space: 2 (planar) or 3 (spatial)."""
        return int(self.points.shape[1])

    @property
    def wrench_dim(self) -> int:
        """Dimension p of wrench space: 3 (planar) or 6 (spatial)."""
        return 3 if self.dim == 2 else 6

    @property
    def local_dim(self) -> int:
        """Number k of local force coordinates per contact (1 frictionless, 2/3 hard, 4 soft)."""
        return local_dimension(self.contact, self.dim)

    @property
    def n_generators(self) -> int:
        """Number m of pyramid generators per contact.

        It is 1 (frictionless), 2 (planar), ``edges`` (hard) or ``2 * edges`` (soft).
        """
        return generator_count(self.contact, self.dim, self.edges)

    @cached_property
    def wrench_shape(self) -> tuple[int, int, str, int]:
        """What must agree for grasps to be stacked into one array computation.

        That is: contacts, dimension, contact model, generators per contact.
        """
        n, dim = self.points.shape
        return n, dim, self.contact, generator_count(self.contact, dim, self.edges)

    @property
    def is_polyhedral(self) -> bool:
        """True when the friction cones are polyhedral (a pyramid, a planar or a frictionless cone)."""
        return self.cone == "pyramid" or self.contact == "frictionless" or self.dim == 2

    @cached_property
    def tangents(self) -> FloatArray:
        """Tangent basis, shape (n, d - 1, d) (see :func:`graspopt.core.tangent_basis`)."""
        if self.tangent is None:
            return tangent_basis(self.normals)
        t2 = np.cross(self.normals, self.tangent)
        return np.stack([self.tangent, t2], axis=1)

    @cached_property
    def local_generators(self) -> FloatArray:
        """Pyramid generators in local force coordinates, shape (n, k, m)."""
        zeros = np.zeros(self.n_contacts)
        return local_generators(
            self.contact,
            self.mu,
            self.edges,
            self.dim,
            self.torsion if self.torsion is not None else zeros,
        )

    def __repr__(self) -> str:
        kind = "planar" if self.dim == 2 else "spatial"
        mu = f"{self.mu[0]:g}" if np.all(self.mu == self.mu[0]) else "per-contact"
        cone = self.cone if not (self.dim == 2 or self.contact == "frictionless") else "exact"
        edges = f", edges={self.edges}" if cone == "pyramid" else ""
        return (
            f"Grasp({kind}, {self.n_contacts} contacts, contact={self.contact!r}, mu={mu}, "
            f"cone={cone!r}{edges}, lam={self.lam:g})"
        )


def as_grasp(value: Grasp | Sequence[Any]) -> Grasp:
    """Accept a :class:`Grasp` as it is; anything else is an error naming the type."""
    if isinstance(value, Grasp):
        return value
    raise InvalidGraspError(f"expected a graspopt.Grasp, got {type(value).__name__}")


__all__ = [
    "GRASP_FIELDS",
    "MAX_EDGES",
    "MAX_FRICTION",
    "MAX_GENERATORS",
    "Grasp",
    "as_grasp",
    "characteristic_length",
    "torque_weight",
]
