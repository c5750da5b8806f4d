r"""GraspNet-1Billion's grasp score: graspnetAPI's ``get_grasp_score``, reproduced and vectorised.

Modelled from graspnet/graspnetAPI ``bd6783c`` (``graspnetAPI/utils/eval_utils.py``:
``get_grasp_score``, ``collision_detection``'s conversion to Dex-Net; ``utils/rotation.py``:
``matrix_to_dexnet_params``; ``utils/config.py``: ``get_config``) and its copy of Dex-Net
(``PointGraspMetrics3D.grasp_quality`` and ``force_closure``). What GraspNet's score is:

**the smallest friction coefficient of the grid** :math:`\{1.2, 1.0, 0.8, 0.6, 0.4, 0.2\}`
**at which the grasp passes the antipodal test — lower is better — or −1 when it fails at 1.2
or a finger finds no contact.** It is not a Ferrari–Canny Q, not :math:`1 - \mu` and not
:math:`1.1 - \mu`. GraspNet's AP counts a grasp as a success at a friction :math:`\mu` when its
score is positive and at most :math:`\mu`.

grasp
    the 17 floats ``score, width, height, depth, R (3×3 row-major), t, object id`` in the
    gripper frame x = approach, y = closing, z = height; Dex-Net's grasp has centre
    :math:`c = R\,(d, 0, 0) + t`, axis :math:`R_{:,1}/\|R_{:,1}\|` (GraspNet refuses one
    whose length is off 1 by more than 1e-5) and opening ``width`` (height and depth play no
    part in the score).
contacts
    :func:`~._graspnet_fingers.close_fingers` on the object's SDF (:mod:`._dexnet_sdf`):
    zero crossings, not the mesh.
test
    for each contact, the angle :math:`\alpha` between its normal line and the line to the other
    contact, :math:`\arccos(|n \cdot d| / (\|n\|\,\|d\|))` (the absolute value: a normal's sign
    does not matter); the grasp passes at :math:`\mu` when both :math:`\alpha \le \arctan\mu`
    (a coincident pair fails). For two contacts Dex-Net's force-closure metric is this test
    only: ``num_cone_faces``, ``soft_fingers`` and ``torque_scaling`` play no part.
scan
    ``get_grasp_score`` runs the test from 1.2 down and returns the last :math:`\mu` that
    passed before the first that fails (each run repeats the contact search in GraspNet; the
    contacts do not depend on :math:`\mu`, so here they are found once per grasp).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core._arrays import FloatArray, bounded_repr, numeric_array
from ...errors import InvalidGraspError
from ...io._sdf_files import SdfGrid, read_sdf
from ._dexnet_sdf import DexNetSdf
from ._graspnet_fingers import FingerContacts, close_fingers
from ._preset import Cause

GRASPNET_MUS = (1.2, 1.0, 0.8, 0.6, 0.4, 0.2)
"""GraspNet's friction grid ``fc_list``, in the order ``get_grasp_score`` scans it."""

NO_SCORE = -1.0
"""The score of a grasp that fails at the largest μ or finds no contact."""

GRASP_FIELDS = 17
"""Floats per GraspNet grasp (a row of a ``GraspGroup`` array)."""

AXIS_NORM_TOL = 1e-5
"""``configuration_from_params`` refuses a grasp axis whose length is off 1 by more than this."""

CAUSES = (
    Cause(
        "graspnet_passed_through",
        "bug",
        "a jaw's ray meets the mesh but GraspNet's zero-crossing search finds no contact on its "
        "SDF (its quadratic fit returns no crossing below 1e-10 curvature: the finger passes "
        "through a flat face)",
    ),
    Cause(
        "graspnet_off_surface",
        "tool",
        "GraspNet's zero crossing is off its surface threshold when the normal is looked up: "
        "Contact3D has no normal and the jaw no contact",
    ),
    Cause(
        "graspnet_near_miss",
        "tool",
        "a jaw's ray misses the mesh, but its line passes within 0.707 dx of GraspNet's SDF "
        "surface, which counts as a contact",
    ),
    Cause(
        "graspnet_behind_surface",
        "bug",
        "GraspNet's contact is more than one SDF cell behind the first surface the jaw meets",
    ),
    Cause(
        "graspnet_unsigned_normal",
        "tool",
        "a mesh normal faces away from its jaw (the jaw starts inside the object): GraspNet's "
        "antipodal test takes |n.d| and passes it",
    ),
    Cause(
        "graspnet_normal_estimate",
        "tool",
        "the contacts agree; GraspNet's plane-fit SDF normals (few distinct values) give another "
        "score than the faces' normals",
    ),
    Cause(
        "graspnet_contact_offset",
        "tool",
        "the contacts agree to a cell, but the offset of the SDF's zero crossings from the mesh "
        "changes the antipodal angles",
    ),
    Cause(
        "graspnet_mu_threshold",
        "tool",
        "the friction the two contact models need lies within 0.05 of a grid value between "
        "them: a small difference of angle crosses GraspNet's grid",
    ),
)
"""The causes of a difference between GraspNet's score and graspopt's exact-mesh score."""


@dataclass(frozen=True, eq=False)
class DexNetGrasps:
    """GraspNet grasps converted to Dex-Net's ``ParallelJawPtGrasp3D`` (arrays over grasps).

    ``centers`` (n, 3), unit ``axes`` (n, 3), ``widths`` (n,) (the open width), ``depths`` (n,)
    (``max_grasp_depth``) and ``approach_angles`` (n,), in radians, as ``collision_detection``
    computes them for an object at the identity pose.
    """

    centers: FloatArray
    axes: FloatArray
    widths: FloatArray
    depths: FloatArray
    approach_angles: FloatArray


def friction_grid(mus: Any) -> tuple[float, ...]:
    """``mus`` as GraspNet's scan needs it: positive finite numbers, largest first, distinct."""
    bad = f"mus must be positive numbers, largest first, got {bounded_repr(mus)}"
    values = numeric_array(mus, "mus")
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise InvalidGraspError(bad)
    if np.any(values <= 0) or np.any(np.diff(values) >= 0):
        raise InvalidGraspError(bad)
    return tuple(float(v) for v in values)


def graspnet_grasp_array(grasps: Any, name: str = "grasps") -> FloatArray:
    """GraspNet grasps as an (n, 17) array, checked: finite, positive widths, a usable axis."""
    array = numeric_array(grasps, name)
    if array.ndim == 1 and array.size == GRASP_FIELDS:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != GRASP_FIELDS:
        raise InvalidGraspError(
            f"{name} must have shape (n, {GRASP_FIELDS}) (GraspNet's score, width, height, depth, "
            f"rotation, translation, object id), got shape {array.shape}"
        )
    bad = ~np.all(np.isfinite(array), axis=1)
    if bad.any():
        raise InvalidGraspError(f"{name} row {int(np.argmax(bad))} is not finite")
    widths = array[:, 1]
    if np.any(widths <= 0):
        k = int(np.argmax(widths <= 0))
        raise InvalidGraspError(f"{name} row {k}: width must be positive, got {widths[k]!r}")
    binormals = array[:, 4:13].reshape(-1, 3, 3)[:, :, 1]
    off = np.abs(np.linalg.norm(binormals, axis=1) - 1.0) > AXIS_NORM_TOL
    if off.any():
        k = int(np.argmax(off))
        raise InvalidGraspError(
            f"{name} row {k}: the rotation's second column (the closing axis) must have length 1 "
            f"within {AXIS_NORM_TOL:g}, got {np.linalg.norm(binormals[k]):.9g}"
        )
    return array


def dexnet_grasps(grasps: Any) -> DexNetGrasps:
    """``collision_detection(..., return_dexgrasps=True)``'s conversion (identity object pose)."""
    array = graspnet_grasp_array(grasps)
    rotations = array[:, 4:13].reshape(-1, 3, 3)
    depths = array[:, 3]
    centers = rotations[:, :, 0] * depths[:, None] + array[:, 13:16]
    binormals = rotations[:, :, 1]
    axes = binormals / np.linalg.norm(binormals, axis=1)[:, None]
    return DexNetGrasps(
        centers=centers,
        axes=axes,
        widths=array[:, 1].copy(),
        depths=depths.copy(),
        approach_angles=_approach_angles(rotations),
    )


def _approach_angles(rotations: FloatArray) -> FloatArray:
    """``matrix_to_dexnet_params``' angle of the approach about the grasp axis."""
    y = rotations[:, :, 1]
    x = np.stack([y[:, 1], -y[:, 0], np.zeros(len(y))], axis=1)
    flat = np.linalg.norm(x, axis=1) == 0
    x[flat] = [1.0, 0.0, 0.0]
    x = x / np.linalg.norm(x, axis=1)[:, None]
    y = y / np.linalg.norm(y, axis=1)[:, None]
    z = np.cross(x, y)
    approach = rotations[:, :, 0]
    cos_t = np.einsum("ij,ij->i", x, approach)
    sin_t = -np.einsum("ij,ij->i", z, approach)
    angle = np.arccos(np.clip(cos_t, -1, 1))
    return np.asarray(np.where(sin_t < 0, 2 * np.pi - angle, angle))


def antipodal_angles(points: FloatArray, normals: FloatArray) -> FloatArray:
    r"""Dex-Net's ``force_closure`` angles :math:`\alpha_1, \alpha_2` of contact pairs (n, 2).

    NaN where an angle is not a number in Dex-Net either (the cosine rounded above 1: the test
    then passes) or a contact is missing.
    """
    inward = -normals
    out = np.full(points.shape[:2], np.nan)
    for k, (i, j) in enumerate(((0, 1), (1, 0))):
        diff = points[:, j] - points[:, i]
        n = inward[:, i]
        projection = np.abs(np.einsum("ij,ij->i", n, diff)) / np.linalg.norm(n, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, k] = np.arccos(projection / np.linalg.norm(diff, axis=1))
    return out


def passes(angles: FloatArray, coincident: np.ndarray, mus: tuple[float, ...]) -> np.ndarray:
    """The antipodal test at each μ (n, len(mus)): no angle above arctan μ, distinct contacts."""
    limits = np.arctan(np.array([round(m, 2) for m in mus]))
    above = np.zeros((len(angles), len(mus)), dtype=bool)
    for k in range(2):
        column = angles[:, k][:, None]
        with np.errstate(invalid="ignore"):
            above |= column > limits[None, :]  # (NaN > x is False: Dex-Net's test passes)
    return np.asarray(~above & ~coincident[:, None])


def scan_scores(passed: np.ndarray, mus: tuple[float, ...]) -> FloatArray:
    """``get_grasp_score``'s scan over ``mus`` (largest first) of the test's verdicts."""
    scores = np.full(len(passed), NO_SCORE)
    for row, verdicts in enumerate(passed):
        previous = False
        for k, (mu, ok) in enumerate(zip(mus, verdicts, strict=True)):
            if previous and not ok:
                scores[row] = round(mus[k - 1], 2)
                break
            if ok and k == len(mus) - 1:
                scores[row] = round(mu, 2)
                break
            if k == 0 and not ok:
                break
            previous = bool(ok)
    return scores


@dataclass(frozen=True, eq=False)
class GraspNetScores:
    """GraspNet's scores of ``n`` grasps and what they came from.

    Attributes
    ----------
    scores : ndarray, shape (n,)
        ``get_grasp_score``: the smallest μ of the grid that passes, −1 for none or no contact.
    contacts : FingerContacts
        What ``close_fingers`` found on the SDF.
    angles : ndarray, shape (n, 2)
        The antipodal test's angles (radians), NaN where a contact is missing.
    grasps : DexNetGrasps
        The grasps in Dex-Net's terms.
    """

    scores: FloatArray
    contacts: FingerContacts
    angles: FloatArray
    grasps: DexNetGrasps

    @property
    def contacts_found(self) -> np.ndarray:
        return self.contacts.both

    @property
    def needed_mu(self) -> FloatArray:
        r""":math:`\tan\max(\alpha_1, \alpha_2)`: the friction the test needs (inf: no contact)."""
        worst = np.nanmax(np.where(np.isnan(self.angles), -np.inf, self.angles), axis=1)
        out = np.where(self.contacts_found, np.tan(np.maximum(worst, 0.0)), np.inf)
        return np.asarray(out)


def as_dexnet_sdf(sdf: Any, seed: int | None = None) -> DexNetSdf:
    """A :class:`DexNetSdf` from a path to an SDFGen file, an :class:`SdfGrid` or itself."""
    if isinstance(sdf, DexNetSdf):
        return sdf
    if isinstance(sdf, SdfGrid):
        return DexNetSdf(sdf, seed)
    if isinstance(sdf, (str, os.PathLike)):
        return DexNetSdf(read_sdf(sdf), seed)
    raise InvalidGraspError(
        f"sdf must be an SDFGen file path, an SdfGrid or a DexNetSdf, got {type(sdf).__name__}"
    )


def graspnet_scores(
    sdf: Any, grasps: Any, *, seed: int | None = None, mus: tuple[float, ...] = GRASPNET_MUS
) -> GraspNetScores:
    """GraspNet's ``get_grasp_score`` for many grasps on one object.

    Parameters
    ----------
    sdf : str, path-like, SdfGrid or DexNetSdf
        The object's SDF (SDFGen text, optionally gzip-compressed), in the object's frame.
    grasps : array_like, shape (n, 17) or (17,)
        GraspNet grasps in the object's frame.
    seed : int, optional
        ``np.random.seed`` before GraspNet loaded the SDF (only lookups past the grid use it).
    mus : tuple of float
        The friction grid, largest first (default GraspNet's).

    Raises
    ------
    InvalidGraspError
        If a grasp is not 17 finite numbers with a positive width and a unit closing axis, or the
        SDF cannot be read (checked before any contact is searched).
    """
    grid = friction_grid(mus)
    dex = dexnet_grasps(grasps)
    model = as_dexnet_sdf(sdf, seed)
    contacts = close_fingers(model, dex.centers, dex.axes, dex.widths)
    angles = antipodal_angles(contacts.points, contacts.normals)
    both = contacts.both
    angles[~both] = np.nan
    coincident = np.all(contacts.points[:, 0] == contacts.points[:, 1], axis=1)
    passed = passes(angles, coincident, grid) & both[:, None]
    return GraspNetScores(scan_scores(passed, grid), contacts, angles, dex)


__all__ = [
    "CAUSES",
    "GRASPNET_MUS",
    "GRASP_FIELDS",
    "NO_SCORE",
    "DexNetGrasps",
    "GraspNetScores",
    "antipodal_angles",
    "as_dexnet_sdf",
    "dexnet_grasps",
    "friction_grid",
    "graspnet_grasp_array",
    "graspnet_scores",
    "passes",
    "scan_scores",
]
