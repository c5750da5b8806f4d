r"""The audit of GraspNet-1Billion's score: graspopt's exact-mesh score beside it, and why they differ.

graspopt's score of a GraspNet grasp closes each jaw along GraspNet's own line of action (from
:math:`c \mp \tfrac W2 a`, over :math:`W/2`) to the **first triangle its ray meets**, takes the
**face normal** there, computes the friction the antipodal test needs,
:math:`\mu^* = \tan\max(\alpha_1, \alpha_2)` (:func:`graspopt.mesh.antipodal_mu`), and rounds
it **up to GraspNet's grid**: the score is the smallest :math:`\mu \ge \mu^*` of
:math:`\{0.2, 0.4, \dots, 1.2\}`, −1 when a jaw meets nothing, meets the inside of the surface,
or :math:`\mu^* > 1.2`. The model of GraspNet's own score is
:func:`graspopt.research.conventions.graspnet_scores`. Where the two differ, :func:`audit_causes`
names why, per grasp:

=================================  ======  ==============================================
cause                              kind    meaning
=================================  ======  ==============================================
``graspnet_passed_through``        bug     a jaw's ray meets the mesh but GraspNet's
                                           zero-crossing search finds no contact on its SDF
                                           (its quadratic fit gives up below 1e-10
                                           curvature: the finger passes through a flat face)
``graspnet_off_surface``           tool    GraspNet's zero crossing lies off its surface
                                           threshold when the normal is looked up: no contact
``graspnet_near_miss``             tool    a jaw's ray misses the mesh, but its line passes
                                           within 0.707·dx of GraspNet's SDF surface: a contact
``graspnet_behind_surface``        bug     GraspNet's contact is more than one cell behind
                                           the first surface the jaw meets
``graspnet_unsigned_normal``       tool    a mesh normal faces away from its jaw (the jaw
                                           starts inside): GraspNet's test takes ``|n·d|`` and
                                           passes it
``graspnet_normal_estimate``       tool    the contacts agree; GraspNet's plane-fit normals
                                           (few distinct values) give another score than the
                                           faces' normals
``graspnet_contact_offset``        tool    the contacts agree to a cell, but the offset of
                                           the SDF's zero crossings changes the angles
``graspnet_mu_threshold``          tool    with the above: the two needed μ lie within 0.05
                                           of a grid value between them
=================================  ======  ==============================================
"""

from __future__ import annotations

import gzip
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...core._arrays import FloatArray, real_number
from ...errors import InvalidGeometryError
from ...io._paths import input_file, read_bytes
from ...mesh import MeshObject, RayCaster, antipodal_mu, load_object
from ...mesh._checks import instance
from ..conventions._graspnet import (
    CAUSES,
    GRASPNET_MUS,
    NO_SCORE,
    GraspNetScores,
    antipodal_angles,
    friction_grid,
    passes,
    scan_scores,
)

MU_NEAR = 0.05
"""Two needed μ this close around a grid value count as on the grid's threshold."""


def graspnet_mesh(path: str | Path, name: str | None = None) -> MeshObject:
    """The object of an OBJ file (optionally gzip-compressed, ``.obj.gz``) in its own frame."""
    p = input_file(path, "object file")
    data = read_bytes(p)
    if not data.startswith(b"\x1f\x8b"):
        return load_object(p, name=name)
    try:
        text = gzip.decompress(data)
    except (OSError, EOFError) as exc:
        raise InvalidGeometryError(f"{p}: not a readable gzip file ({exc})") from None
    stem = p.name[: -len(".gz")] if p.name.lower().endswith(".gz") else p.name + ".obj"
    with tempfile.TemporaryDirectory() as folder:
        plain = Path(folder) / stem
        plain.write_bytes(text)
        try:
            return load_object(plain, name=name or Path(stem).stem)
        except InvalidGeometryError as exc:
            raise InvalidGeometryError(str(exc).replace(str(plain), str(p))) from None


@dataclass(frozen=True, eq=False)
class MeshScores:
    """graspopt's exact-mesh scores of GraspNet grasps (see the module docstring).

    ``points`` and ``normals`` (inward) are NaN where a jaw met nothing; ``hit`` says where it
    met a triangle, ``facing`` where that triangle faces the jaw; ``mu_star`` is inf without a
    usable pair.
    """

    scores: FloatArray
    mu_star: FloatArray
    points: FloatArray
    normals: FloatArray
    hit: np.ndarray
    facing: np.ndarray


def grid_score(mu_star: FloatArray, mus: tuple[float, ...] = GRASPNET_MUS) -> FloatArray:
    """The smallest grid μ at least ``mu_star``, −1 past the largest (or for NaN / inf)."""
    grid = np.sort(np.array([round(m, 2) for m in mus]))
    out = np.full(len(mu_star), NO_SCORE)
    for mu in grid[::-1]:
        out = np.where(mu_star <= mu, mu, out)
    return out


def mesh_scores(
    obj: MeshObject,
    caster: RayCaster,
    graspnet: GraspNetScores,
    mus: tuple[float, ...] = GRASPNET_MUS,
) -> MeshScores:
    """The exact-mesh scores of the grasps GraspNet scored (same centres, axes and widths)."""
    instance(obj, MeshObject, "obj")
    instance(caster, RayCaster, "caster")
    instance(graspnet, GraspNetScores, "graspnet")
    mus = friction_grid(mus)
    g = graspnet.grasps
    n = len(g.widths)
    half = g.widths / 2
    origins = np.concatenate(
        [g.centers - half[:, None] * g.axes, g.centers + half[:, None] * g.axes]
    )
    directions = np.concatenate([g.axes, -g.axes])
    face, dist = caster.first_hits(origins, directions, np.concatenate([half, half]))
    hit = face >= 0
    points = np.full((2 * n, 3), np.nan)
    normals = np.full((2 * n, 3), np.nan)
    points[hit] = origins[hit] + dist[hit][:, None] * directions[hit]
    normals[hit] = -obj.face_normals[face[hit]]
    facing = hit & (np.einsum("ij,ij->i", np.nan_to_num(normals), directions) > 0)

    def pairs(a: np.ndarray) -> np.ndarray:
        return np.stack([a[:n], a[n:]], axis=1)

    points, normals, hit, facing = pairs(points), pairs(normals), pairs(hit), pairs(facing)
    usable = facing.all(axis=1)
    mu_star = np.full(n, np.inf)
    if usable.any():
        distinct = usable & ~np.all(points[:, 0] == points[:, 1], axis=1)
        mu_star[distinct] = antipodal_mu(points[distinct], normals[distinct])
    return MeshScores(grid_score(mu_star, mus), mu_star, points, normals, hit, facing)


def _score_of(points: FloatArray, outward: FloatArray, mus: tuple[float, ...]) -> FloatArray:
    """GraspNet's test and scan on given contacts (outward normals, as Dex-Net stores them)."""
    angles = antipodal_angles(points, outward)
    complete = np.all(np.isfinite(points), axis=(1, 2)) & np.all(np.isfinite(outward), axis=(1, 2))
    coincident = np.all(points[:, 0] == points[:, 1], axis=1)
    return scan_scores(passes(angles, coincident, mus) & complete[:, None], mus)


def audit_causes(
    graspnet: GraspNetScores, mesh: MeshScores, dx: float, mus: tuple[float, ...] = GRASPNET_MUS
) -> list[str]:
    """Per grasp, the cause ids (``a+b``) of a difference between the two scores ("" for none).

    A grasp differs when the scores differ or one model finds both contacts and the other not.
    """
    instance(graspnet, GraspNetScores, "graspnet")
    instance(mesh, MeshScores, "mesh")
    dx = real_number(dx, "dx", positive=True)
    mus = friction_grid(mus)
    sdf = graspnet.contacts
    out: list[str] = []
    swapped = _score_of(sdf.points, -mesh.normals, mus)
    for k in range(len(graspnet.scores)):
        same = graspnet.scores[k] == mesh.scores[k] and bool(sdf.both[k]) == bool(mesh.hit[k].all())
        out.append("" if same else _cause(k, graspnet, mesh, swapped, dx))
    return out


def _cause(
    k: int, graspnet: GraspNetScores, mesh: MeshScores, swapped: FloatArray, dx: float
) -> str:
    sdf = graspnet.contacts
    causes: list[str] = []
    for j in range(2):
        crossed = bool(np.isfinite(sdf.points[k, j, 0]))
        if mesh.hit[k, j] and not crossed:
            causes.append("graspnet_passed_through")
        elif mesh.hit[k, j] and not sdf.found[k, j]:
            causes.append("graspnet_off_surface")
        elif not mesh.hit[k, j] and sdf.found[k, j]:
            causes.append("graspnet_near_miss")
        elif mesh.hit[k, j] and np.linalg.norm(sdf.points[k, j] - mesh.points[k, j]) > dx:
            causes.append("graspnet_behind_surface")
        elif mesh.hit[k, j] and not mesh.facing[k, j]:
            causes.append("graspnet_unsigned_normal")
    if not causes:
        if swapped[k] == mesh.scores[k]:
            causes.append("graspnet_normal_estimate")
        else:
            causes.append("graspnet_contact_offset")
        if _on_threshold(float(graspnet.needed_mu[k]), float(mesh.mu_star[k])):
            causes.append("graspnet_mu_threshold")
    return "+".join(dict.fromkeys(causes))


def _on_threshold(a: float, b: float, mus: tuple[float, ...] = GRASPNET_MUS) -> bool:
    low, high = min(a, b), max(a, b)
    if not np.isfinite(high) or high - low > 2 * MU_NEAR:
        return False
    return any(low < m <= high and high - m <= MU_NEAR and m - low <= MU_NEAR for m in mus)


def mesh_caster(obj: MeshObject) -> RayCaster:
    """The ray caster of ``obj`` (Embree where installed)."""
    return RayCaster(obj.vertices, obj.faces)


__all__ = [
    "CAUSES",
    "MU_NEAR",
    "MeshScores",
    "audit_causes",
    "graspnet_mesh",
    "grid_score",
    "mesh_caster",
    "mesh_scores",
]
