"""Contacts made by flat jaws: points, inward normals, and clipping to a jaw's extent."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray
from ._polygon import PlanarObject
from ._sweep import Feature

EXTENT_RTOL = 1e-9
"""Slack (a fraction of the object size) allowed when testing a contact against a jaw's extent."""


@dataclass(frozen=True, eq=False)
class JawContact:
    """What one jaw touches and where.

    Attributes
    ----------
    jaw : int
        Index of the jaw.
    feature : str
        ``"edge"`` (the jaw is flush with an edge) or ``"vertex"``.
    index : int
        Index of the edge or vertex in :attr:`PlanarObject.vertices`.
    points : ndarray, shape (1, 2) or (2, 2)
        Contact points: a vertex, or an edge's two end points (clipped to the jaw, if it is finite).
    normal : ndarray, shape (2,)
        Inward unit normal :math:`-a_k` of every point of this contact.
    """

    jaw: int
    feature: str
    index: int
    points: FloatArray
    normal: FloatArray

    def to_dict(self) -> dict[str, object]:
        """Plain-data form for JSON."""
        return {
            "jaw": self.jaw,
            "feature": self.feature,
            "index": self.index,
            "points": self.points.tolist(),
            "normal": self.normal.tolist(),
        }


def jaw_direction(theta: float, phi: float) -> FloatArray:
    r"""Outward normal :math:`a_k = (\cos(\theta+\varphi_k), \sin(\theta+\varphi_k))` of a jaw."""
    return np.array([math.cos(theta + phi), math.sin(theta + phi)])


def jaw_contacts(
    obj: PlanarObject, jaw_angles: FloatArray, theta: float, features: tuple[Feature, ...]
) -> tuple[JawContact, ...]:
    """The nominal (unclipped) contact of each jaw at orientation ``theta``."""
    out = []
    for k, (phi, feat) in enumerate(zip(jaw_angles, features, strict=True)):
        normal = -jaw_direction(theta, float(phi))
        if feat.kind == "edge":
            points = obj.vertices[[feat.index, (feat.index + 1) % obj.n]].copy()
        else:
            points = obj.vertices[[feat.index]].copy()
        out.append(JawContact(k, feat.kind, feat.index, points, normal))
    return tuple(out)


def clip_to_extent(
    contact: JawContact, tangent: FloatArray, lo: float, hi: float, tol: float
) -> JawContact | None:
    """The part of ``contact`` with coordinate along ``tangent`` in ``[lo, hi]`` (``None``: none).

    A vertex is kept or dropped; an edge is cut to the overlap of its projection with the extent (a
    single point if the overlap has zero length).
    """
    s = contact.points @ tangent
    if contact.points.shape[0] == 1:
        return contact if lo - tol <= s[0] <= hi + tol else None
    s_lo, s_hi = max(float(np.min(s)), lo), min(float(np.max(s)), hi)
    if s_lo > s_hi + tol:
        return None
    p0, p1 = contact.points
    ds = float(s[1] - s[0])
    ends = sorted({float(np.clip((v - s[0]) / ds, 0.0, 1.0)) for v in (s_lo, s_hi)})
    if len(ends) == 2 and abs(ends[1] - ends[0]) * abs(ds) <= tol:
        ends = ends[:1]
    points = np.array([p0 + t * (p1 - p0) for t in ends])
    return JawContact(contact.jaw, contact.feature, contact.index, points, contact.normal)


def tangent_of(normal: FloatArray) -> FloatArray:
    """The jaw's direction: its outward normal turned by +90° (the inward normal turned by -90°)."""
    return np.array([normal[1], -normal[0]])


__all__ = [
    "EXTENT_RTOL",
    "JawContact",
    "clip_to_extent",
    "jaw_contacts",
    "jaw_direction",
    "tangent_of",
]


@dataclass(frozen=True, eq=False)
class Placement:
    """The contacts a gripper makes at one orientation, and whether it can make them.

    ``contacts`` are clipped to the jaws where a jaw is finite (the nominal contact is kept when
    nothing of it remains, so the grasp can still be evaluated); ``reason`` is ``""`` when feasible.
    ``details`` holds the gripper's numbers (opening, gripper centre, inradius).
    """

    contacts: tuple[JawContact, ...]
    feasible: bool
    reason: str
    details: dict[str, float | list[float]]


__all__ += ["Placement"]
