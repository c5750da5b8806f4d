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
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from .._optional import optional_import
from ..errors import InvalidGeometryError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".gltf", ".off")


@dataclass(frozen=True, eq=False)
class MeshObject:
    r"""A rigid object given by a triangle mesh (lengths in metres).

    :func:`load_object` makes one: it scales and repairs the mesh and finds the centre and
    :math:`\rho`. Calling the class directly checks nothing.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The triangle mesh, in metres (``scale`` already applied), with outward face normals.
    name : str
        The object's name, as in the ``object`` column of a grasp table.
    center : ndarray, shape (3,)
        The reference point of torques :math:`c` in metres (read-only): see ``center_source``.
    center_source : {"volume", "surface", "given"}
        Where ``center`` comes from: the volume centroid of a watertight mesh, the area-weighted
        surface centroid of an open one, or the ``center=`` of :func:`load_object`.
    rho : float
        The characteristic length :math:`\rho` in metres (the torque weight is
        :math:`\lambda = 1/\rho^2`).
    scale : float
        The factor the file's coordinates were multiplied by to give metres (default 1).
    source : str or None
        The path the mesh was read from; ``None`` (the default) for a mesh given as a
        :class:`trimesh.Trimesh`.
    lam : float
        The torque weight :math:`\lambda = 1/\rho^2`, in 1/m².
    watertight : bool
        Whether the mesh is closed (trimesh's ``is_watertight``).
    n_faces : int
        The number of triangles.
    length_scale : float
        The length of the bounding-box diagonal, in metres: the scale tolerances refer to.
    vertices : ndarray, shape (m, 3)
        The vertices, in metres.
    faces : ndarray, shape (k, 3)
        The vertex indices of each triangle (int64).
    face_normals : ndarray, shape (k, 3)
        The outward unit normal of each triangle.
    triangles : ndarray, shape (k, 3, 3)
        The three vertices of each triangle, in metres.
    face_areas : ndarray, shape (k,)
        The area of each triangle, in m².
    """

    mesh: Any
    name: str
    center: np.ndarray
    center_source: str
    rho: float
    scale: float = 1.0
    source: str | None = None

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

    @property
    def length_scale(self) -> float:
        """The length of the bounding-box diagonal, in metres: the scale tolerances refer to."""
        return float(np.linalg.norm(self.mesh.extents))

    @cached_property
    def vertices(self) -> np.ndarray:
        """The vertices (m, 3), in metres."""
        return np.asarray(self.mesh.vertices, dtype=float)

    @cached_property
    def faces(self) -> np.ndarray:
        """The vertex indices (k, 3) of each triangle."""
        return np.asarray(self.mesh.faces, dtype=np.int64)

    @cached_property
    def face_normals(self) -> np.ndarray:
        """Outward unit normals of the faces (from the winding)."""
        return np.asarray(self.mesh.face_normals, dtype=float)

    @cached_property
    def triangles(self) -> np.ndarray:
        """The three vertices of each triangle (k, 3, 3), in metres."""
        return self.vertices[self.faces]

    @cached_property
    def face_areas(self) -> np.ndarray:
        """The area of each triangle (k,), in square metres."""
        return np.asarray(self.mesh.area_faces, dtype=float)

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
            If ``rotation`` is not a 3x3 orthonormal matrix, or is a reflection.
        """
        rot = np.asarray(rotation, dtype=float)
        t = np.zeros(3) if translation is None else np.asarray(translation, dtype=float)
        if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3), atol=1e-9):
            raise InvalidGeometryError("rotation must be a 3x3 orthonormal matrix")
        if np.linalg.det(rot) < 0:
            raise InvalidGeometryError("rotation must be proper (det = +1), not a reflection")
        matrix = np.eye(4)
        matrix[:3, :3], matrix[:3, 3] = rot, t
        mesh = self.mesh.copy()
        mesh.apply_transform(matrix)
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


def _read_mesh(source: Any, trimesh: Any) -> tuple[Any, str, str | None]:
    if isinstance(source, trimesh.Trimesh):
        return source.copy(), "mesh", None
    path = os.fspath(source)
    if not os.path.exists(path):
        raise InvalidGeometryError(f"no mesh file at {path!r}")
    name = os.path.splitext(os.path.basename(path))[0]
    try:
        loaded = trimesh.load(path, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many kinds on a bad file
        raise InvalidGeometryError(f"could not read {path!r} as a mesh: {exc}") from exc
    if not isinstance(loaded, trimesh.Trimesh):
        raise InvalidGeometryError(f"{path!r} holds no triangle mesh")
    return loaded, name, path


def _surface_centroid(mesh: Any) -> np.ndarray:
    areas = np.asarray(mesh.area_faces, dtype=float)
    return np.asarray(mesh.triangles_center.T @ areas / areas.sum(), dtype=float)


def load_object(
    source: Any,
    *,
    scale: float = 1.0,
    center: Any = None,
    rho: float | None = None,
    name: str | None = None,
) -> MeshObject:
    """Load an OBJ/STL/PLY/GLB file (or take a :class:`trimesh.Trimesh`) as a :class:`MeshObject`.

    The mesh is scaled to metres, its unreferenced vertices and faces of zero area are dropped,
    an inconsistent winding is fixed and a watertight mesh turned inside out is flipped, so that
    face normals point outwards. Then come the centre and ρ (see :mod:`._objects`).

    Parameters
    ----------
    source : str, path-like or trimesh.Trimesh
        A mesh file that trimesh reads as one triangle mesh (OBJ, STL, PLY, GLB, glTF, OFF), or a
        mesh, which is copied.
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
        If there is no file at ``source``, trimesh cannot read it or it holds no triangle mesh;
        if ``scale`` or ``rho`` is not positive and finite, ``center`` is not a finite 3-vector,
        or the mesh has no face of positive area or a vertex that is NaN or infinite.
    """
    trimesh = optional_import("trimesh", "loading a mesh")
    mesh, default_name, path = _read_mesh(source, trimesh)
    if not np.isfinite(scale) or scale <= 0:
        raise InvalidGeometryError(f"scale must be positive and finite, got {scale}")
    if scale != 1.0:
        mesh.apply_scale(scale)
    mesh.remove_unreferenced_vertices()
    areas = np.asarray(mesh.area_faces, dtype=float)
    keep = areas > 0
    if not np.all(keep):
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
    if len(mesh.faces) == 0:
        raise InvalidGeometryError(f"{name or default_name!r} has no faces of positive area")
    vertices = np.asarray(mesh.vertices, dtype=float)
    if not np.all(np.isfinite(vertices)):
        raise InvalidGeometryError(f"{name or default_name!r} has NaN or infinite vertices")
    if not mesh.is_winding_consistent:
        trimesh.repair.fix_winding(mesh)
    if mesh.is_watertight and mesh.volume < 0:
        trimesh.repair.fix_inversion(mesh)
    if center is not None:
        c = np.asarray(center, dtype=float).reshape(-1)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise InvalidGeometryError(f"center must be a finite 3-vector, got {center!r}")
        source_kind = "given"
    elif mesh.is_watertight and mesh.volume > 0:
        c, source_kind = np.asarray(mesh.center_mass, dtype=float), "volume"
    else:
        c, source_kind = _surface_centroid(mesh), "surface"
    if rho is None:
        rho = float(np.max(np.linalg.norm(vertices - c, axis=1)))
    if not np.isfinite(rho) or rho <= 0:
        raise InvalidGeometryError(f"characteristic length rho must be positive, got {rho}")
    c.setflags(write=False)
    return MeshObject(mesh, name or default_name, c, source_kind, float(rho), float(scale), path)
