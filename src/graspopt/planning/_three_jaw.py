r"""Three-jaw gripper: placement rules and the paper's candidate orientations (§5.2).

Candidates:

* **edge–vertex–vertex**, **edge–edge–vertex**, **edge–edge–edge**: a jaw flush with an edge (the
  *base*); each other jaw touches the polygon's supporting vertex in its direction — the vertex
  between the edges whose orientations bracket the jaw's — or a flush edge when the orientations
  match. One per critical orientation of the rotating calipers.
* **vertex–vertex–vertex**: between two critical orientations each jaw touches one fixed vertex;
  these are exactly the vertex triangles "that can touch the triangle formed by the jaws" (the
  paper enumerates all triangles, O(n³); the calipers give the O(n) that can). The paper gives no
  orientation for them: ``search="candidates"`` evaluates the middle of the interval,
  ``search="continuous"`` optimises over it.

Feasibility: the collision rule of :class:`~graspopt.planning._grippers.ThreeJawGripper`.
"""

from __future__ import annotations

import numpy as np

from ..core._arrays import FloatArray
from ._grippers import ThreeJawGripper
from ._jaws import EXTENT_RTOL, JawContact, Placement, clip_to_extent, jaw_direction, tangent_of
from ._polygon import PlanarObject
from ._sweep import Interval


def incircle(directions: FloatArray, support: FloatArray) -> tuple[FloatArray, float]:
    r"""Centre :math:`g` and radius :math:`r` of the incircle of :math:`\{x : a_k^\top x \le h_k\}`.

    Solves :math:`a_k^\top g + r = h_k` for :math:`k = 0, 1, 2` (``directions`` rows :math:`a_k`).

    Examples
    --------
    >>> a = np.array([[0.0, -1.0], [np.sqrt(3) / 2, 0.5], [-np.sqrt(3) / 2, 0.5]])
    >>> g, r = incircle(a, np.ones(3))
    >>> np.allclose(g, 0.0), round(r, 12)
    (True, 1.0)
    """
    system = np.column_stack([directions, np.ones(3)])
    sol = np.linalg.solve(system, support)
    return np.asarray(sol[:2], dtype=float), float(sol[2])


def place(
    obj: PlanarObject, gripper: ThreeJawGripper, theta: float, contacts: tuple[JawContact, ...]
) -> Placement:
    """Apply the three-jaw closing model and collision rule to the contacts at ``theta``."""
    directions = np.array([-c.normal for c in contacts])
    support = np.array([float(a @ c.points[0]) for a, c in zip(directions, contacts, strict=True)])
    centre, radius = incircle(directions, support)
    details: dict[str, float | list[float]] = {
        "inradius": radius,
        "gripper_center": centre.tolist(),
    }
    extents = gripper.jaw_extents()
    if extents is None:
        return Placement(contacts, True, "", details)
    tol = EXTENT_RTOL * obj.rho
    reasons = []
    closed = gripper.closed_inradius
    unit = obj.frame.scale  # (messages give lengths in the user's frame)
    if radius < closed - tol:
        assert gripper.finger_length is not None
        reasons.append(
            f"the object lies inside the closed finger triangle (inradius {radius * unit:.6g} "
            f"< {closed * unit:.6g} for finger_length {gripper.finger_length * unit:.6g}): "
            "the jaws collide first"
        )
    out = list(contacts)
    for k, contact in enumerate(contacts):
        tangent = tangent_of(contact.normal)
        offset = float(centre @ tangent)
        clipped = clip_to_extent(
            contact, tangent, offset + extents[k, 0], offset + extents[k, 1], tol
        )
        if clipped is None:
            reasons.append(f"the {contact.feature} contact of jaw {k} lies outside the jaw")
        else:
            out[k] = clipped
    return Placement(tuple(out), not reasons, "; ".join(reasons), details)


def interval_orientations(obj: PlanarObject, interval: Interval) -> list[float]:
    """Candidate orientation inside an interval for ``search="candidates"``: its middle."""
    return [0.5 * (interval.lo + interval.hi)]


def jaw_lines(obj: PlanarObject, gripper: ThreeJawGripper, theta: float) -> FloatArray:
    """End points of the three jaws for drawing, shape (3, 2, 2)."""
    phis = gripper.jaw_angles
    directions = np.array([jaw_direction(theta, float(p)) for p in phis])
    support = np.array([obj.support(a) for a in directions])
    centre, radius = incircle(directions, support)
    extents = gripper.jaw_extents()
    out = np.empty((3, 2, 2))
    for k, a in enumerate(directions):
        t = np.array([-a[1], a[0]])
        foot = centre + radius * a
        if extents is not None:
            lo, hi = extents[k]
        else:
            s = (obj.vertices - foot) @ t
            pad = 0.15 * float(np.ptp(s)) + 0.05 * obj.rho
            lo, hi = float(np.min(s)) - pad, float(np.max(s)) + pad
        out[k] = [foot + lo * t, foot + hi * t]
    return out


__all__ = ["incircle", "interval_orientations", "jaw_lines", "place"]
