r"""graspopt's own convention, the default preset for a row of unknown or no ``source``.

The row is a graspopt grasp: the fields of :meth:`graspopt.Grasp.to_dict` (``points``,
``normals``, ``mu`` (default 0.5), ``contact``, ``cone``, ``edges``, ``lam``, ``center``,
``torsion``, ``tangent``) plus ``normals_point`` — so a file written by
:func:`graspopt.io.write_grasps` gives the same :class:`~graspopt.Grasp` here — and any of the
convention fields (``torque``, ``torque_scaling``, ``max_radius``, ``vertices``, ``frame``,
``cosine_weighted``, ``cosine``, ``approach``, ...) a row states. Without force closure it
reports 0. Numbers from a tool this module does not model are explained by the generic causes
below and by the convention hypotheses of :mod:`graspopt.research.validation._hypotheses`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ...core._contacts import CONE_MODELS, CONTACT_MODELS
from ...core._grasp import characteristic_length, torque_weight
from ...errors import InvalidGraspError
from ...methods._result import QualityResult
from ._assembly import assemble_tool_grasp
from ._frames import FRAME_RULES
from ._point_sets import affine_dimension, outside_distance
from ._preset import Cause, Convention, Fit, GraspSpec, Tolerance, ToolGrasp
from ._resolution import (
    NORM_ALIASES,
    FieldReader,
    contact_arrays,
    contact_rows,
    flag,
    float_array,
    integer,
    number,
    option,
    per_contact,
)
from ._torque import TORQUE_CONVENTIONS, max_radius, surface_centroid, torque_lambda

GENERIC_CAUSES = (
    Cause(
        "non_closure_minus_one",
        "generic",
        "not force closure: the tool reports −1 where graspopt reports 0 (a sign convention)",
    ),
    Cause(
        "signed_facet_distance",
        "generic",
        "not force closure: the tool reports the signed distance to the nearest facet plane of "
        "its hull (negative: the origin is outside); graspopt reports 0",
    ),
    Cause(
        "boundary_rounding",
        "generic",
        "the origin lies on the boundary of the wrench set (Q = 0); the tool's rounding left a "
        "tiny positive number",
    ),
)


def torque_fields(reader: FieldReader, spec_torque: str | None) -> dict[str, Any]:
    """``torque``, ``lam``, ``torque_scaling`` and ``max_radius`` of a spec, from the row.

    The torque kind is ``spec_torque`` when the row states none.
    """
    torque = reader.get("torque", spec_torque)
    lam_value = reader.get("lam")
    if torque is None:
        torque = "lambda" if lam_value is not None else "none"
    torque = option(torque, "torque", TORQUE_CONVENTIONS)
    scaling = reader.get("torque_scaling")
    scaling = None if scaling is None else number(scaling, "torque_scaling", positive=True)
    radius = reader.get("max_radius")
    radius = None if radius is None else number(radius, "max_radius", positive=True)
    if torque == "lambda":
        lam: float | str = 1.0 if lam_value is None else lam_value
    else:
        lam = 0.0
    return {"torque": torque, "lam": lam, "torque_scaling": scaling, "max_radius": radius}


def mesh_fields(reader: FieldReader) -> dict[str, Any]:
    from ._resolution import faces_of

    vertices = reader.get("vertices")
    faces = reader.get("faces")
    return {
        "vertices": None if vertices is None else float_array(vertices, "vertices", ndim=2),
        "faces": None if faces is None else faces_of(faces),
    }


def closing_fields(reader: FieldReader, n: int, dim: int, default_cosine: bool) -> dict[str, Any]:
    approach = reader.get("approach")
    approach = None if approach is None else contact_rows(approach, n, dim, "approach")
    cosine = reader.get("cosine")
    cosine = None if cosine is None else per_contact(cosine, n, "cosine")
    stated = reader.get("cosine_weighted")
    if stated is None:
        weighted = cosine is not None or (default_cosine and approach is not None)
        if weighted:
            reader.fill("cosine_weighted")
    else:
        weighted = flag(stated, "cosine_weighted")
    return {"approach": approach, "cosine": cosine, "cosine_weighted": weighted}


def finish_torque(spec_fields: dict[str, Any], center: Any) -> None:
    """Turn the torque fields into λ (maxRadius from the vertices when it is not given)."""
    torque = spec_fields["torque"]
    if torque == "max_radius" and spec_fields["max_radius"] is None:
        if spec_fields["vertices"] is None:
            raise InvalidGraspError(
                "torque 'max_radius' (GraspIt!) needs max_radius, or the object's vertices"
            )
        spec_fields["max_radius"] = max_radius(
            spec_fields["vertices"], np.zeros(3) if center is None else center
        )
        spec_fields["filled"] = (*spec_fields.get("filled", ()), "max_radius")
    if torque == "lambda" and isinstance(spec_fields["lam"], str):
        if spec_fields["lam"].strip().lower() != "auto":
            raise InvalidGraspError(f"lam: a number >= 0 or 'auto', got {spec_fields['lam']!r}")
        spec_fields["lam"] = torque_weight(characteristic_length(spec_fields["points"], center))
    elif torque == "lambda":
        spec_fields["lam"] = number(spec_fields["lam"], "lam")
        if spec_fields["lam"] < 0:
            raise InvalidGraspError(f"lam must be >= 0, got {spec_fields['lam']}")
    else:
        spec_fields["lam"] = torque_lambda(
            torque,
            torque_scaling=spec_fields["torque_scaling"],
            max_radius=spec_fields["max_radius"],
        )


class NativeConvention(Convention):
    """graspopt's own convention (see the module docstring)."""

    name = "graspopt"
    description = (
        "graspopt: a Grasp's own fields (torque × √lam, the stated frame and edges); 0 without "
        "force closure"
    )
    non_closure = 0.0
    causes: tuple[Cause, ...] = GENERIC_CAUSES
    hypothesis_kinds: tuple[str, ...] = (
        "torque_convention",
        "edges",
        "tangent_frame",
        "cosine_weighting",
        "norm",
        "torque_center",
        "normals_flipped",
        "linf_without_zero",
    )

    def resolve(self, fields: Mapping[str, Any]) -> GraspSpec:
        reader = FieldReader(fields)
        points, normals = contact_arrays(reader, "in")
        mu = per_contact(reader.get("mu", 0.5), points.shape[0], "mu")
        spec = self._common(reader, points, normals, mu, default_frame="graspopt")
        return spec

    def _common(
        self,
        reader: FieldReader,
        points: Any,
        normals: Any,
        mu: Any,
        *,
        default_frame: str,
        default_edges: int | None = None,
        default_torque: str | None = None,
        default_cosine: bool = False,
        default_slip: bool = False,
        default_center: Any = None,
    ) -> GraspSpec:
        n, dim = points.shape
        norm = option(reader.get("norm", "l1"), "norm", ("l1", "linf"), NORM_ALIASES)
        edges = integer(reader.get("edges", default_edges or 8), "edges")
        contact = option(reader.get("contact", "hard", note=False), "contact", CONTACT_MODELS)
        cone = option(reader.get("cone", "pyramid", note=False), "cone", CONE_MODELS)
        torsion = reader.get("torsion")
        torsion = None if torsion is None else per_contact(torsion, n, "torsion")
        tangent = reader.get("tangent")
        tangent = None if tangent is None else contact_rows(tangent, n, 3, "tangent")
        frame = option(reader.get("frame", default_frame), "frame", FRAME_RULES)
        spec_fields: dict[str, Any] = {
            **torque_fields(reader, default_torque),
            **mesh_fields(reader),
            **closing_fields(reader, n, dim, default_cosine),
        }
        center = reader.get("center")
        if center is None and default_center is not None:
            center = default_center(spec_fields)
            reader.fill("center")
        center = None if center is None else float_array(center, "center", ndim=1)
        if center is not None and center.shape != (dim,):
            raise InvalidGraspError(f"center: a {dim}-vector, got {center.tolist()}")
        slip = reader.get("slip_check")
        slip_check = (
            flag(slip, "slip_check")
            if slip is not None
            else (default_slip and spec_fields["approach"] is not None)
        )
        if slip is None and slip_check:
            reader.fill("slip_check")
        soft = flag(reader.get("soft_fingers", False, note=False), "soft_fingers")
        radius = reader.get("finger_radius")
        radius = None if radius is None else number(radius, "finger_radius", positive=True)
        thresh = reader.get("wrench_norm_thresh")
        thresh = None if thresh is None else number(thresh, "wrench_norm_thresh", positive=True)
        spec_fields["filled"] = ()
        spec_fields["points"] = points
        finish_torque(spec_fields, center)
        spec_fields.pop("points")
        lam = spec_fields.pop("lam")
        filled = (*reader.filled, *spec_fields.pop("filled"))
        return GraspSpec(
            points=points,
            normals=normals,
            mu=mu,
            norm=norm,
            edges=edges,
            contact=contact,
            cone=cone,
            torsion=torsion,
            lam=lam,
            center=center,
            frame=frame,
            tangent=tangent,
            slip_check=slip_check,
            soft_fingers=soft,
            finger_radius=radius,
            wrench_norm_thresh=thresh,
            source=str(reader.get("source") or ""),
            filled=tuple(dict.fromkeys(filled)),
            **spec_fields,
        )

    def build(self, spec: GraspSpec) -> ToolGrasp:
        if spec.soft_fingers and spec.finger_radius is None:
            spec = spec.changed(finger_radius=0.005)
        return assemble_tool_grasp(spec, self.name)

    def explain(
        self, reported: float, tool: ToolGrasp, result: QualityResult, tol: Tolerance
    ) -> list[Fit]:
        if result.force_closure:
            return []
        if tol.close(reported, -1.0):
            return [Fit("non_closure_minus_one", -1.0)]
        if 0 < reported <= max(tol.atol, 1e-8):
            return [Fit("boundary_rounding", 0.0)]
        if reported < 0 and tool.hull_size() <= 3000 and not tool.is_finite_set:
            from ...methods._hull import nearest_facet

            points = tool.hull_points(with_origin=False)
            if affine_dimension(points) == points.shape[1]:
                signed, _, _ = nearest_facet(points)
                if tol.close(reported, signed):
                    return [Fit("signed_facet_distance", signed)]
        return []


def outside_of(tool: ToolGrasp, *, with_origin: bool = False) -> float:
    """The distance from the origin to the tool's hull (cached; L1 point list)."""
    return float(
        tool.cached(
            f"outside{with_origin}",
            lambda: outside_distance(tool.hull_points(with_origin=with_origin))[0],
        )
    )


def flat(tool: ToolGrasp, *, with_origin: bool) -> bool:
    """Whether the tool's hull points span fewer dimensions than wrench space (cached)."""

    def compute() -> bool:
        points = (
            tool.wrenches
            if not with_origin
            else np.vstack([np.zeros((1, tool.wrenches.shape[1])), tool.wrenches])
        )
        return affine_dimension(points) < points.shape[1]

    return bool(tool.cached(f"flat{with_origin}", compute))


NATIVE = NativeConvention()

__all__ = ["GENERIC_CAUSES", "NATIVE", "NativeConvention", "flat", "outside_of", "surface_centroid"]
