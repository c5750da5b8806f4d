r"""Contact models of a parallel-jaw grasp on a mesh: soft fingers, and pad face contacts.

Two hard point contacts cannot resist a torque about the line joining them, so a jaw's contact is

* a **soft finger** (default): the point the jaw's ray meets, with the triangle's inward normal,
  Coulomb friction :math:`\mu` and torsional friction :math:`|\tau_n| \le \gamma f_n`
  (graspopt's ``contact="soft"``, ``torsion=`` :math:`\gamma`);
* a **face contact** when the pad lies flush on a flat region (the triangle's normal within
  :data:`FLUSH_ANGLE` of the closing direction): the patch is the overlap of the pad rectangle with
  the coplanar triangles connected to the one hit, and the contact is one point contact at each
  vertex of the patch's convex hull, with the face's normal (paper §2; a force anywhere on the patch
  is a convex combination of forces at those vertices). A patch smaller than
  :data:`MIN_PATCH_FRACTION` of the pad (a single facet of a curved scan, say) stays a soft finger.
  The patch's friction over its area resists torsion itself, so a grasp with a face contact models
  every contact as hard (Coulomb friction only; the other jaw's point contact included).

:class:`PerFinger` bounds each finger's total normal force by 1, whatever its number of contact
points: it is :math:`Q_\infty` of a grasp with face contacts (with point contacts it is ``"linf"``).

The grasps are built in the object's frame centred on its centre of mass (contacts relative to
:math:`c`, centre 0): Q, force closure and μ* depend on the contacts relative to :math:`c` only,
and so do not change with the object's position (the table keeps the world contacts).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core._arrays import bounded_repr, check_option, numeric_array, whole_number
from ..core._forcesets import ForceSet
from ..core._grasp import MAX_EDGES, MIN_SPATIAL_EDGES, Grasp
from ..errors import InvalidGraspError
from ._checks import MAX_ROWS, flag, frame_stack, friction, instance
from ._closing import JawContacts
from ._gripper import ParallelJawGripper
from ._objects import MeshObject

FLUSH_ANGLE = 1e-3
"""A pad within this angle (radians) of a triangle's plane lies flush on it."""
COPLANAR_RTOL = 1e-9
"""Triangles whose vertices lie within this fraction of the object's size of the hit triangle's
plane (and whose normals are within :data:`FLUSH_ANGLE` of it) belong to the same flat region;
the tolerance is never below the rounding of the world coordinates (:attr:`MeshObject.rounding`)."""
MIN_PATCH_FRACTION = 0.05
"""A patch smaller than this fraction of the pad's area is a point contact."""
CONES = ("exact", "pyramid")
"""The friction-cone models of the mesh grasps (graspopt's ``cone=``)."""


@dataclass(frozen=True)
class PerFinger(ForceSet):
    r"""Each finger's total normal force at most 1: :math:`\sum_{i \in F_k} g_i \le 1`.

    Support: :math:`h(u) = \sum_k \max(0, \max_{i \in F_k} s_i(u))`.

    Attributes
    ----------
    fingers : tuple of int
        The finger :math:`k` (0, 1, ...) of each contact, in the order of the grasp's contacts
        (:attr:`MeshGrasp.fingers`).
    name : str
        ``"per-finger"`` (not an argument).

    Raises
    ------
    InvalidGraspError
        If ``fingers`` is not a non-empty sequence of whole numbers >= 0.

    Examples
    --------
    >>> PerFinger((0, 0, 1)).polyhedron(3)[0].tolist()
    [[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """

    fingers: tuple[int, ...]
    name: str = field(default="per-finger", init=False)

    def __post_init__(self) -> None:
        kinds = (list, tuple, np.ndarray)
        try:
            arr = np.asarray(self.fingers) if isinstance(self.fingers, kinds) else None
        except (ValueError, TypeError, RecursionError):
            arr = None
        if arr is None or arr.ndim != 1 or arr.size == 0 or arr.dtype.kind not in "iu":
            raise InvalidGraspError(
                f"fingers must be a sequence of finger numbers (int >= 0), one per contact, got "
                f"{bounded_repr(self.fingers)}"
            )
        if np.any(arr < 0) or arr.size > MAX_ROWS:
            raise InvalidGraspError("fingers must be whole numbers >= 0, one per contact")
        object.__setattr__(self, "fingers", tuple(int(f) for f in arr))

    def polyhedron(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        r"""``(A, b)`` with :math:`P = \{g \ge 0 : A g \le b\}`: one row per finger.

        Parameters
        ----------
        n : int
            The number of contacts; it must be ``len(fingers)``.

        Returns
        -------
        A : ndarray, shape (k, n)
            Row :math:`k` is 1 at the contacts of finger :math:`k`, 0 elsewhere (``k`` is the
            largest finger index plus one).
        b : ndarray, shape (k,)
            Ones.

        Raises
        ------
        InvalidGraspError
            If ``n`` is not the number of contacts in ``fingers``.
        """
        groups = np.asarray(self.fingers)
        if groups.size != n:
            raise InvalidGraspError(f"PerFinger has {groups.size} contacts but the grasp has {n}")
        k = int(groups.max()) + 1
        return (groups[None, :] == np.arange(k)[:, None]).astype(float), np.ones(k)

    def maximizer(self, scores: np.ndarray) -> np.ndarray:
        r"""A maximiser :math:`g^*` of :math:`s^\top g` over :math:`P`, for each row of ``scores``.

        Parameters
        ----------
        scores : ndarray, shape (..., n)
            The contact scores :math:`s_i(u)`.

        Returns
        -------
        ndarray, shape (..., n)
            For each finger, 1 at its contact of the highest score if that score is positive,
            and 0 at its other contacts.
        """
        flat = scores.reshape(-1, scores.shape[-1])
        groups = np.asarray(self.fingers)
        g = np.zeros_like(flat)
        rows = np.arange(flat.shape[0])
        for k in np.unique(groups):
            members = np.flatnonzero(groups == k)
            best = members[np.argmax(flat[:, members], axis=1)]
            g[rows, best] = flat[rows, best] > 0
        return g.reshape(scores.shape)

    def l1_multiple(self, n: int) -> float | None:
        r"""The number of fingers :math:`K`: :math:`W_{L_1} \subseteq W \subseteq K\,W_{L_1}`.

        Parameters
        ----------
        n : int
            The number of contacts (not used: the bound holds for any number).

        Returns
        -------
        float
            The number of distinct fingers in ``fingers``.
        """
        return float(len(set(self.fingers)))  # (each finger's total at most 1)


@dataclass(frozen=True, eq=False)
class MeshGrasp:
    r"""One closed grasp as graspopt sees it: the contacts and how they were modelled.

    Attributes
    ----------
    grasp : Grasp
        The contacts as a :class:`~graspopt.Grasp`, with the object's ``lam``, in the object's
        frame centred on its centre of mass (contacts relative to :attr:`MeshObject.center`,
        centre 0): two soft contacts with the gripper's torsion for two soft fingers, else hard
        contacts.
    kinds : tuple of str
        ``"point"`` (a soft finger) or ``"face"`` (a pad face contact) for jaw 1 and jaw 2.
    fingers : tuple of int
        The jaw (0 or 1) of each contact of ``grasp``.
    is_soft_pair : bool
        Whether both jaws are soft fingers (``kinds == ("point", "point")``).
    linf_set : str or PerFinger
        The force set of :math:`Q_\infty`: ``"linf"`` for two soft fingers, else
        ``PerFinger(fingers)``.

    Raises
    ------
    InvalidGraspError
        If ``grasp`` is not a :class:`~graspopt.Grasp`, ``kinds`` not two of ``"point"`` and
        ``"face"``, or ``fingers`` not the jaw (0 or 1) of each contact.
    """

    grasp: Grasp
    kinds: tuple[str, str]
    fingers: tuple[int, ...]

    def __post_init__(self) -> None:
        instance(self.grasp, Grasp, "grasp")
        if (
            not isinstance(self.kinds, tuple)
            or len(self.kinds) != 2
            or not all(k in ("point", "face") for k in self.kinds)
        ):
            raise InvalidGraspError(
                f"kinds must be two of 'point' and 'face', got {bounded_repr(self.kinds)}"
            )
        fingers = PerFinger(self.fingers).fingers
        if len(fingers) != self.grasp.n_contacts or not set(fingers) <= {0, 1}:
            raise InvalidGraspError(
                f"fingers must give the jaw (0 or 1) of each of the {self.grasp.n_contacts} contacts"
            )
        object.__setattr__(self, "fingers", fingers)

    @property
    def is_soft_pair(self) -> bool:
        """Whether both jaws are soft fingers (one point contact each)."""
        return self.kinds == ("point", "point")

    @property
    def linf_set(self) -> Any:
        """The force set of Q∞: ``"linf"`` for two soft fingers, else :class:`PerFinger`."""
        return "linf" if self.is_soft_pair else PerFinger(self.fingers)


def _face_graph(obj: MeshObject) -> tuple[np.ndarray, np.ndarray]:
    cache = obj.__dict__.setdefault("_mesh_cache", {})
    if "adjacency" not in cache:
        pairs = np.asarray(obj.mesh.face_adjacency, dtype=np.int64).reshape(-1, 2)
        both = np.concatenate([pairs, pairs[:, ::-1]])
        order = np.argsort(both[:, 0], kind="stable")
        both = both[order]
        starts = np.searchsorted(both[:, 0], np.arange(obj.n_faces + 1))
        cache["adjacency"] = (starts, both[:, 1])
    return cache["adjacency"]


def flat_region(obj: MeshObject, face: int, point: np.ndarray, radius: float) -> np.ndarray:
    """Triangles coplanar with ``face``, connected to it, within ``radius`` of ``point``.

    ``point`` is relative to the object's centre (:attr:`MeshObject.local_triangles`).
    """
    starts, neighbours = _face_graph(obj)
    triangles = obj.local_triangles
    normal = obj.face_normals[face]
    offset = float(normal @ triangles[face, 0])
    tol = max(COPLANAR_RTOL * obj.length_scale, obj.rounding)
    cos_tol = np.cos(FLUSH_ANGLE)
    seen = {face}
    stack = [face]
    while stack:
        f = stack.pop()
        for g in neighbours[starts[f] : starts[f + 1]]:
            g = int(g)
            if g in seen:
                continue
            tri = triangles[g]
            if (
                obj.face_normals[g] @ normal >= cos_tol
                and np.all(np.abs(tri @ normal - offset) <= tol)
                and np.min(np.linalg.norm(tri - point, axis=1))
                <= radius + np.max(np.linalg.norm(tri - tri.mean(axis=0), axis=1))
            ):
                seen.add(g)
                stack.append(g)
    return np.fromiter(seen, dtype=np.int64)


def pad_patch(
    obj: MeshObject,
    face: int,
    point: np.ndarray,
    frame: np.ndarray,
    gripper: ParallelJawGripper,
) -> np.ndarray | None:
    """The vertices ``(k, 3)`` of the pad–face overlap's convex hull, or ``None`` for a point contact.

    ``point`` and the result are relative to the object's centre. The overlap is computed in
    units of the pad (shapely), so its size does not matter.
    """
    from shapely.geometry import Polygon, box
    from shapely.ops import unary_union

    normal = obj.face_normals[face]
    e1 = frame[:, 0] - (frame[:, 0] @ normal) * normal
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    half_l, half_w = gripper.finger_length / 2, gripper.finger_width / 2
    radius = float(np.hypot(half_l, half_w))
    region = flat_region(obj, face, point, radius)
    tris = (obj.local_triangles[region] - point) / radius
    uv = np.stack([tris @ e1, tris @ e2], axis=2)
    flat = unary_union([Polygon(t) for t in uv])
    hl, hw = half_l / radius, half_w / radius
    patch = flat.intersection(box(-hl, -hw, hl, hw))
    if patch.is_empty or patch.area < MIN_PATCH_FRACTION * 4 * hl * hw:
        return None
    hull = np.asarray(patch.convex_hull.exterior.coords)[:-1] * radius
    if len(hull) < 3:
        return None
    plane_point = point - ((point - obj.local_triangles[face, 0]) @ normal) * normal
    return plane_point + hull[:, :1] * e1 + hull[:, 1:] * e2


def _frictions(mu: Any, gripper: ParallelJawGripper, n: int) -> np.ndarray:
    """``mu`` as one friction coefficient per grasp (default the gripper's)."""
    if mu is None:
        return np.full(n, gripper.mu)
    if not isinstance(mu, (list, tuple, np.ndarray)):
        return np.full(n, friction(mu))
    arr = numeric_array(mu, "mu", max_size=MAX_ROWS).reshape(-1)
    if arr.shape == (1,):
        arr = np.full(n, arr[0])
    if arr.shape != (n,):
        raise InvalidGraspError(
            f"mu must be a number or one per grasp ({n}), got shape {arr.shape}"
        )
    for k in np.flatnonzero(~np.isfinite(arr) | (arr < 0))[:1]:
        friction(float(arr[k]), f"mu[{k}]")
    return arr


def mesh_grasps(
    obj: MeshObject,
    jaws: JawContacts,
    frames: Any,
    gripper: ParallelJawGripper,
    *,
    mu: float | np.ndarray | None = None,
    cone: str = "exact",
    edges: int = 8,
    faces: bool = True,
) -> list[MeshGrasp | None]:
    """The graspopt grasps for closed jaws (``None`` where the jaws found no contact pair).

    A jaw whose inward normal lies within :data:`FLUSH_ANGLE` of its closing direction gets a
    face contact when its pad patch (:func:`pad_patch`) is large enough; every other jaw is a
    soft finger (see :mod:`._contact_models`). The grasps are in the object's frame centred on
    its centre of mass (:attr:`JawContacts.offsets`), so that they do not depend on where the
    object is.

    Parameters
    ----------
    obj : MeshObject
        The object the jaws were closed on.
    jaws : JawContacts
        The contacts of ``n`` grasps (:func:`close_jaws`).
    frames : array_like, shape (n, 3, 3)
        The frames of the same grasps (:meth:`GraspPoses.frames`): their axis gives the closing
        direction of the flush test, their approach the pad rectangle's orientation.
    gripper : ParallelJawGripper
        The gripper: its ``mu`` (the default), ``torsion`` (of soft fingers), and
        ``finger_length`` by ``finger_width`` (the pad).
    mu : float or array_like, shape (n,), optional
        The friction coefficient (finite, ``>= 0``), one for all grasps or one per grasp;
        default ``gripper.mu``.
    cone : {"exact", "pyramid"}
        The friction cone model of the grasps (``Grasp(cone=)``); default ``"exact"``.
    edges : int
        The number of pyramid generators per contact (3 .. 65,536), used with
        ``cone="pyramid"``; default 8.
    faces : bool
        Model a flush pad as a face contact (the default); ``False`` makes every contact a soft
        finger.

    Returns
    -------
    list of MeshGrasp or None
        One item per grasp: ``None`` where ``jaws.reason`` is not ``"ok"``.

    Raises
    ------
    InvalidGraspError
        If an argument has the wrong type, ``frames`` are not ``n`` proper rotations, ``mu`` is
        negative, not finite or of another length, or ``cone``, ``edges`` or ``faces`` is
        invalid (all checked before any grasp is built).
    """
    instance(obj, MeshObject, "obj")
    instance(jaws, JawContacts, "jaws")
    instance(gripper, ParallelJawGripper, "gripper")
    n = len(jaws.reason)
    frame = frame_stack(frames, "frames", n)
    mus = _frictions(mu, gripper, n)
    check_option("cone", cone, CONES)
    edge_count = whole_number(edges, "edges", minimum=MIN_SPATIAL_EDGES, maximum=MAX_EDGES)
    use_faces = flag(faces, "faces")
    return [
        None
        if jaws.reason[i] != "ok"
        else _mesh_grasp(
            obj, jaws, i, frame[i], gripper, float(mus[i]), cone, edge_count, use_faces
        )
        for i in range(n)
    ]


def _mesh_grasp(
    obj: MeshObject,
    jaws: JawContacts,
    i: int,
    frame: np.ndarray,
    gripper: ParallelJawGripper,
    mu: float,
    cone: str,
    edges: int,
    faces: bool,
) -> MeshGrasp:
    """The contacts of grasp ``i`` of ``jaws``, modelled (see the module notes)."""
    points, normals, torsion, fingers, kinds = [], [], [], [], []
    for k in (0, 1):
        direction = frame[:, 1] * (1.0 if k == 0 else -1.0)
        local = jaws.offsets[i, k]
        patch = None
        if faces and jaws.normals[i, k] @ direction >= np.cos(FLUSH_ANGLE):
            patch = pad_patch(obj, int(jaws.faces[i, k]), local, frame, gripper)
        if patch is None:
            points.append(local[None, :])
            normals.append(jaws.normals[i, k][None, :])
            torsion.append([gripper.torsion])
            fingers.append([k])
            kinds.append("point")
        else:
            points.append(patch)
            normals.append(np.repeat(jaws.normals[i, k][None, :], len(patch), axis=0))
            torsion.append([0.0] * len(patch))
            fingers.append([k] * len(patch))
            kinds.append("face")
    soft = kinds == ["point", "point"]
    g = Grasp(
        np.concatenate(points),
        np.concatenate(normals),
        mu,
        contact="soft" if soft else "hard",
        torsion=np.concatenate(torsion) if soft else None,
        cone=cone,
        edges=edges,
        lam=obj.lam,
        center=np.zeros(3),
    )
    return MeshGrasp(g, (kinds[0], kinds[1]), tuple(int(f) for f in np.concatenate(fingers)))
