r"""The object's collision model: a convex decomposition (CoACD), computed once per object.

MuJoCo collides convex shapes: a mesh geom is replaced by its convex hull. A concave object
(a mug, a bunny's ears) is therefore given as several convex parts, found by CoACD
(Wei et al., "Approximate convex decomposition for 3D meshes with collision-aware concavity
and tree search", SIGGRAPH 2022; ``pip install coacd``). A mesh that is convex already is one
part, its hull, without CoACD.

A decomposition takes seconds to minutes (the 16,301-face bunny: about a minute at
:data:`DEFAULT_THRESHOLD`), so it is cached: in memory for the process, and in ``cache_dir``
(default :func:`default_cache_dir`) as an ``.npz`` file named by a hash of the mesh's vertices,
faces and the decomposition's settings, so every worker and every later run reads it back. A
convex mesh's hull (and the hull ``max_parts=1`` asks for) takes milliseconds and is kept in
memory only.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import FloatArray, IntArray, real_number, whole_number
from ..errors import InvalidGeometryError, InvalidGraspError
from ..mesh._checks import instance
from ..mesh._objects import MeshObject

DEFAULT_THRESHOLD = 0.05
"""CoACD's concavity threshold (a fraction of the object's size): coarser parts, faster."""

DEFAULT_MAX_PARTS = 12
"""The most convex parts of one object (each costs collision tests every step)."""

MAX_HULL_VERTICES = 32
"""The most vertices of one part's hull (MuJoCo's convex collisions cost grows with them)."""

CONVEX_RTOL = 1e-6
"""A mesh whose volume is its hull's to this fraction is convex (one part, no CoACD)."""

CACHE_VERSION = 1
"""Bumped when the cached arrays change meaning (older files are then ignored)."""

_MEMORY: dict[str, ConvexParts] = {}


@dataclass(frozen=True, eq=False)
class ConvexParts:
    """The convex parts of one object, in metres and in the object's (mesh) frame.

    Attributes
    ----------
    vertices : list of ndarray, shape (m_k, 3)
        The vertices of each part's hull.
    faces : list of ndarray, shape (f_k, 3)
        The triangles of each part's hull (outward winding).
    method : {"convex", "hull", "coacd"}
        ``"convex"``: the mesh was convex, one part; ``"hull"``: one part was asked for, the
        hull of a mesh that is not convex; ``"coacd"``: CoACD's parts.
    key : str
        The hash the cache keys the parts by.
    """

    vertices: list[FloatArray]
    faces: list[IntArray]
    method: str
    key: str

    def __len__(self) -> int:
        return len(self.vertices)

    def __repr__(self) -> str:
        return f"ConvexParts({len(self)} parts, {self.method})"


def default_cache_dir() -> Path:
    """``$GRASPOPT_CACHE/sim``, else ``$XDG_CACHE_HOME/graspopt/sim``, else ``~/.cache/graspopt/sim``."""
    if os.environ.get("GRASPOPT_CACHE"):
        return Path(os.environ["GRASPOPT_CACHE"]) / "sim"
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "graspopt" / "sim"


def _key(obj: MeshObject, threshold: float, max_parts: int) -> str:
    digest = hashlib.sha256()
    for arr in (obj.vertices, obj.faces):
        digest.update(np.ascontiguousarray(arr).tobytes())
    digest.update(f"v{CACHE_VERSION} {threshold!r} {max_parts} {MAX_HULL_VERTICES}".encode())
    return digest.hexdigest()[:32]


def _hull_of(vertices: FloatArray, trimesh: Any) -> tuple[FloatArray, IntArray]:
    hull = trimesh.convex.convex_hull(vertices)
    return np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=np.int64)


def _is_convex(obj: MeshObject, hull_vertices: FloatArray, trimesh: Any) -> bool:
    if not obj.watertight:
        return False
    volume = abs(float(obj.mesh.volume))
    hull_volume = float(trimesh.convex.convex_hull(hull_vertices).volume)
    return hull_volume > 0 and abs(hull_volume - volume) <= CONVEX_RTOL * hull_volume


def _coacd_parts(
    obj: MeshObject, threshold: float, max_parts: int, trimesh: Any
) -> list[tuple[FloatArray, IntArray]]:
    coacd = optional_import("coacd", "the convex decomposition of a simulated object")
    coacd.set_log_level("error")
    try:
        found = coacd.run_coacd(
            coacd.Mesh(obj.vertices, obj.faces),
            threshold=threshold,
            max_convex_hull=max_parts,
            preprocess_mode="auto",
            preprocess_resolution=30,
            resolution=1000,
            mcts_iterations=50,
            mcts_max_depth=2,
            mcts_nodes=10,
            decimate=True,
            max_ch_vertex=MAX_HULL_VERTICES,
            seed=0,
        )
    except Exception as exc:  # CoACD raises RuntimeError and others on meshes it cannot repair
        raise InvalidGeometryError(
            f"{obj.name!r}: CoACD could not decompose the mesh ({type(exc).__name__}: {exc})"
        ) from exc
    parts = []
    for vertices, _ in found:
        v = np.asarray(vertices, dtype=float)
        if len(v) >= 4 and np.linalg.matrix_rank(v - v.mean(axis=0), tol=1e-12) == 3:
            parts.append(_hull_of(v, trimesh))
    if not parts:
        raise InvalidGeometryError(f"{obj.name!r}: CoACD found no convex part with a volume")
    return parts


def _load(path: Path, key: str) -> ConvexParts | None:
    try:
        with np.load(path) as data:
            count = int(data["count"])
            vertices = [np.asarray(data[f"v{k}"], dtype=float) for k in range(count)]
            faces = [np.asarray(data[f"f{k}"], dtype=np.int64) for k in range(count)]
            method = str(data["method"])
    except (OSError, KeyError, ValueError):  # a missing, partial or foreign file: decompose again
        return None
    return ConvexParts(vertices, faces, method, key)


def _save(path: Path, parts: ConvexParts) -> None:
    arrays: dict[str, Any] = {"count": len(parts), "method": parts.method}
    for k, (v, f) in enumerate(zip(parts.vertices, parts.faces, strict=True)):
        arrays[f"v{k}"], arrays[f"f{k}"] = v, f
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp.npz")
        np.savez(partial, **arrays)
        os.replace(partial, path)
    except OSError:  # a read-only or full cache: the parts are still returned, just not kept
        pass


def convex_parts(
    obj: MeshObject,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    max_parts: int = DEFAULT_MAX_PARTS,
    cache_dir: str | os.PathLike[str] | None = None,
) -> ConvexParts:
    """The convex parts of ``obj``: its hull if it is convex, else CoACD's decomposition (cached).

    Parameters
    ----------
    obj : MeshObject
        The object (:func:`graspopt.mesh.load_object`), in metres.
    threshold : float
        CoACD's concavity threshold, in (0, 1]; default :data:`DEFAULT_THRESHOLD`.
    max_parts : int
        The most parts, 1 to 64; default :data:`DEFAULT_MAX_PARTS`.
    cache_dir : str or path-like, optional
        Where decompositions are kept; default :func:`default_cache_dir`. A folder that cannot
        be written only means the parts are not kept.

    Returns
    -------
    ConvexParts
        The parts, in the object's frame.

    Raises
    ------
    InvalidGraspError
        If an argument is not of its type and range (checked before any work).
    InvalidGeometryError
        If CoACD fails on the mesh or finds no part with a volume.
    MissingDependencyError
        If trimesh, or (for a concave mesh) coacd, is not installed
        (``pip install "graspopt[sim]"``).
    """
    instance(obj, MeshObject, "obj")
    t = real_number(threshold, "threshold", positive=True)
    if t > 1:
        raise InvalidGraspError(f"threshold must be in (0, 1], got {t:g}")
    n = whole_number(max_parts, "max_parts", minimum=1, maximum=64)
    if cache_dir is not None and not isinstance(cache_dir, (str, os.PathLike)):
        raise InvalidGraspError(
            f"cache_dir must be a folder's path or None, got {type(cache_dir).__name__}"
        )
    key = _key(obj, t, n)
    if key in _MEMORY:
        return _MEMORY[key]
    folder = Path(os.fspath(cache_dir)) if cache_dir is not None else default_cache_dir()
    path = folder / f"{key}.npz"
    parts = _load(path, key) if path.is_file() else None
    if parts is None:
        trimesh = optional_import("trimesh", "the convex decomposition of a simulated object")
        hull = _hull_of(obj.vertices, trimesh)
        if _is_convex(obj, hull[0], trimesh):
            found, method = [hull], "convex"
        elif n == 1:
            found, method = [hull], "hull"
        else:
            found, method = _coacd_parts(obj, t, n, trimesh), "coacd"
        parts = ConvexParts([v for v, _ in found], [f for _, f in found], method, key)
        if method == "coacd":  # (a hull takes milliseconds: only CoACD's parts are kept on disk)
            _save(path, parts)
    _MEMORY[key] = parts
    return parts
