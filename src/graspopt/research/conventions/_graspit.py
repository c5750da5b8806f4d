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
accuracy
    qhull runs with ``C-0.0001``: facets whose centrums are within 1e-4 are pre-merged, and a
    merged facet keeps one of its hyperplanes, so the reported epsilon can be off by up to qhull's
    one-merge bound, 6 × 1e-4 in six dimensions (absolute, in GraspIt!'s wrench units; 5e-5 to
    1e-4 measured). A number within :data:`PREMERGE_TOL` of graspopt's counts as that error.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...errors import InvalidGraspError
from ...methods._result import QualityResult
from ._native import NativeConvention, flat, outside_of
from ._preset import Cause, Fit, GraspSpec, Tolerance, ToolGrasp, ToolNumber
from ._resolution import FieldReader, contact_arrays, faces_of, float_array, per_contact
from ._torque import surface_centroid

QHULL_PREMERGE = 1e-4
"""GraspIt!'s qhull pre-merge centrum radius (option ``C-0.0001``)."""

PREMERGE_TOL = 6 * QHULL_PREMERGE
"""How far GraspIt!'s epsilon may sit from the exact value because of pre-merging: qhull's own
bound on a vertex's offset from a merged facet's hyperplane, ``qh.ONEmerge`` = dimension ×
centrum radius = 6e-4 in wrench space (``qh_detroundoff`` in qhull's ``geom2.c``; qhull prints
it as ``_one-merge 0.0006`` for these options). Shifts of 5e-5 to 1e-4 are measured on
GraspIt!'s own code."""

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
        "the wrench set spans fewer than 6 dimensions (e.g. two contacts), qhull cannot build "
        "its hull, GraspIt! has no hyperplanes and returns -1",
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
        "GraspIt!'s epsilon is within qhull's pre-merge error (C-0.0001: up to 6e-4, qhull's "
        "one-merge bound in 6-D) of graspopt's value, which an independent hull confirms where "
        "it is small: the tool's number is off",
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


class GraspItConvention(NativeConvention):
    """GraspIt!'s epsilon quality (see the module docstring)."""

    name = "graspit"
    description = (
        "GraspIt!: inward normals, tangentX = n × x̂, 8 edges, torque ÷ maxRadius about the CoG "
        "(default: the mesh's surface centroid); −1 without force closure"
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
        if points.shape[1] != 3:
            raise InvalidGraspError("GraspIt!'s grasps are spatial: points must have shape (n, 3)")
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

    def tool_number(self, tool: ToolGrasp, result: QualityResult) -> ToolNumber:
        if flat(tool, with_origin=tool.norm == "linf"):
            return ToolNumber(-1.0, "graspit_flat_hull")
        if result.force_closure:
            return ToolNumber(result.value)
        return ToolNumber(-1.0, "graspit_non_closure")

    def explain(
        self, reported: float, tool: ToolGrasp, result: QualityResult, tol: Tolerance
    ) -> list[Fit]:
        if tol.close(reported, -1.0):
            if not result.force_closure:
                flat_set = flat(tool, with_origin=tool.norm == "linf")
                return [Fit("graspit_flat_hull" if flat_set else "graspit_non_closure", -1.0)]
            small = result.value <= PREMERGE_TOL
            return [Fit("graspit_qhull_premerge", result.value)] if small else []
        if reported <= 0:
            return []
        if result.force_closure:
            fit = self.reproduces(reported, ToolNumber(result.value), tol)
            return [Fit(fit, result.value)] if fit else []
        if reported <= PREMERGE_TOL:
            # L-infinity sets contain the origin: without closure it is on their boundary
            d = 0.0 if tool.norm == "linf" else outside_of(tool)
            if max(d, reported) <= ROUNDING:
                return [Fit("graspit_boundary", 0.0)]
            if d <= PREMERGE_TOL:
                return [Fit("graspit_qhull_premerge", 0.0)]  # (a merged facet across the origin)
        return []

    def reproduces(self, reported: float, number: ToolNumber, tol: Tolerance) -> str | None:
        value = number.value
        if tol.close(reported, value):
            return ""
        if number.rule != "quality":
            return None  # (GraspIt!'s -1 is exact)
        if reported > 0 and value > 0 and abs(reported - value) <= PREMERGE_TOL:
            return "graspit_qhull_premerge"
        return None


GRASPIT = GraspItConvention()

__all__ = [
    "CAUSES",
    "GRASPIT",
    "PREMERGE_TOL",
    "QHULL_PREMERGE",
    "GraspItConvention",
    "graspit_center",
]
