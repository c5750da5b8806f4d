r"""Closing the jaws: the contacts of a parallel-jaw grasp on a mesh, for many grasps at once.

Jaw 1 starts at :math:`c - \tfrac{W}{2} a` and moves along :math:`+a`, jaw 2 starts at
:math:`c + \tfrac{W}{2} a` and moves along :math:`-a` (:math:`W` the maximum opening). Each stops at
the first triangle its ray meets (Dex-Net's line of action); all :math:`2n` rays of a batch are one
query. A contact's inward normal is minus the outward normal of the triangle hit. A ray that
meets the back of a triangle (the mesh's inside: it went through a hole in an open scan, or the
jaw started inside the object) is reported, never used.

The rays are cast from the grasp centres taken relative to the object's centre of mass, and the
contacts are kept in that frame too (:attr:`JawContacts.offsets`): a grasp of an object far from
the origin closes exactly as the same grasp of the object near it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core._arrays import FloatArray
from ..errors import InvalidGraspError
from ._checks import (
    direction_rows,
    instance,
    opening_floor,
    same_mesh,
    vector_rows,
)
from ._gripper import gripper_length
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
    offsets : ndarray, shape (n, 2, 3)
        The contacts relative to the object's centre of mass, in metres, as they were found (the
        frame the grasps are evaluated in: exact however far the object is from the origin);
        default ``points`` (a centre at the origin).
    ok : ndarray, shape (n,)
        ``reason == "ok"``: both jaws found a usable contact.

    Raises
    ------
    InvalidGraspError
        If the arrays do not have those shapes for one ``n``, or a reason is not in
        :data:`REASONS`.
    """

    points: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    width: np.ndarray
    reason: np.ndarray
    offsets: Any = None

    def __post_init__(self) -> None:
        if self.offsets is None:
            object.__setattr__(self, "offsets", self.points)
        n = _shape(self.reason)[0] if len(_shape(self.reason)) == 1 else -1
        shapes = {
            "points": (n, 2, 3),
            "normals": (n, 2, 3),
            "faces": (n, 2),
            "width": (n,),
            "reason": (n,),
            "offsets": (n, 2, 3),
        }
        for name, shape in shapes.items():
            value = getattr(self, name)
            if not isinstance(value, np.ndarray) or value.shape != shape:
                raise InvalidGraspError(
                    f"JawContacts.{name} must be an array of shape {shape} (n = {n} grasps), "
                    f"got {type(value).__name__} of shape {_shape(value)}"
                )
        unknown = sorted(set(self.reason.tolist()) - set(REASONS), key=str)
        if unknown:
            raise InvalidGraspError(f"JawContacts.reason holds unknown reasons {unknown[:3]}")

    @property
    def ok(self) -> np.ndarray:
        """Whether each grasp closed on the mesh (``reason == "ok"``)."""
        return np.asarray(self.reason == OK)

    def __repr__(self) -> str:
        return f"JawContacts({len(self.width)} grasps, {int(self.ok.sum())} closed on the mesh)"


def _shape(value: Any) -> tuple[int, ...]:
    """The shape of ``value`` as an array (``()`` for what is none)."""
    try:
        return tuple(np.shape(value))
    except (ValueError, TypeError, RecursionError):
        return ()


def close_jaws(
    obj: MeshObject,
    caster: RayCaster,
    centers: Any,
    axes: Any,
    max_opening: float,
    min_opening: float = 0.0,
) -> JawContacts:
    """Close the jaws of grasps ``(centers[i], axes[i])`` opened to ``max_opening``.

    Jaw 1 starts at ``c - W/2 a`` and moves along ``+a``, jaw 2 starts at ``c + W/2 a`` and moves
    along ``-a``; each stops at the first triangle within ``W`` (one ray query for all ``2n``
    jaws, cast from the centres taken relative to the object's centre of mass). A grasp is
    ``"no_contact"`` when a jaw meets no triangle, else ``"back_face"`` when a jaw meets a
    triangle from behind, else ``"too_narrow"`` when its contacts are closer than
    ``min_opening``, else ``"ok"``.

    Parameters
    ----------
    obj : MeshObject
        The object; the normals of the triangles hit give the contact normals.
    caster : RayCaster
        A ray caster built on ``obj``'s vertices and faces (checked: one of another mesh is
        refused).
    centers : array_like, shape (n, 3)
        The grasp centres ``c``, in metres.
    axes : array_like, shape (n, 3)
        The closing axes ``a``, from jaw 1 to jaw 2, of any nonzero length (they are normalised).
    max_opening : float
        The opening ``W`` the jaws start from, in metres (positive).
    min_opening : float
        The smallest distance between the contacts of an ``"ok"`` grasp, in metres; default 0
        (it must be below ``max_opening``).

    Returns
    -------
    JawContacts
        The contacts, normals, triangles, widths and reasons of the ``n`` grasps.

    Raises
    ------
    InvalidGraspError
        If an argument has the wrong type, shape or value, or the caster is of another mesh
        (all checked before any ray is cast).

    Examples
    --------
    >>> import trimesh
    >>> from graspopt.mesh import load_object, RayCaster
    >>> box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]))
    >>> jaws = close_jaws(box, RayCaster(box.vertices, box.faces), [[0, 0, 0]], [[1, 0, 0]], 0.085)
    >>> jaws.reason.tolist(), round(float(jaws.width[0]), 12)
    (['ok'], 0.04)
    """
    instance(obj, MeshObject, "obj")
    same_mesh(instance(caster, RayCaster, "caster"), obj, "caster")
    c = vector_rows(centers, "centers")
    a = direction_rows(axes, "axes", n=len(c))
    wide = gripper_length(max_opening, "max_opening")
    narrow = opening_floor(min_opening, wide)
    return contacts_in_object_frame(obj, caster, c - obj.center, a, wide, narrow)


def contacts_in_object_frame(
    obj: MeshObject,
    caster: RayCaster,
    offsets: FloatArray,
    axes: FloatArray,
    max_opening: float,
    min_opening: float,
) -> JawContacts:
    """:func:`close_jaws` for checked grasp centres given relative to ``obj.center``, unit axes."""
    n = offsets.shape[0]
    half = 0.5 * max_opening
    origins = np.concatenate([offsets - half * axes, offsets + half * axes])
    directions = np.concatenate([axes, -axes])
    face, dist = caster.first_hits(origins, directions, max_opening, relative_to=obj.center)
    face = face.reshape(2, n).T
    dist = dist.reshape(2, n).T
    direction = directions.reshape(2, n, 3).transpose(1, 0, 2)
    origin = origins.reshape(2, n, 3).transpose(1, 0, 2)
    local = np.full((n, 2, 3), np.nan)
    normals = np.full((n, 2, 3), np.nan)
    hit = face >= 0
    local[hit] = origin[hit] + dist[hit][:, None] * direction[hit]
    normals[hit] = -obj.face_normals[face[hit]]
    reason = np.full(n, OK, dtype="<U16")
    both = hit.all(axis=1)
    reason[~both] = NO_CONTACT
    facing = np.einsum("nki,nki->nk", np.nan_to_num(normals), direction) > 0
    reason[both & ~facing.all(axis=1)] = BACK_FACE
    width = np.full(n, np.nan)
    width[both] = np.linalg.norm(local[both, 1] - local[both, 0], axis=1)
    reason[(reason == OK) & (width < min_opening)] = TOO_NARROW
    return JawContacts(local + obj.center, normals, np.where(hit, face, -1), width, reason, local)
