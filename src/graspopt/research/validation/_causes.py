"""The stable ``cause`` ids of a validation report, with what each means.

A row's ``cause`` is one id, ``a+b`` when a documented pair together reproduces the report (a
convention hypothesis with a tool rule, or with the tool's accuracy), or ``a|b`` when several
explanations fit equally (the report then says so rather than pick one). The ids:

======================================  ==========  ===========================================
id                                      kind        meaning
======================================  ==========  ===========================================
``graspit_non_closure``                 tool        GraspIt! reports −1 without force closure
``graspit_flat_hull``                   tool        qhull fails on a lower-dimensional set (two
                                                    contacts): GraspIt! reports −1
``graspit_boundary``                    tool        origin on the hull's boundary (Q = 0):
                                                    GraspIt! reports a rounding-size positive
                                                    epsilon and calls it force closure
``graspit_qhull_premerge``              accuracy    within qhull's pre-merge error (C-0.0001)
``graspit_planar_minkowski``            bug         a planar L∞ grasp: GraspIt!'s minkowskiSum
                                                    mis-packs the sums; the modelled mis-packed
                                                    hull reproduces its number
``dexnet_slip``                         tool        a closing direction outside its friction
                                                    cone: Dex-Net returns 0
``dexnet_outside_distance``             tool        origin outside the hull by less than
                                                    wrench_norm_thresh: Dex-Net reports that
                                                    distance as Q
``dexnet_qp_accuracy``                  accuracy    within cvxopt's default accuracy
``graspnet_passed_through``             bug         GraspNet: a jaw meets the mesh, but the SDF
                                                    search finds no contact (flat face)
``graspnet_behind_surface``             bug         GraspNet: the SDF contact is more than a cell
                                                    behind the first surface
``graspnet_off_surface``                tool        GraspNet: the zero crossing is off its surface
                                                    threshold when its normal is looked up
``graspnet_near_miss``                  tool        GraspNet: the ray misses, the line passes
                                                    within 0.707·dx of the SDF surface
``graspnet_unsigned_normal``            tool        GraspNet: its test takes abs(n·d); a mesh
                                                    normal facing away passes
``graspnet_normal_estimate``            tool        GraspNet: its plane-fit normals give another
                                                    score than the faces'
``graspnet_contact_offset``             tool        GraspNet: the SDF's zero crossings shift the
                                                    angles
``graspnet_mu_threshold``               tool        GraspNet: the two needed μ straddle a grid
                                                    value within 0.05
``non_closure_minus_one``               generic     a tool's −1 without force closure
``signed_facet_distance``               generic     a tool's signed facet distance (negative)
``boundary_rounding``                   generic     a tool's tiny positive value at Q = 0
``tangent_frame``, ``edges``, ...       convention  see :mod:`._hypotheses`
======================================  ==========  ===========================================

*tool*: the tool's own rule around Q (its number is what it means to print). *accuracy*: the
tool's number is off by its documented numerical error; graspopt's value, confirmed by an
independent hull where that is small, is the right one. *bug*: the tool's code builds another
set than the one it means; a model of the defect reproduces its number, and graspopt's value,
confirmed by an independent hull, is the right one. *convention*: the table did not state (or
misstated) a choice the tool made.
"""

from __future__ import annotations

from ..conventions import all_causes
from ..conventions._preset import Cause
from ._hypotheses import CAUSES as HYPOTHESIS_CAUSES

CAUSES: dict[str, Cause] = {**all_causes(), **{c.id: c for c in HYPOTHESIS_CAUSES}}
"""Every cause id, with its kind and meaning."""


def cause_kinds(cause: str) -> set[str]:
    """The kinds of the ids in a cause (``a+b`` and ``a|b`` split)."""
    ids = cause.replace("|", "+").split("+")
    return {CAUSES[i].kind for i in ids if i in CAUSES}


__all__ = ["CAUSES", "cause_kinds"]
