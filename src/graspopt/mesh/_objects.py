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
    """A rigid object given by a triangle mesh (lengths in metres)."""

    mesh: Any
    name: str
    center: np.ndarray
    center_source: str
    rho: float
    scale: float = 1.0
    source: str | None = None

    @property
    def lam(self) -> float:
        r"""The torque weight :math:`\lambda = 1/\rho^2`."""
        return 1.0 / self.rho**2

    @property
    def watertight(self) -> bool:
        return bool(self.mesh.is_watertight)

    @property
    def n_faces(self) -> int:
        return len(self.mesh.faces)

    @property
    def length_scale(self) -> float:
        """The length of the bounding-box diagonal: the scale tolerances refer to."""
        return float(np.linalg.norm(self.mesh.extents))

    @cached_property
    def vertices(self) -> np.ndarray:
        return np.asarray(self.mesh.vertices, dtype=float)

    @cached_property
    def faces(self) -> np.ndarray:
        return np.asarray(self.mesh.faces, dtype=np.int64)

    @cached_property
    def face_normals(self) -> np.ndarray:
        """Outward unit normals of the faces (from the winding)."""
        return np.asarray(self.mesh.face_normals, dtype=float)

    @cached_property
    def triangles(self) -> np.ndarray:
        return self.vertices[self.faces]

    @cached_property
    def face_areas(self) -> np.ndarray:
        return np.asarray(self.mesh.area_faces, dtype=float)

    def transformed(self, rotation: Any, translation: Any = None) -> MeshObject:
        """The same object moved by x -> R x + t (centre included; ρ unchanged)."""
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

    Parameters
    ----------
    source : path or trimesh.Trimesh
    scale : float
        Multiplies the file's coordinates to give metres (0.001 for a file in millimetres).
    center : array_like, optional
        The centre of mass in the scaled frame; default the volume centroid of a watertight mesh,
        else the area-weighted surface centroid.
    rho : float, optional
        The characteristic length; default the largest centre-to-vertex distance.
    name : str, optional
        Default the file's stem.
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
