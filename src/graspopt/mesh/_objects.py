r"""Objects: a triangle mesh with its units, centre of mass and characteristic length.

A :class:`MeshObject` holds a :class:`trimesh.Trimesh` in metres (``scale`` converts the file's
units), the reference point of torques :math:`c` and the torque weight
:math:`\lambda = 1/\rho^2` of graspopt's wrench metric :math:`\|w\|^2 = \|F\|^2 + \lambda\|\tau\|^2`.

* :math:`c` is the centre of mass of a uniform solid — the volume centroid — when the mesh is
  watertight with a positive volume. An open mesh (a scan with holes) has no volume; its centre is
  then the area-weighted centroid of the surface (the centre of mass of a uniform shell), and
  ``center_source`` says ``"surface"``. ``center=`` overrides both.
* :math:`\rho` is the largest distance from :math:`c` to a vertex (GraspIt!'s ``maxRadius``; Dex-Net
  scales torques by a length of the same kind), so a unit force at the object's extremity has a
  unit torque; ``rho=`` overrides it.

A file is read without trimesh's processing (which drops non-finite vertices with their faces
without a word) and checked and cleaned here (:mod:`._cleaning`): a NaN or infinite vertex is an
error, duplicate faces count once, the winding is made consistent. Face normals and areas are
computed from the triangles at any scale (:mod:`._triangles`), and the centroids in the object's
local frame (:mod:`._local_frame`), so neither the object's size nor its position changes them.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import FloatArray, IntArray, bounded_repr, numeric_array, real_number
from ..core._grasp import torque_weight
from ..errors import InvalidGeometryError, InvalidGraspError
from ._checks import geometry_errors, rigid_motion
from ._cleaning import checked_arrays, cleaned, coarse_single_precision, non_finite
from ._local_frame import LocalFrame
from ._triangles import surface_centroid, triangle_areas, triangle_normals, volume_centroid

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".gltf", ".off")
CENTER_SOURCES = ("volume", "surface", "given")

COORDINATE_ROUNDING = 8 * float(np.finfo(float).eps)
"""World coordinates are known to this fraction of their magnitude (a few roundings of a double):
tolerances on the shape of an object far from the origin are at least that large."""


@dataclass(frozen=True, eq=False)
class MeshObject:
    r"""A rigid object given by a triangle mesh (lengths in metres).

    :func:`load_object` makes one: it checks, scales and repairs the mesh and finds the centre
    and :math:`\rho`. Calling the class directly checks the arguments' types and values only.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The triangle mesh, in metres (``scale`` already applied), with outward face normals.
    name : str
        The object's name, as in the ``object`` column of a grasp table.
    center : array_like, shape (3,)
        The reference point of torques :math:`c` in metres: see ``center_source``.
    center_source : {"volume", "surface", "given"}
        Where ``center`` comes from: the volume centroid of a watertight mesh, the area-weighted
        surface centroid of an open one, or the ``center=`` of :func:`load_object`.
    rho : float
        The characteristic length :math:`\rho` in metres (the torque weight is
        :math:`\lambda = 1/\rho^2`, which must be a normal float).
    scale : float
        The factor the file's coordinates were multiplied by to give metres (default 1).
    source : str or None
        The path the mesh was read from; ``None`` (the default) for a mesh given as a
        :class:`trimesh.Trimesh`.

    Attributes
    ----------
    mesh, name, center_source, rho, scale, source
        As given (``rho`` and ``scale`` as floats).
    center : ndarray, shape (3,)
        The centre, as a read-only float array.
    lam : float
        The torque weight :math:`\lambda = 1/\rho^2`, in 1/m².
    watertight : bool
        Whether the mesh is closed (trimesh's ``is_watertight``).
    n_faces : int
        The number of triangles.
    length_scale : float
        The length of the bounding-box diagonal, in metres: the scale tolerances refer to.
    rounding : float
        How far a world coordinate of the mesh may be off by rounding, in metres (a few ulps of
        the largest coordinate): shape tolerances are never below it.
    vertices : ndarray, shape (m, 3)
        The vertices, in metres.
    faces : ndarray, shape (k, 3)
        The vertex indices of each triangle (int64).
    face_normals : ndarray, shape (k, 3)
        The outward unit normal of each triangle, computed from its vertices at any scale
        (:func:`~._triangles.triangle_normals`).
    triangles : ndarray, shape (k, 3, 3)
        The three vertices of each triangle, in metres.
    local_vertices : ndarray, shape (m, 3)
        The vertices relative to ``center``: the frame grasps are evaluated in.
    local_triangles : ndarray, shape (k, 3, 3)
        The triangles relative to ``center``.
    face_areas : ndarray, shape (k,)
        The area of each triangle, in m².

    Raises
    ------
    InvalidGeometryError
        If ``mesh`` is not a :class:`trimesh.Trimesh`, ``name`` is not text, ``center`` not a
        finite 3-vector, ``center_source`` not one of the three, or ``rho`` or ``scale`` not
        positive and finite.
    """

    mesh: Any
    name: str
    center: np.ndarray
    center_source: str
    rho: float
    scale: float = 1.0
    source: str | None = None

    def __post_init__(self) -> None:
        trimesh = optional_import("trimesh", "a mesh object")
        with geometry_errors():
            if not isinstance(self.mesh, trimesh.Trimesh):
                raise InvalidGraspError(
                    f"mesh must be a trimesh.Trimesh, got {type(self.mesh).__name__}"
                )
            if not isinstance(self.name, str):
                raise InvalidGraspError(f"name must be text, got {bounded_repr(self.name)}")
            center = numeric_array(self.center, "center", max_size=3).reshape(-1)
            if center.shape != (3,) or not np.all(np.isfinite(center)):
                raise InvalidGraspError(
                    f"center must be a finite 3-vector, got {bounded_repr(self.center)}"
                )
            if not isinstance(self.center_source, str) or self.center_source not in CENTER_SOURCES:
                raise InvalidGraspError(
                    f"center_source must be one of {', '.join(CENTER_SOURCES)}, "
                    f"got {bounded_repr(self.center_source)}"
                )
            rho = real_number(self.rho, "rho", positive=True)
            torque_weight(rho)  # (a length whose 1/rho^2 is a float)
            scale = real_number(self.scale, "scale", positive=True)
            if self.source is not None and not isinstance(self.source, str):
                raise InvalidGraspError(
                    f"source must be text or None, got {bounded_repr(self.source)}"
                )
        center.setflags(write=False)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "rho", rho)
        object.__setattr__(self, "scale", scale)

    @property
    def lam(self) -> float:
        r"""The torque weight :math:`\lambda = 1/\rho^2`, in 1/m²."""
        return 1.0 / self.rho**2

    @property
    def watertight(self) -> bool:
        """Whether the mesh is closed (trimesh's ``is_watertight``)."""
        return bool(self.mesh.is_watertight)

    @property
    def n_faces(self) -> int:
        """The number of triangles."""
        return len(self.mesh.faces)

    @cached_property
    def length_scale(self) -> float:
        """The length of the bounding-box diagonal, in metres: the scale tolerances refer to."""
        extents = np.ptp(self.vertices, axis=0)
        peak = float(np.max(extents))
        return peak * float(np.linalg.norm(extents / peak)) if peak > 0 else 0.0

    @cached_property
    def rounding(self) -> float:
        """How far a world coordinate of the mesh may be off by rounding (metres)."""
        return COORDINATE_ROUNDING * float(np.max(np.abs(self.vertices)))

    @cached_property
    def vertices(self) -> FloatArray:
        """The vertices (m, 3), in metres."""
        return np.asarray(self.mesh.vertices, dtype=float)

    @cached_property
    def faces(self) -> IntArray:
        """The vertex indices (k, 3) of each triangle."""
        return np.asarray(self.mesh.faces, dtype=np.int64)

    @cached_property
    def face_normals(self) -> FloatArray:
        """The outward unit normal (k, 3) of each triangle (from the winding, at any scale)."""
        return triangle_normals(self.triangles)

    @cached_property
    def triangles(self) -> FloatArray:
        """The three vertices of each triangle (k, 3, 3), in metres."""
        return self.vertices[self.faces]

    @cached_property
    def local_vertices(self) -> FloatArray:
        """The vertices (m, 3) relative to the centre, in metres: the frame grasps are evaluated in."""
        return self.vertices - self.center

    @cached_property
    def local_triangles(self) -> FloatArray:
        """The triangles (k, 3, 3) relative to the centre, in metres."""
        return self.local_vertices[self.faces]

    @cached_property
    def face_areas(self) -> FloatArray:
        """The area of each triangle (k,), in square metres."""
        return triangle_areas(self.local_triangles)

    def transformed(self, rotation: Any, translation: Any = None) -> MeshObject:
        """The same object moved by x -> R x + t (centre included; ρ unchanged).

        Parameters
        ----------
        rotation : array_like, shape (3, 3)
            The rotation R: orthonormal (to 1e-9) with determinant +1.
        translation : array_like, shape (3,), optional
            The translation t, in metres; default none.

        Returns
        -------
        MeshObject
            A moved copy of the mesh with the centre R c + t; ``name``, ``center_source``,
            ``rho``, ``scale`` and ``source`` are kept.

        Raises
        ------
        InvalidGeometryError
            If ``rotation`` is not a finite 3x3 orthonormal matrix, or is a reflection, or
            ``translation`` is not a finite 3-vector (or moves a vertex past the floats).
        """
        with geometry_errors():
            rot, t = rigid_motion(rotation, translation)
        matrix = np.eye(4)
        matrix[:3, :3], matrix[:3, 3] = rot, t
        mesh = self.mesh.copy()
        mesh.apply_transform(matrix)
        with geometry_errors():
            non_finite(np.asarray(mesh.vertices), f"{self.name!r} moved")
        return MeshObject(
            mesh,
            self.name,
            rot @ self.center + t,
            self.center_source,
            self.rho,
            self.scale,
            self.source,
        )

    def __repr__(self) -> str:
        kind = "watertight" if self.watertight else "open"
        return (
            f"MeshObject({self.name!r}, {self.n_faces} faces, {kind}, "
            f"center from {self.center_source}, rho={self.rho:.4g} m)"
        )


def _read_file(source: Any, trimesh: Any) -> tuple[Any, Any, str, str]:
    """The raw vertices and faces of a mesh file (no processing), its stem and its path."""
    if not isinstance(source, (str, os.PathLike)):
        raise InvalidGeometryError(
            "source must be a mesh file's path or a trimesh.Trimesh, got "
            f"{type(source).__name__} {bounded_repr(source)}"
        )
    try:
        path = os.fspath(source)
    except TypeError as exc:
        raise InvalidGeometryError(f"source is not a usable path: {exc}") from None
    if not isinstance(path, str) or "\x00" in path or not path.strip():
        raise InvalidGeometryError(f"source {bounded_repr(path)} is not a usable file path")
    if not os.path.exists(path):
        raise InvalidGeometryError(f"no mesh file at {path!r}")
    if not os.path.isfile(path):
        raise InvalidGeometryError(f"{path!r} is not a file")
    name = os.path.splitext(os.path.basename(path))[0]
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
        if not isinstance(loaded, trimesh.Trimesh):
            raise InvalidGeometryError(f"{path!r} holds no triangle mesh")
        vertices, faces = np.asarray(loaded.vertices), np.asarray(loaded.faces)
        if path.lower().endswith(".ply"):
            _check_ply_counts(path, vertices, faces)
        return vertices, faces, name, path
    except InvalidGeometryError:
        raise
    except Exception as exc:  # trimesh and numpy raise many kinds on a bad file, MemoryError too
        raise InvalidGeometryError(
            f"could not read {path!r} as a mesh ({type(exc).__name__}: {bounded_repr(str(exc))})"
        ) from exc


PLY_HEADER_BYTES = 1 << 16
"""The most bytes of a PLY file read for its header."""


def _ply_counts(path: str) -> dict[str, int]:
    """The element counts a PLY file's header declares (``{"vertex": m, "face": k}``)."""
    with open(path, "rb") as handle:
        head = handle.read(PLY_HEADER_BYTES)
    end = head.find(b"end_header")
    counts: dict[str, int] = {}
    for line in head[: max(end, 0)].decode("ascii", "replace").splitlines():
        words = line.split()
        if len(words) == 3 and words[0] == "element" and words[2].isdigit():
            counts[words[1]] = int(words[2])
    return counts


def _check_ply_counts(path: str, vertices: np.ndarray, faces: np.ndarray) -> None:
    """Refuse a PLY file whose data do not fill its header's counts (trimesh reads what is there)."""
    counts = _ply_counts(path)
    n_vertices = len(vertices) if np.ndim(vertices) == 2 else 0
    n_faces = len(faces) if np.ndim(faces) == 2 else 0  # (polygons become several triangles)
    if counts.get("vertex", n_vertices) != n_vertices or counts.get("face", 0) > n_faces:
        raise InvalidGeometryError(
            f"{path!r}: the header declares {counts.get('vertex', 0):,} vertices and "
            f"{counts.get('face', 0):,} faces, the file holds {n_vertices:,} and {n_faces:,} "
            "triangles: a truncated file, or a header that lies about its counts"
        )


def _read_source(source: Any, trimesh: Any) -> tuple[Any, Any, str, str | None]:
    """The raw vertices and faces of ``source`` (a path or a Trimesh), a default name and path."""
    if isinstance(source, trimesh.Trimesh):
        return np.asarray(source.vertices), np.asarray(source.faces), "mesh", None
    if isinstance(source, trimesh.Scene):
        raise InvalidGeometryError(
            f"source is a trimesh.Scene of {len(source.geometry)} geometries, not one mesh: pass "
            "scene.to_mesh() (all of them as one mesh) or one of scene.geometry.values()"
        )
    return _read_file(source, trimesh)


def _check_arguments(scale: Any, center: Any, rho: Any, name: Any) -> tuple[float, Any, Any]:
    with geometry_errors():
        s = real_number(scale, "scale", positive=True)
        c = None
        if center is not None:
            c = numeric_array(center, "center", max_size=3).reshape(-1)
            if c.shape != (3,) or not np.all(np.isfinite(c)):
                raise InvalidGraspError(
                    f"center must be a finite 3-vector, got {bounded_repr(center)}"
                )
        r = None if rho is None else real_number(rho, "rho", positive=True)
        if name is not None and not isinstance(name, str):
            raise InvalidGraspError(f"name must be text or None, got {bounded_repr(name)}")
    return s, c, r


def _center(vertices: FloatArray, faces: IntArray, watertight: bool) -> tuple[FloatArray, str]:
    """The volume centroid of a closed mesh with a positive volume, else the surface centroid."""
    frame = LocalFrame.around(vertices)
    local = frame.to_local(vertices)[faces]
    if watertight:
        volume, centroid = volume_centroid(local)
        if volume > 0:
            return frame.to_world(centroid), "volume"
    return frame.to_world(surface_centroid(local)), "surface"


def load_object(
    source: Any,
    *,
    scale: float = 1.0,
    center: Any = None,
    rho: float | None = None,
    name: str | None = None,
) -> MeshObject:
    """Load an OBJ/STL/PLY/GLB file (or take a :class:`trimesh.Trimesh`) as a :class:`MeshObject`.

    The file is read without trimesh's processing, which would drop a NaN or infinite vertex with
    its faces without a word; the arrays are checked (:func:`~._cleaning.checked_arrays`), scaled
    to metres and cleaned (:func:`~._cleaning.cleaned`: merged vertices, faces of zero area and
    duplicated faces dropped, a consistent winding, a watertight mesh turned inside out flipped)
    so that face normals point outwards. Then come the centre and ρ (see :mod:`._objects`).

    Parameters
    ----------
    source : str, path-like or trimesh.Trimesh
        A mesh file that trimesh reads as one triangle mesh (OBJ, STL, PLY, GLB, glTF, OFF), or a
        mesh, which is copied (a :class:`trimesh.Scene` is refused: pass ``scene.to_mesh()``).
    scale : float
        Multiplies the file's coordinates to give metres (0.001 for a file in millimetres);
        default 1.
    center : array_like, shape (3,), optional
        The centre of mass in metres, in the scaled frame; default the volume centroid of a
        watertight mesh of positive volume, else the area-weighted surface centroid.
    rho : float, optional
        The characteristic length in metres; default the largest distance from the centre to a
        vertex.
    name : str, optional
        The object's name; default the file's stem, or ``"mesh"`` for a :class:`trimesh.Trimesh`.

    Returns
    -------
    MeshObject
        The object, with ``center_source`` ``"volume"``, ``"surface"`` or ``"given"``.

    Raises
    ------
    MissingDependencyError
        If trimesh is not installed (``pip install "graspopt[mesh]"``).
    InvalidGeometryError
        If ``scale`` or ``rho`` is not a positive finite number, ``center`` not a finite
        3-vector or ``name`` not text (all checked before the file is read); if there is no file
        at ``source``, or trimesh cannot read it (any error of trimesh's or numpy's, a header
        that lies about its counts included: the message names the file) or it holds no triangle
        mesh; if a vertex is NaN or infinite, before or after scaling (the message says how many
        and which), a face refers to a vertex that does not exist, no face has a positive area,
        or ρ gives no representable torque weight.

    Examples
    --------
    >>> import trimesh
    >>> box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]), name="box")
    >>> box
    MeshObject('box', 12 faces, watertight, center from volume, rho=0.04387 m)
    """
    trimesh = optional_import("trimesh", "loading a mesh")
    s, given_center, given_rho = _check_arguments(scale, center, rho, name)
    raw_vertices, raw_faces, default_name, path = _read_source(source, trimesh)
    label = name or default_name
    where = repr(path if path is not None else label)
    vertices, faces = checked_arrays(raw_vertices, raw_faces, where)
    coarse_single_precision(vertices, where)
    if s != 1.0:
        with np.errstate(over="ignore", under="ignore"):
            vertices = vertices * s
        non_finite(vertices, where, after=f" after scale={s:g}")
    vertices, faces = cleaned(vertices, faces)
    if len(faces) == 0:
        raise InvalidGeometryError(f"{where} has no faces of positive area")
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    if given_center is not None:
        c, source_kind = given_center, "given"
    else:
        c, source_kind = _center(vertices, faces, bool(mesh.is_watertight))
    if given_rho is None:
        offsets = vertices - c
        peak = np.max(np.abs(offsets), axis=1, keepdims=True)
        rows = np.where(peak > 0, peak, 1.0)
        given_rho = float(np.max(peak[:, 0] * np.linalg.norm(offsets / rows, axis=1)))
    if not (math.isfinite(given_rho) and given_rho > 0):
        raise InvalidGeometryError(
            f"{where}: characteristic length rho must be positive, got {given_rho}"
        )
    with geometry_errors():
        torque_weight(given_rho)
    return MeshObject(mesh, label, c, source_kind, given_rho, s, path)
