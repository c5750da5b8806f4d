r"""Two-jaw (parallel) gripper: placement rules and the paper's candidate orientations (§5.1).

Candidates, with jaw 0 at outward normal :math:`a(\theta)` and jaw 1 at :math:`-a(\theta)`:

* **edge–vertex** / **edge–edge**: a jaw flush with an edge (the *base*), the other on the farthest
  vertex (the *opponent*), or on the parallel edge when two vertices tie — one per critical
  orientation of the rotating calipers;
* **vertex–vertex**: between two critical orientations both jaws touch fixed vertices
  :math:`v_i, v_j` (an antipodal pair); the paper takes the orientation at which the line
  :math:`v_i v_j` is at right angles to the jaws, :math:`a \parallel v_i - v_j`, when it lies inside
  the interval.

Feasibility: the opening :math:`a^\top(p_0 - p_1) = h(a) + h(-a)` must not exceed ``max_opening``;
with a finite ``jaw_width`` every contact must lie within the jaws, centred on the object's centroid
(edge contacts are clipped to them).
"""

from __future__ import annotations

import math

import numpy as np

from ..core._arrays import FloatArray
from ._grippers import TwoJawGripper
from ._jaws import EXTENT_RTOL, JawContact, Placement, clip_to_extent, jaw_direction, tangent_of
from ._polygon import PlanarObject
from ._sweep import ANGLE_TOL, Interval


def opening(contacts: tuple[JawContact, ...], theta: float) -> float:
    r"""Distance between the jaws, :math:`a(\theta)^\top(p_0 - p_1)`."""
    a = jaw_direction(theta, 0.0)
    return float(a @ (contacts[0].points[0] - contacts[1].points[0]))


def place(
    obj: PlanarObject, gripper: TwoJawGripper, theta: float, contacts: tuple[JawContact, ...]
) -> Placement:
    """Apply the two-jaw gripper's rules to the nominal contacts at ``theta``."""
    width = opening(contacts, theta)
    details: dict[str, float | list[float]] = {"opening": width}
    reasons = []
    tol = EXTENT_RTOL * obj.rho
    unit = obj.frame.scale  # (messages give lengths in the user's frame)
    if gripper.max_opening is not None and width > gripper.max_opening + tol:
        reasons.append(
            f"opening {width * unit:.6g} exceeds max_opening {gripper.max_opening * unit:.6g}"
        )
    out = list(contacts)
    if gripper.jaw_width is not None:
        half = 0.5 * gripper.jaw_width
        for k, contact in enumerate(contacts):
            tangent = tangent_of(contact.normal)
            centre = float(obj.centroid @ tangent)
            clipped = clip_to_extent(contact, tangent, centre - half, centre + half, tol)
            if clipped is None:
                reasons.append(
                    f"the {contact.feature} contact of jaw {k} lies outside the jaw (jaw_width "
                    f"{gripper.jaw_width * unit:.6g}, centred on the centroid)"
                )
            else:
                out[k] = clipped
    return Placement(tuple(out), not reasons, "; ".join(reasons), details)


def right_angle_orientation(obj: PlanarObject, interval: Interval) -> float | None:
    r"""The orientation in ``interval`` with :math:`a \parallel v_i - v_j` (paper §5.1), or None."""
    d = obj.vertices[interval.vertices[0]] - obj.vertices[interval.vertices[1]]
    theta = math.atan2(d[1], d[0])
    theta = interval.lo + float(np.mod(theta - interval.lo, 2 * math.pi))
    inside = interval.lo + ANGLE_TOL < theta < interval.hi - ANGLE_TOL
    return theta if inside else None


def interval_orientations(obj: PlanarObject, interval: Interval) -> list[float]:
    """Orientations inside an interval for ``search="candidates"``: the right-angle one, if any."""
    theta = right_angle_orientation(obj, interval)
    return [] if theta is None else [theta]


def jaw_lines(obj: PlanarObject, gripper: TwoJawGripper, theta: float) -> FloatArray:
    """End points of the two jaws for drawing, shape (2, 2, 2)."""
    out = np.empty((2, 2, 2))
    for k, phi in enumerate(gripper.jaw_angles):
        a = jaw_direction(theta, float(phi))
        t = np.array([-a[1], a[0]])
        h = obj.support(a)
        c = float(obj.centroid @ t)
        if gripper.jaw_width is not None:
            lo, hi = c - gripper.jaw_width / 2, c + gripper.jaw_width / 2
        else:
            s = obj.vertices @ t
            pad = 0.15 * float(np.ptp(s))
            lo, hi = float(np.min(s)) - pad, float(np.max(s)) + pad
        base = h * a
        out[k] = [base + (lo - base @ t) * t, base + (hi - base @ t) * t]
    return out


__all__ = ["interval_orientations", "jaw_lines", "opening", "place", "right_angle_orientation"]
