r"""GraspIt!'s convention: ``QualEpsilon`` on an ``L1GWS`` or ``LInfGWS``.

Modelled from GraspIt!'s ``Contact`` (``src/contact/contact.cpp``: the contact frame,
``setUpFrictionEllipsoid``, ``wrenchFromFrictionEdge``), ``DynamicBody`` (``src/body.cpp``: the
default centre of gravity and ``maxRadius``) and ``src/gws.cpp`` / ``src/quality.cpp``
(graspit-simulator/graspit), and checked element by element against the wrenches GraspIt! built
on seeded grasps (``tests/test_conventions.py``):

wrench set
    per contact, 8 friction edges (``setUpFrictionEllipsoid`` with one latitude; other counts
    through the same routine) :math:`f_j = n + \mu(\cos\theta_j t_X + \sin\theta_j t_Y)` in the
    frame :math:`t_X = n \times \hat x` (:func:`~._frames.graspit_tangents`),
    :math:`\theta_j = 2\pi j/m`; torque :math:`(p - c) \times f / \rho_{\max}` about the centre
    of gravity c (default: the area-weighted centroid of the surface triangles,
    :func:`~._torque.surface_centroid`) with :math:`\rho_{\max}` = ``maxRadius``, the largest
    vertex distance from c. The L1 set is the hull of all contact wrenches (no origin), the L∞
    set the hull of the :math:`(m+1)^n` Minkowski sums, each contact's set including 0.
what it reports
    the smallest facet offset of qhull's hull when the origin is inside; −1 when a facet has the
    origin outside (not force closure) or when qhull fails on a lower-dimensional set (no
    hyperplanes: two contacts always); on a grasp whose origin lies on the hull's boundary
    (Q = 0), a tiny positive offset (1e-10) from rounding, which GraspIt! counts as force closure.
planar grasps
    ``points`` and ``normals`` of shape (n, 2): GraspIt!'s planar wrench space (fx, fy, tz) of
    the same spatial edges (:mod:`._graspit_planar`), with ``center`` the CoG's x and y and
    ``max_radius`` GraspIt!'s 3-D one (stated, or from the (k, 3) vertices and the 3-D CoG).
    Its planar L1 values are the Q of that set; its planar L∞ values are not: ``minkowskiSum``
    mis-packs the sums (cause ``graspit_planar_minkowski``, a bug of the tool), and
    :meth:`GraspItConvention.tool_number` is the nearest facet of the mis-packed hull, which
    GraspIt! prints.
accuracy
    qhull runs with ``C-0.0001``: facets whose centrums are within 1e-4 are pre-merged, and a
    merged facet keeps one of its hyperplanes, so the reported epsilon can be off by up to qhull's
    one-merge bound, 6 × 1e-4 in six dimensions, 3 × 1e-4 in the plane (absolute, in GraspIt!'s
    wrench units; 5e-5 to 1e-4 measured). A number within :func:`premerge_tol` of graspopt's
    counts as that error.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...errors import InvalidGraspError
from ...methods._result import QualityResult
from ._graspit_planar import MISPACKED, PLANAR_DIMS, mispacked_facet, planar_tool_grasp
from ._native import NativeConvention, flat, outside_of
from ._preset import Cause, Fit, GraspSpec, Tolerance, ToolGrasp, ToolNumber
from ._resolution import FieldReader, contact_arrays, faces_of, float_array, per_contact
from ._torque import max_radius, surface_centroid

QHULL_PREMERGE = 1e-4
"""GraspIt!'s qhull pre-merge centrum radius (option ``C-0.0001``)."""


def premerge_tol(wrench_dim: int) -> float:
    """How far GraspIt!'s epsilon may sit from the exact value because of pre-merging.

    That is qhull's own bound on a vertex's offset from a merged facet's hyperplane,
    ``qh.ONEmerge`` = dimension × centrum radius (``qh_detroundoff`` in qhull's ``geom2.c``;
    qhull prints it as ``_one-merge 0.0006`` for these options in six dimensions): 6e-4 for
    spatial grasps, 3e-4 for planar ones.
    """
    return wrench_dim * QHULL_PREMERGE


PREMERGE_TOL = premerge_tol(6)
"""The pre-merge bound in six dimensions, 6e-4 (:func:`premerge_tol`). Shifts of 5e-5 to 1e-4 are
measured on GraspIt!'s own code."""

ROUNDING = 1e-8
"""GraspIt!'s epsilon for a grasp whose origin lies on the hull's boundary is a rounding-size
offset (1e-11 to 1e-10 measured); up to this it counts as rounding, beyond as pre-merging."""

CAUSES = (
    Cause(
        "graspit_non_closure",
        "tool",
        "not force closure: GraspIt!'s QualEpsilon returns -1 when a hull facet has the origin "
        "outside (graspopt reports 0)",
    ),
    Cause(
        "graspit_flat_hull",
        "tool",
        "the wrench set spans fewer dimensions than wrench space (6, or 3 in the plane; e.g. "
        "two spatial contacts), qhull cannot build its hull, GraspIt! has no hyperplanes and "
        "returns -1",
    ),
    Cause(
        "graspit_boundary",
        "tool",
        "the origin lies on the boundary of the wrench set (Q = 0): GraspIt!'s nearest facet "
        "offset is a rounding-size positive number and it calls the grasp force closure",
    ),
    Cause(
        "graspit_qhull_premerge",
        "accuracy",
        "GraspIt!'s epsilon is within qhull's pre-merge error (C-0.0001: up to qhull's "
        "one-merge bound, 6e-4 in 6-D, 3e-4 in the plane) of the exact Q of the set it built "
        "(graspopt's value, which an independent hull confirms where it is small): the tool's "
        "number is off",
    ),
    Cause(
        MISPACKED,
        "bug",
        "GraspIt!'s minkowskiSum mis-packs planar wrenches (src/gws.cpp stores sum k's "
        "coordinate d at wrenchArray[k * 3 + d] with d its index among all six dimensions: the "
        "tz of sum k becomes the third coordinate of sum k + 1): its planar L-infinity value is "
        "the hull of the mis-packed points, reproduced here, not the Q of the Minkowski sum, "
        "which graspopt and an independent hull give",
    ),
)


def graspit_center(fields: Mapping[str, Any]) -> Any:
    """GraspIt!'s default centre of gravity from the mesh (``vertices`` and ``faces``).

    Without faces, the mesh is the surface of the vertices' convex hull, which is the mesh of a
    convex object.
    """
    from scipy.spatial import ConvexHull, QhullError

    vertices, faces = fields.get("vertices"), fields.get("faces")
    if vertices is None:
        raise InvalidGraspError(
            "GraspIt!'s centre of gravity: give center, or the mesh (vertices and faces) whose "
            "area-weighted surface centroid GraspIt! uses"
        )
    v = float_array(vertices, "vertices", ndim=2)
    if faces is None:
        try:
            faces = ConvexHull(v).simplices.tolist()
        except QhullError as exc:
            raise InvalidGraspError(
                f"the vertices span no solid to take a surface from: {exc}"
            ) from exc
    return surface_centroid(v, faces_of(faces))


def planar_torque_fields(reader: FieldReader) -> None:
    """GraspIt!'s CoG and maxRadius for a planar row, set on ``reader`` (in the row's plane).

    The CoG is the row's ``center`` — GraspIt!'s 3-D CoG, or its x and y — or, without one, the
    surface centroid of the 3-D mesh (:func:`graspit_center`); the spec keeps its x and y.
    maxRadius is GraspIt!'s, measured in 3-D: the row's ``max_radius``, else the largest distance
    from the 3-D CoG to the (k, 3) ``vertices``.
    """
    stated = reader.get("center", note=False)
    center3 = None
    if stated is None:
        center3 = graspit_center(reader.fields)
        reader.fill("center")
        center = center3[:2]
    else:
        center = float_array(stated, "center", ndim=1)
        if center.shape == (3,):
            center3, center = center, center[:2]
        elif center.shape != (2,):
            raise InvalidGraspError(
                "center: GraspIt!'s CoG (a 3-vector) or its x and y in the plane of a planar "
                f"row, got {center.tolist()}"
            )
    reader.fields["center"] = center
    if reader.has("max_radius") or reader.get("torque", "max_radius", note=False) != "max_radius":
        return
    vertices = reader.get("vertices", note=False)
    if vertices is None:
        raise InvalidGraspError(
            "a planar GraspIt! row needs max_radius, or the object's (k, 3) vertices: maxRadius "
            "is GraspIt!'s distance from its 3-D CoG to the farthest vertex"
        )
    v = float_array(vertices, "vertices", ndim=2)
    if v.shape[1] != 3:
        raise InvalidGraspError(
            "vertices: GraspIt!'s objects are solids, their maxRadius needs (k, 3) vertices; got "
            f"shape {v.shape} (or state max_radius)"
        )
    if center3 is None:
        raise InvalidGraspError(
            "a planar GraspIt! row with a 2-D center needs max_radius: maxRadius is measured "
            "from GraspIt!'s 3-D CoG (or give center as that 3-vector)"
        )
    reader.fields["max_radius"] = max_radius(v, center3)
    reader.fill("max_radius")


class GraspItConvention(NativeConvention):
    """GraspIt!'s epsilon quality (see the module docstring)."""

    name = "graspit"
    description = (
        "GraspIt!: inward normals, tangentX = n × x̂, 8 edges, torque ÷ maxRadius about the CoG "
        "(default: the mesh's surface centroid); −1 without force closure; planar rows: its "
        "(fx, fy, tz) space, L∞ mis-packed"
    )
    non_closure = -1.0
    causes = CAUSES
    hypothesis_kinds = (
        "tangent_frame",
        "edges",
        "torque_convention",
        "torque_center",
        "norm",
        "normals_flipped",
    )

    def resolve(self, fields: Mapping[str, Any]) -> GraspSpec:
        reader = FieldReader(fields)
        points, normals = contact_arrays(reader, "in")
        if points.shape[1] == 2:
            planar_torque_fields(reader)
        mu = per_contact(
            reader.require("mu", "each contact's friction (cof)"), points.shape[0], "mu"
        )
        if reader.get("contact", "hard", note=False) != "hard":
            raise InvalidGraspError(
                "the graspit preset models GraspIt!'s point contacts (hard) only"
            )
        return self._common(
            reader,
            points,
            normals,
            mu,
            default_frame="graspit",
            default_edges=8,
            default_torque="max_radius",
            default_center=graspit_center,
        )

    def build(self, spec: GraspSpec) -> ToolGrasp:
        if spec.dim == 2:
            return planar_tool_grasp(spec, self.name)
        return super().build(spec)

    def tool_number(self, tool: ToolGrasp, result: QualityResult) -> ToolNumber:
        if mispacked(tool):
            return mispacked_number(tool)
        if flat(tool, with_origin=tool.norm == "linf"):
            return ToolNumber(-1.0, "graspit_flat_hull")
        if result.force_closure:
            return ToolNumber(result.value, wrench_dim=tool.wrenches.shape[1])
        return ToolNumber(-1.0, "graspit_non_closure")

    def explain(
        self, reported: float, tool: ToolGrasp, result: QualityResult, tol: Tolerance
    ) -> list[Fit]:
        if mispacked(tool):
            return explain_mispacked(self, reported, tool, result, tol)
        p = tool.wrenches.shape[1]
        bound = premerge_tol(p)
        if tol.close(reported, -1.0):
            if not result.force_closure:
                flat_set = flat(tool, with_origin=tool.norm == "linf")
                return [Fit("graspit_flat_hull" if flat_set else "graspit_non_closure", -1.0)]
            small = result.value <= bound
            return [Fit("graspit_qhull_premerge", result.value)] if small else []
        if reported <= 0:
            return []
        if result.force_closure:
            fit = self.reproduces(reported, ToolNumber(result.value, wrench_dim=p), tol)
            return [Fit(fit, result.value)] if fit else []
        if reported <= bound:
            # L-infinity sets contain the origin: without closure it is on their boundary
            d = 0.0 if tool.norm == "linf" else outside_of(tool)
            if max(d, reported) <= ROUNDING:
                return [Fit("graspit_boundary", 0.0)]
            if d <= bound:
                return [Fit("graspit_qhull_premerge", 0.0)]  # (a merged facet across the origin)
        return []

    def reproduces(self, reported: float, number: ToolNumber, tol: Tolerance) -> str | None:
        value = number.value
        if tol.close(reported, value):
            return ""
        if number.rule not in ("quality", MISPACKED):
            return None  # (GraspIt!'s -1 is exact)
        bound = premerge_tol(number.wrench_dim or 6)
        if reported > 0 and value > 0 and abs(reported - value) <= bound:
            return "graspit_qhull_premerge"
        return None


def mispacked(tool: ToolGrasp) -> bool:
    """Whether GraspIt! mis-packs the tool's sums: a planar L∞ wrench space."""
    return tool.spec.dim == 2 and tool.norm == "linf"


def mispacked_number(tool: ToolGrasp) -> ToolNumber:
    """What GraspIt! prints for a planar L∞ grasp: the nearest facet of its mis-packed hull.

    The rule is ``graspit_planar_minkowski`` when GraspIt! sees force closure there; otherwise
    the value is −1 and the rule adds ``graspit_flat_hull`` or ``graspit_non_closure``.
    """
    q, flat_set = mispacked_facet(tool)
    if flat_set:
        return ToolNumber(-1.0, f"{MISPACKED}+graspit_flat_hull")
    if q > ROUNDING:
        return ToolNumber(q, MISPACKED, wrench_dim=len(PLANAR_DIMS))
    return ToolNumber(-1.0, f"{MISPACKED}+graspit_non_closure")


def explain_mispacked(
    preset: GraspItConvention,
    reported: float,
    tool: ToolGrasp,
    result: QualityResult,
    tol: Tolerance,
) -> list[Fit]:
    """The fits of a planar L∞ report: the mis-packed hull's number, or its −1 / boundary.

    The mis-packing is named only where it changed GraspIt!'s verdict or value: a −1 (or a
    rounding-size epsilon) for a grasp that is not force closure in either set is GraspIt!'s
    plain rule.
    """
    number = mispacked_number(tool)
    if number.rule == MISPACKED:
        fit = preset.reproduces(reported, number, tol)
        if fit is None:
            return []
        return [Fit(f"{MISPACKED}+{fit}" if fit else MISPACKED, number.value)]
    rule = number.rule.split("+")[1]
    if tol.close(reported, -1.0):
        cause, value = rule, -1.0
    elif 0 < reported <= ROUNDING and rule == "graspit_non_closure":
        cause, value = "graspit_boundary", 0.0  # (the origin, sum 0, on the mis-packed hull)
    else:
        return []
    return [Fit(f"{MISPACKED}+{cause}" if result.force_closure else cause, value)]


GRASPIT = GraspItConvention()

__all__ = [
    "CAUSES",
    "GRASPIT",
    "PREMERGE_TOL",
    "QHULL_PREMERGE",
    "GraspItConvention",
    "explain_mispacked",
    "graspit_center",
    "mispacked",
    "mispacked_number",
    "planar_torque_fields",
    "premerge_tol",
]
