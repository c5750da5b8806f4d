r"""Dex-Net's convention: ``PointGraspMetrics3D.grasp_quality`` with ``ferrari_canny_L1``.

Modelled from Dex-Net's ``Contact3D`` and ``PointGraspMetrics3D`` (BerkeleyAutomation/dex-net,
``src/dexnet/grasping/contacts.py`` and ``quality.py``) and checked element by element against
its grasp matrix on seeded grasps (``tests/test_conventions.py``):

wrench set
    per contact, ``num_cone_faces`` (default 8) edges :math:`n + \mu(\cos\theta_j t_1 +
    \sin\theta_j t_2)` in Dex-Net's tangent frame (:func:`~._frames.dexnet_tangents`), times the
    cosine factor :math:`c_i` of the closing direction (``in_direction``; 1 without one);
    torques :math:`(p - c) \times f` about ``mesh.center_of_mass`` times ``torque_scaling``
    (the configuration's, else :math:`1/\operatorname{median}` of the bounding box's upper corner).
    ``soft_fingers`` appends :math:`\pm(0,\ s\,\pi r^2 \mu c_i n_i)` per contact
    (``finger_radius`` r, default 0.005): pure torsion, with no normal force — not graspopt's
    ``contact="soft"``. Normals are stored outward (``normals_point`` defaults to ``out``).
what it reports
    0 when a contact slips (its closing direction outside the friction cone: the slip check of
    ``friction_cone``, with ``all_contacts_required``); 0 when qhull cannot build the hull (a
    lower-dimensional set, e.g. two hard contacts); Q when force closure; otherwise the distance
    :math:`d` from the origin to the hull of the wrenches when :math:`d \le`
    ``wrench_norm_thresh`` (1e-3, absolute) — a positive number for a grasp that is not force
    closure — and 0 beyond (or when its QP puts at most 5 weights above 1e-4 on the nearest
    face).
accuracy
    every distance is :math:`\sqrt{}` of a cvxopt QP's primal objective
    :math:`x^\top(G^\top G + 10^{-10} I)x` solved at cvxopt's default tolerances (``abstol``
    1e-7, ``reltol`` 1e-6, ``feastol`` 1e-7), so its square is within
    :math:`10^{-7} + 10^{-6} Q^2 + 10^{-10}` of :math:`Q^2`: 1e-10 relative for large Q, 5e-4 at
    Q ≈ 2e-4, several times too high at Q ≈ 3e-5.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ...errors import InvalidGraspError
from ...methods._result import QualityResult
from ._native import NativeConvention, flat, outside_of
from ._preset import Cause, Fit, GraspSpec, Tolerance, ToolGrasp, ToolNumber
from ._resolution import FieldReader, contact_arrays, float_array, per_contact
from ._torque import dexnet_torque_scaling

WRENCH_NORM_THRESH = 1e-3
"""Dex-Net's ``wrench_norm_thresh``: the origin counts as inside the hull up to this distance."""

WRENCH_REGULARIZER = 1e-10
"""Dex-Net's ``wrench_regularizer`` added to :math:`G^\\top G` in its QPs."""

DEFAULT_FINGER_RADIUS = 0.005
"""``finger_radius`` of Dex-Net's ``grasp_matrix`` when the configuration has none."""

CVXOPT_ABSTOL = 1e-7
"""cvxopt's default absolute tolerance on the duality gap (``solvers.options['abstol']``)."""

CVXOPT_RELTOL = 1e-6
"""cvxopt's default relative tolerance on the duality gap (``solvers.options['reltol']``)."""

ON_HULL = 1e-12
"""An outside distance this small is the origin on the hull's boundary (rounding of the QP)."""

QP_RULES = ("quality", "dexnet_outside_distance")
"""The rules whose number Dex-Net computes with cvxopt (and so to cvxopt's accuracy)."""

CAUSES = (
    Cause(
        "dexnet_slip",
        "tool",
        "a closing direction lies outside its contact's friction cone: Dex-Net's slip check "
        "(Contact3D.friction_cone) fails and grasp_quality returns 0",
    ),
    Cause(
        "dexnet_outside_distance",
        "tool",
        "not force closure, but the origin is outside the hull by less than wrench_norm_thresh "
        "(1e-3): Dex-Net reports that distance as a positive Q",
    ),
    Cause(
        "dexnet_qp_accuracy",
        "accuracy",
        "Dex-Net's value is within cvxopt's default accuracy (squared value within "
        "1e-7 + 1e-6 Q^2 + 1e-10 of Q^2) of graspopt's, which an independent hull confirms: "
        "the tool's number is off, not graspopt's",
    ),
)


def bounding_box_max(spec_fields: Mapping[str, Any]) -> Any:
    """The bounding box's upper corner: stated, or from the vertices."""
    corner = spec_fields.get("bounding_box_max")
    if corner is not None:
        return float_array(corner, "bounding_box_max", ndim=1)
    vertices = spec_fields.get("vertices")
    if vertices is not None:
        return np.max(float_array(vertices, "vertices", ndim=2), axis=0)
    return None


class DexNetConvention(NativeConvention):
    """Dex-Net's ``ferrari_canny_L1`` (see the module docstring)."""

    name = "dexnet"
    description = (
        "Dex-Net: outward normals, its 1,000-angle tangent frame, cosine-weighted edges and the "
        "slip check from in_direction, torque × torque_scaling, soft-finger torsion wrenches; 0 "
        "without force closure, the outside distance below 1e-3"
    )
    non_closure = 0.0
    causes = CAUSES
    hypothesis_kinds = (
        "dexnet_soft_fingers",
        "tangent_frame",
        "edges",
        "torque_convention",
        "closing_direction_unused",
        "parallel_jaw_axis",
        "cosine_weighting",
        "torque_center",
        "normals_flipped",
    )

    def resolve(self, fields: Mapping[str, Any]) -> GraspSpec:
        reader = FieldReader(fields)
        points, normals = contact_arrays(reader, "out")
        if points.shape[1] != 3:
            raise InvalidGraspError("Dex-Net's grasps are spatial: points must have shape (n, 3)")
        mu = per_contact(reader.require("mu", "Dex-Net's friction_coef"), points.shape[0], "mu")
        if reader.get("contact", "hard", note=False) != "hard":
            raise InvalidGraspError(
                "Dex-Net's contacts are hard point contacts; its soft-finger model is "
                "soft_fingers: true (with finger_radius), not contact: soft"
            )
        norm = str(reader.get("norm", "l1", note=False)).strip().lower()
        if norm not in ("l1", "l1 norm"):
            raise InvalidGraspError(
                f"Dex-Net computes ferrari_canny_L1 only (norm l1), not {norm!r}"
            )
        if not reader.has("torque_scaling") and reader.get("torque", "scaling") == "scaling":
            corner = bounding_box_max(reader.fields)
            if corner is None:
                raise InvalidGraspError(
                    "Dex-Net's torque_scaling is missing, and its fallback 1 / median(bounding "
                    "box max) needs bounding_box_max or the object's vertices"
                )
            reader.fields["torque_scaling"] = dexnet_torque_scaling(corner)
            reader.fill("torque_scaling")
        reader.require("center", "Dex-Net's torques are about mesh.center_of_mass")
        spec = self._common(
            reader,
            points,
            normals,
            mu,
            default_frame="dexnet",
            default_edges=8,
            default_torque="scaling",
            default_cosine=True,
            default_slip=True,
        )
        if spec.soft_fingers and spec.finger_radius is None:
            spec = spec.changed(
                finger_radius=DEFAULT_FINGER_RADIUS, filled=(*spec.filled, "finger_radius")
            )
        if spec.wrench_norm_thresh is None:
            spec = spec.changed(
                wrench_norm_thresh=WRENCH_NORM_THRESH, filled=(*spec.filled, "wrench_norm_thresh")
            )
        return spec

    def tool_number(self, tool: ToolGrasp, result: QualityResult) -> ToolNumber:
        if np.any(tool.slipping):
            return ToolNumber(0.0, "dexnet_slip")
        if flat(tool, with_origin=False):
            return ToolNumber(0.0, "dexnet_flat_hull")
        if result.force_closure:
            return ToolNumber(result.value)
        d = outside_of(tool)
        if d <= ON_HULL:
            return ToolNumber(0.0)  # (the origin on the hull's boundary: the nearest facet at 0)
        if d <= (tool.spec.wrench_norm_thresh or WRENCH_NORM_THRESH):
            return ToolNumber(d, "dexnet_outside_distance")
        return ToolNumber(0.0, "non_closure")

    def explain(
        self, reported: float, tool: ToolGrasp, result: QualityResult, tol: Tolerance
    ) -> list[Fit]:
        if np.any(tool.slipping):
            return [Fit("dexnet_slip", 0.0)] if tol.close(reported, 0.0) else []
        if reported < 0 or flat(tool, with_origin=False):
            return []
        number = self.tool_number(tool, result)
        if reported == 0:
            # (a force-closure Q its QPs cannot tell from 0: the boundary check returns 0)
            fit = self.reproduces(reported, number, tol) if number.rule == "quality" else None
            return [Fit(fit, number.value)] if fit else []
        if number.rule == "dexnet_outside_distance" or (
            number.rule == "non_closure" and self._near_threshold(tool, tol)
        ):
            d = outside_of(tool)
            fit = self.reproduces(reported, ToolNumber(d, "dexnet_outside_distance"), tol)
            if fit is not None:
                return [Fit("dexnet_outside_distance" + (f"+{fit}" if fit else ""), d)]
            return []
        fit = self.reproduces(reported, number, tol)
        return [Fit(fit, number.value)] if fit else []

    def _near_threshold(self, tool: ToolGrasp, tol: Tolerance) -> bool:
        """Whether cvxopt's own measurement of the outside distance may fall below the threshold."""
        thresh = tool.spec.wrench_norm_thresh or WRENCH_NORM_THRESH
        return self.reproduces(outside_of(tool), ToolNumber(thresh), tol) is not None

    def reproduces(self, reported: float, number: ToolNumber, tol: Tolerance) -> str | None:
        value = number.value
        if tol.close(reported, value):
            return ""
        if number.rule not in QP_RULES:
            return None  # (a 0 of the slip check or of a failed hull is exact)
        allowance = CVXOPT_ABSTOL + CVXOPT_RELTOL * value**2 + WRENCH_REGULARIZER
        if reported >= 0 and value >= 0 and abs(reported**2 - value**2) <= allowance:
            return "dexnet_qp_accuracy"
        return None


DEXNET = DexNetConvention()

__all__ = [
    "CAUSES",
    "CVXOPT_ABSTOL",
    "CVXOPT_RELTOL",
    "DEFAULT_FINGER_RADIUS",
    "DEXNET",
    "WRENCH_NORM_THRESH",
    "WRENCH_REGULARIZER",
    "DexNetConvention",
]
