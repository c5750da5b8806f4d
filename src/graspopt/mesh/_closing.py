r"""Closing the jaws: the contacts of a parallel-jaw grasp on a mesh, for many grasps at once.

Jaw 1 starts at :math:`c - \tfrac{W}{2} a` and moves along :math:`+a`, jaw 2 starts at
:math:`c + \tfrac{W}{2} a` and moves along :math:`-a` (:math:`W` the maximum opening). Each stops at
the first triangle its ray meets (Dex-Net's line of action); all :math:`2n` rays of a batch are one
query. A contact's inward normal is minus the outward normal of the triangle hit. A ray that
meets the back of a triangle (the mesh's inside: it went through a hole in an open scan, or the
jaw started inside the object) is reported, never used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._objects import MeshObject
from ._raycast import RayCaster

OK = "ok"
NO_CONTACT = "no_contact"
BACK_FACE = "back_face"
TOO_NARROW = "too_narrow"
REASONS = {
    OK: "both jaws found a contact",
    NO_CONTACT: "the closing line misses the object between the jaws",
    BACK_FACE: "a jaw meets the inside of the surface: it starts inside the object, or its ray went through a hole",
    TOO_NARROW: "the contacts are closer than the gripper's minimum opening",
}


@dataclass(frozen=True)
class JawContacts:
    """The contacts found by closing the jaws of ``n`` grasps (arrays over grasps).

    Attributes
    ----------
    points : ndarray, shape (n, 2, 3)
        The contact of jaw 1 and of jaw 2 of each grasp, in metres; NaN where the jaw's ray met
        no triangle.
    normals : ndarray, shape (n, 2, 3)
        The inward unit normals at the contacts (minus the outward normal of the triangle hit);
        NaN where there is no contact.
    faces : ndarray, shape (n, 2)
        The index of the triangle each jaw hit, -1 where none.
    width : ndarray, shape (n,)
        The distance between the two contacts, in metres; NaN unless both jaws hit a triangle.
    reason : ndarray, shape (n,)
        How each grasp closed, a key of :data:`REASONS`: ``"ok"``, ``"no_contact"``,
        ``"back_face"`` or ``"too_narrow"``.
    ok : ndarray, shape (n,)
        ``reason == "ok"``: both jaws found a usable contact.
    """

    points: np.ndarray  # (n, 2, 3)
    normals: np.ndarray  # (n, 2, 3) inward
    faces: np.ndarray  # (n, 2) triangle index, -1 where none
    width: np.ndarray  # (n,) distance between the contacts
    reason: np.ndarray  # (n,) one of REASONS

    @property
    def ok(self) -> np.ndarray:
        """Whether each grasp closed on the mesh (``reason == "ok"``)."""
        return self.reason == OK

    def __repr__(self) -> str:
        return f"JawContacts({len(self.width)} grasps, {int(self.ok.sum())} closed on the mesh)"


def close_jaws(
    obj: MeshObject,
    caster: RayCaster,
    centers: np.ndarray,
    axes: np.ndarray,
    max_opening: float,
    min_opening: float = 0.0,
) -> JawContacts:
    """Close the jaws of grasps ``(centers[i], axes[i])`` opened to ``max_opening``.

    Jaw 1 starts at ``c - W/2 a`` and moves along ``+a``, jaw 2 starts at ``c + W/2 a`` and moves
    along ``-a``; each stops at the first triangle within ``W`` (one ray query for all ``2n``
    jaws). A grasp is ``"no_contact"`` when a jaw meets no triangle, else ``"back_face"`` when a
    jaw meets a triangle from behind, else ``"too_narrow"`` when its contacts are closer than
    ``min_opening``, else ``"ok"``.

    Parameters
    ----------
    obj : MeshObject
        The object; the normals of the triangles hit give the contact normals.
    caster : RayCaster
        A ray caster built on ``obj``'s vertices and faces (this is not checked).
    centers : array_like, shape (n, 3)
        The grasp centres ``c``, in metres.
    axes : array_like, shape (n, 3)
        The closing axes ``a``, from jaw 1 to jaw 2, of any nonzero length (they are normalised).
    max_opening : float
        The opening ``W`` the jaws start from, in metres.
    min_opening : float
        The smallest distance between the contacts of an ``"ok"`` grasp, in metres; default 0.

    Returns
    -------
    JawContacts
        The contacts, normals, triangles, widths and reasons of the ``n`` grasps.
    """
    c = np.asarray(centers, dtype=float).reshape(-1, 3)
    a = np.asarray(axes, dtype=float).reshape(-1, 3)
    a = a / np.linalg.norm(a, axis=1)[:, None]
    n = c.shape[0]
    half = 0.5 * max_opening
    origins = np.concatenate([c - half * a, c + half * a])
    directions = np.concatenate([a, -a])
    face, dist = caster.first_hits(origins, directions, max_opening)
    face = face.reshape(2, n).T
    dist = dist.reshape(2, n).T
    direction = directions.reshape(2, n, 3).transpose(1, 0, 2)
    origin = origins.reshape(2, n, 3).transpose(1, 0, 2)
    points = np.full((n, 2, 3), np.nan)
    normals = np.full((n, 2, 3), np.nan)
    hit = face >= 0
    points[hit] = origin[hit] + dist[hit][:, None] * direction[hit]
    normals[hit] = -obj.face_normals[face[hit]]
    reason = np.full(n, OK, dtype="<U16")
    both = hit.all(axis=1)
    reason[~both] = NO_CONTACT
    facing = np.einsum("nki,nki->nk", np.nan_to_num(normals), direction) > 0
    reason[both & ~facing.all(axis=1)] = BACK_FACE
    width = np.full(n, np.nan)
    width[both] = np.linalg.norm(points[both, 1] - points[both, 0], axis=1)
    reason[(reason == OK) & (width < min_opening)] = TOO_NARROW
    return JawContacts(points, normals, np.where(hit, face, -1), width, reason)
