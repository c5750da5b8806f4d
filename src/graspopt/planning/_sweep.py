r"""Rotating calipers for several jaws: the critical orientations and the intervals between them.

For a convex polygon with edges :math:`e = 0..n-1` (counter-clockwise) and outward edge-normal
angles :math:`\alpha_e` (increasing cyclically), jaw :math:`k` at orientation :math:`\theta` touches

* the edge :math:`e` (flush) when :math:`\theta + \varphi_k \equiv \alpha_e \pmod{2\pi}`: a
  **critical orientation**, where the set of touching features changes;
* otherwise the single vertex :math:`v_e` with :math:`\alpha_{e-1} < \theta + \varphi_k < \alpha_e`.

Each jaw's critical orientations :math:`\alpha_e - \varphi_k` are a cyclic rotation of the sorted
list :math:`\alpha`, so they are sorted in O(n); the jaws' lists are merged in O(n log k), and one
pass over the merged list moves one caliper per jaw from vertex to vertex — the rotating-calipers
scheme, O(n) for a fixed number of jaws. Between two consecutive critical orientations every jaw
touches one fixed vertex; each such **interval** is one vertex–vertex(–vertex) configuration.

A gripper that maps onto itself under a rotation by its ``period`` :math:`P` (π for two jaws, 2π/3
for three equally spaced jaws) repeats every configuration after :math:`P`; only critical
orientations in :math:`[0, P)` and the intervals starting there are kept.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray
from ._polygon import PlanarObject

ANGLE_TOL = 1e-9
"""Critical orientations closer than this (radians) are simultaneous; a jaw this close to an edge
normal is flush with the edge."""

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Feature:
    """What one jaw touches: ``kind`` (``"edge"`` or ``"vertex"``) and its ``index``."""

    kind: str
    index: int


@dataclass(frozen=True)
class Critical:
    """A critical orientation ``theta`` and each jaw's feature there (at least one edge)."""

    theta: float
    features: tuple[Feature, ...]


@dataclass(frozen=True)
class Interval:
    """Open interval ``(lo, hi)`` of orientations where jaw ``k`` touches vertex ``vertices[k]``."""

    lo: float
    hi: float
    vertices: tuple[int, ...]


def _jaw_events(alpha: FloatArray, phi: float, jaw: int) -> list[tuple[float, int, int]]:
    """One jaw's critical orientations ``(theta, jaw, edge)``, sorted, theta in [-tol, 2π - tol)."""
    t = np.mod(alpha - phi + ANGLE_TOL, TWO_PI) - ANGLE_TOL
    start = int(np.argmin(t))  # t is a cyclic rotation of a sorted list: O(n) to sort it
    n = t.shape[0]
    return [(float(t[(start + i) % n]), jaw, (start + i) % n) for i in range(n)]


def _vertex_at(obj: PlanarObject, direction_angle: float) -> int:
    """Supporting vertex in a direction that is not an edge normal (a direct O(n) scan)."""
    a = np.array([math.cos(direction_angle), math.sin(direction_angle)])
    return int(np.argmax(obj.vertices @ a))


def critical_orientations(
    obj: PlanarObject, jaw_angles: FloatArray, period: float = TWO_PI
) -> tuple[list[Critical], list[Interval]]:
    r"""All critical orientations in [0, ``period``) and the intervals that start at them.

    Parameters
    ----------
    obj : PlanarObject
    jaw_angles : ndarray, shape (k,)
        Offsets :math:`\varphi_k` (radians) of the jaws' outward normals.
    period : float
        Symmetry period of the gripper (``2π`` if none).

    Returns
    -------
    criticals : list of Critical
        Sorted by orientation; ``features[k]`` is an :class:`Feature` ``"edge"`` for each flush jaw,
        ``"vertex"`` for the others.
    intervals : list of Interval
        ``intervals[i]`` runs from ``criticals[i].theta`` to the next critical orientation (the last
        one may end beyond ``period``).

    Examples
    --------
    >>> from graspopt.planning._polygon import as_planar_object
    >>> sq = as_planar_object([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> crit, ivs = critical_orientations(sq, np.array([0.0, np.pi]), np.pi)
    >>> [round(float(np.degrees(c.theta))) for c in crit], [iv.vertices for iv in ivs]
    ([0, 90], [(2, 0), (3, 1)])
    """
    alpha = obj.edge_normal_angles
    n, k = obj.n, len(jaw_angles)
    merged = list(
        heapq.merge(*(_jaw_events(alpha, float(phi), j) for j, phi in enumerate(jaw_angles)))
    )
    groups: list[list[tuple[float, int, int]]] = []
    for event in merged:
        if groups and event[0] - groups[-1][0][0] <= ANGLE_TOL:
            groups[-1].append(event)
        else:
            groups.append([event])
    if len(groups) > 1 and groups[0][0][0] + TWO_PI - groups[-1][0][0] <= ANGLE_TOL:
        groups[0] = groups.pop() + groups[0]
    thetas = [g[0][0] for g in groups]
    # calipers: the vertex each jaw touches just before the first critical orientation
    before = 0.5 * (thetas[0] + thetas[-1] - TWO_PI) if len(thetas) > 1 else thetas[0] - math.pi / n
    current = [_vertex_at(obj, before + float(phi)) for phi in jaw_angles]
    criticals: list[Critical] = []
    intervals: list[Interval] = []
    for i, group in enumerate(groups):
        flush = {jaw: edge for _, jaw, edge in group}
        features = tuple(
            Feature("edge", flush[j]) if j in flush else Feature("vertex", current[j])
            for j in range(k)
        )
        for jaw, edge in flush.items():
            current[jaw] = (edge + 1) % n
        theta = thetas[i]
        if -ANGLE_TOL <= theta < period - ANGLE_TOL:
            hi = thetas[i + 1] if i + 1 < len(thetas) else thetas[0] + TWO_PI
            criticals.append(Critical(max(theta, 0.0), features))
            intervals.append(Interval(max(theta, 0.0), hi, tuple(current)))
    return criticals, intervals


def features_at(obj: PlanarObject, jaw_angles: FloatArray, theta: float) -> tuple[Feature, ...]:
    """The feature each jaw touches at orientation ``theta``, found directly (O(n) per jaw).

    A jaw whose normal is within :data:`ANGLE_TOL` of an edge's outward normal is flush with it.
    Used by the orientation sweep and to check the calipers.
    """
    alpha = obj.edge_normal_angles
    out = []
    for phi in jaw_angles:
        direction = theta + float(phi)
        gap = np.abs(np.angle(np.exp(1j * (alpha - direction))))
        e = int(np.argmin(gap))
        out.append(
            Feature("edge", e)
            if gap[e] <= ANGLE_TOL
            else Feature("vertex", _vertex_at(obj, direction))
        )
    return tuple(out)


def normalised(
    theta: float, features: tuple[Feature, ...], jaw_angles: FloatArray, period: float
) -> tuple[float, tuple[Feature, ...]]:
    r"""The same configuration with its orientation brought into [0, ``period``).

    Turning a symmetric gripper by its period maps jaw ``k`` onto the jaw ``j`` with
    :math:`\varphi_j \equiv \varphi_k + P`, so the features are relabelled accordingly.
    """
    turns = math.floor((theta + ANGLE_TOL) / period)
    if turns == 0:
        return theta, features
    k = len(jaw_angles)
    shift = turns * period
    relabelled: list[Feature | None] = [None] * k
    for i, phi in enumerate(jaw_angles):
        gap = np.abs(np.angle(np.exp(1j * (np.asarray(jaw_angles) - (phi + shift)))))
        relabelled[int(np.argmin(gap))] = features[i]
    return max(theta - shift, 0.0), tuple(f for f in relabelled if f is not None)


__all__ = [
    "ANGLE_TOL",
    "Critical",
    "Feature",
    "Interval",
    "critical_orientations",
    "features_at",
    "normalised",
]
