r"""GraspIt!'s planar wrench spaces: ``Grasp::update(dims)`` with fx, fy and tz.

GraspIt!'s ``L1GWS::build`` and ``LInfGWS::build`` (``src/gws.cpp``, graspit-simulator/graspit
at ``83a6d4c``) take ``useDimensions``, six flags over (fx, fy, fz, tx, ty, tz); a plugin that
calls ``Grasp::update({1, 1, 0, 0, 0, 1})`` gets a planar wrench space (the GUI always builds
all six). A planar row — ``points`` and ``normals`` of shape (n, 2) — is such a grasp: contacts
in a plane of the object's frame, normals in that plane, coordinates the frame's x and y.

wrench list
    GraspIt!'s contacts stay spatial: each has its friction edges
    :math:`n + \mu(\cos\theta_j t_X + \sin\theta_j t_Y)` in its own frame (:mod:`._graspit`), and
    the planar space reads :math:`(f_x, f_y, \tau_z/\rho_{\max})` of them (:data:`PLANAR_DIMS`).
    In the plane an edge is :math:`n + \mu s_j t`, :math:`t = (-n_y, n_x)`, with
    :math:`s_j = \cos\theta_j (t_X \cdot t) + \sin\theta_j (t_Y \cdot t)`: the edges of one
    contact lie on the segment :math:`n + \mu [\min_j s_j, \max_j s_j]\, t`, the planar cone of
    friction :math:`\mu \max_j s_j` when the extremes are opposite — always for an even edge count
    (μ itself for 8), and for GraspIt!'s frame :math:`t_X = n \times \hat x = \pm\hat z` whatever
    the count. An odd count on a normal along :math:`\pm\hat x` (there :math:`t_X` lies in the
    plane) gives a lopsided segment that no planar :class:`~graspopt.Grasp` describes; it is
    refused.
L1
    ``L1GWS::build`` packs the used dimensions tightly (``*p++``): its planar values are the Q of
    this set.
L∞
    ``minkowskiSum`` enumerates the :math:`N = \prod_i (m_i + 1)` sums depth first (contact 0
    outermost; each contact first without a contribution, then edge by edge) and stores sum k as
    ``wrenchArray[k * nd + d]``, with ``nd`` = 3 the number of dimensions used but ``d`` the
    index among all six. So fx and fy of sum k land in slots 3k and 3k + 1 and its tz (d = 5) in
    slot 3k + 5 = 3(k + 1) + 2, the third coordinate of sum k + 1; qhull reads the N points

    .. math:: P_k = (f_x^{(k)},\ f_y^{(k)},\ \tau_z^{(k-1)}), \qquad P_0 = (0, 0, u),

    where u is a slot nothing writes and the last sum's tz falls past the points qhull reads
    (the array has room for 6N values). GraspIt!'s planar L∞ value is the nearest facet of the
    hull of these points, not of the Minkowski sum: :func:`mispacked_points`,
    :func:`mispacked_facet`. u is whatever the ``new coordT[]`` block held; it is modelled as 0
    (:data:`UNWRITTEN`): a fresh heap or ``mmap`` block is zeroed, and the word a recycled glibc
    block keeps there is 0 or a heap pointer, which as a double is a subnormal (about 1e-310).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...core._arrays import FloatArray
from ...core._grasp import Grasp
from ...errors import InvalidGraspError, ProblemTooLargeError
from ...methods._hull import nearest_facet, prune_to_vertices
from ._assembly import assemble_tool_grasp, spec_cosines
from ._closing import COSINE_ZERO
from ._preset import GraspSpec, ToolGrasp

PLANAR_DIMS = (0, 1, 5)
"""The dimensions of GraspIt!'s planar wrench space among (fx, fy, fz, tx, ty, tz):
``useDimensions = {1, 1, 0, 0, 0, 1}``."""

UNWRITTEN = 0.0
"""The value modelled for the slot ``minkowskiSum`` never writes (see the module docstring)."""

MISPACKED = "graspit_planar_minkowski"
"""The cause id (and tool-number rule) of GraspIt!'s mis-packed planar L∞ sums."""

MISPACKED_POINT_LIMIT = 1_000_000
"""Largest mis-packed sum modelled: qhull builds a 3-D hull of a million points in about a
second; past it the model refuses rather than run for minutes."""

SYMMETRY_RTOL = 1e-12
"""An edge segment counts as symmetric about the normal when its extremes cancel to this."""


def embedded(spec: GraspSpec) -> GraspSpec:
    """The planar spec as GraspIt!'s spatial grasp: every point and vector at z = 0."""

    def lift(rows: FloatArray | None) -> FloatArray | None:
        if rows is None:
            return None
        flat = np.atleast_2d(rows)
        out = np.hstack([flat, np.zeros((flat.shape[0], 1))])
        return out if np.ndim(rows) == 2 else out[0]

    return spec.changed(
        points=lift(spec.points),
        normals=lift(spec.normals),
        center=lift(spec.center),
        approach=lift(spec.approach),
    )


def planar_friction(spec: GraspSpec, forces: FloatArray, cosines: FloatArray) -> FloatArray:
    r"""Each contact's planar friction :math:`\mu \max_j s_j`, from its edges' in-plane forces.

    ``forces`` are the edges' :math:`(f_x, f_y)`, shape (n, m, 2), scaled by the contacts'
    ``cosines`` (rows of a contact whose factor is 0 are not read).
    """
    unit = spec.normals / np.linalg.norm(spec.normals, axis=1, keepdims=True)
    tangent = np.stack([-unit[:, 1], unit[:, 0]], axis=1)
    scale = np.where(cosines > COSINE_ZERO, cosines, 1.0)[:, None]
    s = np.einsum("imk,ik->im", forces, tangent) / scale  # mu * s_j per edge
    high, low = s.max(axis=1), s.min(axis=1)
    lopsided = np.abs(high + low) > SYMMETRY_RTOL * np.maximum(1.0, high - low)
    lopsided &= cosines > COSINE_ZERO
    if np.any(lopsided):
        k = int(np.flatnonzero(lopsided)[0])
        raise InvalidGraspError(
            f"contact {k}: GraspIt!'s {spec.edges} friction edges project onto the plane as "
            f"n + [{low[k]:.6g}, {high[k]:.6g}] t, a cone not symmetric about the normal (an odd "
            "edge count with tangentX in the plane); planar grasps are modelled for symmetric "
            "projections only (an even edge count, or a normal off the x-axis)"
        )
    return np.asarray(np.maximum(high, 0.0))


def planar_tool_grasp(spec: GraspSpec, convention: str) -> ToolGrasp:
    """GraspIt!'s planar wrench set of a planar spec (see the module docstring)."""
    if spec.soft_fingers:
        raise InvalidGraspError(
            "Dex-Net's soft-finger torsion is about the normal, which lies in the plane: it has "
            "no planar part; soft_fingers is not modelled for planar rows"
        )
    if spec.cone != "pyramid":
        raise InvalidGraspError(
            "GraspIt!'s planar wrench space is built from its friction edges: cone "
            f"{spec.cone!r} is not modelled for planar rows"
        )
    spatial = assemble_tool_grasp(embedded(spec), convention)
    n, cos = spec.n_contacts, spec_cosines(spec)
    forces = spatial.wrenches[:, :2].reshape(n, -1, 2)
    mu = planar_friction(spec, forces, cos)
    keep = cos > COSINE_ZERO
    grasp = None
    if np.any(keep):
        grasp = Grasp(
            spec.points[keep],
            spec.normals[keep],
            mu[keep],
            contact=spec.contact,
            edges=spec.edges,
            lam=spec.lam,
            center=spec.center,
        )
    return ToolGrasp(
        convention=convention,
        spec=spec,
        grasp=grasp,
        force_set=spatial.force_set,
        wrenches=spatial.wrenches[:, list(PLANAR_DIMS)],
        contact_of=spatial.contact_of,
        free=spatial.free,
        slipping=spatial.slipping,
        notes=("GraspIt!'s planar dims (fx, fy, tz) of its spatial friction edges",),
    )


def mispacked_points(sums: FloatArray, dims: Sequence[int] = PLANAR_DIMS) -> FloatArray:
    """The points qhull reads from ``minkowskiSum``'s array, shape (N, len(dims)).

    ``sums`` are the Minkowski sums in GraspIt!'s order, their columns the used ``dims`` (indices
    among the six). Sum k's coordinate d goes to slot ``k * len(dims) + d``, in GraspIt!'s write
    order (a later write wins); the array has room for 6N values, qhull reads the first
    ``N * len(dims)``, and a slot nothing writes holds :data:`UNWRITTEN`.
    """
    total, nd = sums.shape[0], len(dims)
    slots = (np.arange(total)[:, None] * nd + np.asarray(dims)[None, :]).reshape(-1)
    values = sums.reshape(-1)
    array = np.full(6 * total, UNWRITTEN)
    _, last = np.unique(slots[::-1], return_index=True)
    written = slots.size - 1 - last  # the last write of each slot
    array[slots[written]] = values[written]
    return array[: total * nd].reshape(total, nd)


def mispacked_facet(tool: ToolGrasp) -> tuple[float, bool]:
    """The signed distance from the origin to the nearest facet of the mis-packed hull (cached).

    Returns ``(q, flat)``: ``q > 0`` when the origin is strictly inside the hull qhull builds from
    :func:`mispacked_points` of the tool's L∞ sums, and ``flat`` when the points span fewer than
    three dimensions (qhull then fails and GraspIt! has no hyperplanes).
    """
    size = tool.hull_size()
    if size > MISPACKED_POINT_LIMIT:
        raise ProblemTooLargeError(
            f"GraspIt!'s planar L-infinity sum has {size:,} points, more than "
            f"MISPACKED_POINT_LIMIT = {MISPACKED_POINT_LIMIT:,}"
        )

    def compute() -> tuple[float, bool]:
        # (pruned to the hull's vertices first: edges that coincide, as without friction, make
        # large clusters of equal sums, whose pairwise merging would take memory quadratic in them)
        points = prune_to_vertices(mispacked_points(tool.hull_points(with_origin=True)))
        q, _, info = nearest_facet(points)
        return q, bool(info.get("degenerate", False))

    facet: tuple[float, bool] = tool.cached("mispacked", compute)
    return facet


__all__ = [
    "MISPACKED",
    "MISPACKED_POINT_LIMIT",
    "PLANAR_DIMS",
    "UNWRITTEN",
    "embedded",
    "mispacked_facet",
    "mispacked_points",
    "planar_friction",
    "planar_tool_grasp",
]
