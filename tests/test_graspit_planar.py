"""GraspIt!'s planar wrench spaces (``Grasp::update`` with fx, fy, tz): read, matched, explained.

``/work/shared/validation`` holds no planar GraspIt! rows (every row's points are (n, 3)), so the
reference here is a hand computation written out below from GraspIt!'s ``src/gws.cpp`` and
``src/contact/contact.cpp`` (graspit-simulator/graspit at ``83a6d4c``), in plain numpy and
scipy's qhull, with none of graspopt's code: its contact frame and friction edges, ``L1GWS::build``
(the used dimensions packed tightly) and ``LInfGWS::build`` / ``minkowskiSum`` (slot
``wrenchNum * nd + d`` with d the index among all six dimensions), then GraspIt!'s
``QualEpsilon::evaluate`` on the hull of what qhull reads.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, note
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial import ConvexHull, QhullError

import graspopt
from graspopt.research import conventions
from graspopt.research.conventions import _graspit_planar as planar
from graspopt.research.validation import validate
from tolerances import EXACT_VS_HULL

USE_DIMENSIONS = (1, 1, 0, 0, 0, 1)
"""GraspIt!'s useDimensions of a planar wrench space: fx, fy, tz."""

MACHINE_ZERO = 1e-9
"""GraspIt!'s MACHINE_ZERO in the Contact constructor's frame test."""


# -- the hand computation (GraspIt!'s code, transcribed) -----------------------------------------


def edge_wrenches(
    points: Any, normals: Any, mu: float, center: Any, max_radius: float, edges: int = 8
) -> list[np.ndarray]:
    """Per contact, the (edges, 6) wrenches GraspIt! builds for contacts in the plane z = 0."""
    out = []
    for p, n in zip(np.asarray(points, float), np.asarray(normals, float), strict=True):
        normal = np.array([n[0], n[1], 0.0]) / np.hypot(n[0], n[1])
        x_hat, z_hat = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
        axis = z_hat if abs(normal @ x_hat) > 1.0 - MACHINE_ZERO else x_hat
        tangent_x = np.cross(normal, axis)
        tangent_x /= np.linalg.norm(tangent_x)
        tangent_y = np.cross(normal, tangent_x)
        radius = np.array([p[0] - center[0], p[1] - center[1], 0.0])
        rows = []
        for j in range(edges):  # setUpFrictionEllipsoid: one latitude, eccentricities 1
            theta = j * 2 * np.pi / edges
            force = normal + tangent_x * mu * np.cos(theta) + tangent_y * mu * np.sin(theta)
            rows.append(np.concatenate([force, np.cross(radius, force) / max_radius]))
        out.append(np.array(rows))
    return out


ON_BOUNDARY = 1e-12
"""A facet offset this small passes through the origin (the mis-packed sum 0 is the origin)."""


def qual_epsilon(points: np.ndarray) -> float:
    """GraspIt!'s QualEpsilon of qhull's hull: the smallest -offset, -1 if one is negative or none.

    A facet through the origin gets an offset of either sign from GraspIt!'s joggled qhull
    (``QJ``), so GraspIt! reports -1 or a rounding-size epsilon; it is taken as -1 here.
    """
    try:
        hull = ConvexHull(points)
    except QhullError:
        return -1.0  # (no hyperplanes)
    offsets = hull.equations[:, -1]
    return -1.0 if np.any(offsets > -ON_BOUNDARY) else float(np.min(-offsets))


def graspit_l1(wrenches: list[np.ndarray]) -> float:
    """L1GWS::build: every edge wrench, the used dimensions packed with *p++."""
    used = [d for d in range(6) if USE_DIMENSIONS[d]]
    return qual_epsilon(np.vstack([w[:, used] for w in wrenches]))


def graspit_linf_array(wrenches: list[np.ndarray], *, packing: str = "graspit") -> np.ndarray:
    """LInfGWS::build's array as qhull reads it: minkowskiSum's writes, slot by slot.

    ``packing="graspit"`` writes coordinate d of sum k at ``k * nd + d`` (d among all six, as
    GraspIt! does); ``"tight"`` at ``k * nd + (its index among the used ones)``. The array is
    ``new coordT[count * 6]``; the slot nothing writes is taken as 0.
    """
    nd = sum(USE_DIMENSIONS)
    count = int(np.prod([len(w) + 1 for w in wrenches]))
    array = np.zeros(count * 6)
    written = [0]

    def minkowski_sum(c: int, previous: np.ndarray) -> None:
        if c == len(wrenches):
            k = written[0]
            for d in range(6):
                if USE_DIMENSIONS[d]:
                    index = d if packing == "graspit" else sum(USE_DIMENSIONS[:d])
                    array[k * nd + index] = previous[d]
            written[0] += 1
            return
        minkowski_sum(c + 1, previous)  # the sum without this contact
        for w in wrenches[c]:
            minkowski_sum(c + 1, previous + w)

    minkowski_sum(0, np.zeros(6))
    assert written[0] == count
    return array[: count * nd].reshape(count, nd)


def graspit_linf(wrenches: list[np.ndarray], *, packing: str = "graspit") -> float:
    return qual_epsilon(graspit_linf_array(wrenches, packing=packing))


def row(points: Any, normals: Any, mu: float, norm: str, reported: float, **extra: Any) -> dict:
    return {
        "id": f"planar-{norm}",
        "source": "graspit",
        "points": points,
        "normals": normals,
        "mu": mu,
        "center": extra.pop("center", [0.0, 0.0]),
        "max_radius": extra.pop("max_radius", RHO),
        "norm": norm,
        "reported_q": reported,
        **extra,
    }


RHO = 1.5
"""maxRadius of the constructed grasps (their CoG is the origin)."""

GRASPS = {
    # (points, inward normals, mu), one of each kind: is the true L-infinity set force closure,
    # and is the mis-packed one (what GraspIt!'s qhull sees)?
    "closure, both": (
        [[0.1, 1.0], [-0.6, 0.1], [0.0, -0.3]],
        [[-0.5, -1.2], [0.0, -0.8], [0.0, 0.7]],
        0.4,
    ),
    "closure, hidden by the packing": (
        [[1.0, -0.7], [-0.5, -0.3], [-0.9, 0.7]],
        [[-1.0, 0.5], [-0.2, 1.0], [2.2, -1.1]],
        0.2,
    ),
    "closure, made up by the packing": (
        [[0.3, -0.5], [-1.0, 0.4], [-0.1, 0.8]],
        [[-0.2, 1.0], [1.7, -0.6], [-0.3, -0.6]],
        0.3,
    ),
    "closure, neither": ([[0.0, 0.2], [-0.9, -0.7]], [[-0.3, 0.1], [0.9, 1.1]], 0.6),
}


def true_q(points: Any, normals: Any, mu: float, norm: str) -> float:
    """graspopt's Q of the planar grasp, GraspIt!'s torque scale: the true Q of GraspIt!'s set."""
    grasp = graspopt.Grasp(points, normals, mu, lam=RHO**-2, center=[0.0, 0.0])
    return graspopt.quality(grasp, norm).value


# -- reading and L1 ------------------------------------------------------------------------------


def test_the_hand_computation_with_tight_packing_is_the_true_q() -> None:
    # the control: the only difference between GraspIt!'s planar sets and the true ones is the slot
    for points, normals, mu in GRASPS.values():
        w = edge_wrenches(points, normals, mu, [0, 0], RHO)
        for norm, hand in (("l1", graspit_l1(w)), ("linf", graspit_linf(w, packing="tight"))):
            q = true_q(points, normals, mu, norm)
            if hand > 0:
                EXACT_VS_HULL.assert_close(q, hand, norm)
            else:
                assert q == 0 or q < 1e-12, (norm, q, hand)


@pytest.mark.parametrize("name", sorted(GRASPS))
def test_planar_l1_rows_match_graspopts_true_q(name: str) -> None:
    points, normals, mu = GRASPS[name]
    reported = graspit_l1(edge_wrenches(points, normals, mu, [0, 0], RHO))
    v = validate([row(points, normals, mu, "l1", reported)])[0]
    q = true_q(points, normals, mu, "l1")
    EXACT_VS_HULL.assert_close(v.ours, q, name)
    if reported > 0:
        assert v.status == "match", (v.status, v.cause, v.message)
        EXACT_VS_HULL.assert_close(v.reported, q, name)
    else:
        assert (v.status, v.cause) == ("explained", "graspit_non_closure")


@pytest.mark.parametrize("edges", [4, 5, 6, 12, 16])
def test_planar_edges_are_graspits_spatial_edges_projected(edges: int) -> None:
    points, normals, mu = GRASPS["closure, both"]
    w = edge_wrenches(points, normals, mu, [0, 0], RHO, edges)
    tool = conventions.build(
        points, normals, mu, convention="graspit", center=[0, 0], max_radius=RHO, edges=edges
    )
    np.testing.assert_allclose(
        tool.wrenches, np.vstack([b[:, [0, 1, 5]] for b in w]), rtol=0, atol=1e-15
    )
    # these normals are off the x-axis: tangentX = n x x-hat = -+z, the in-plane edges are
    # n + mu sin(theta_j) t, a cone of friction mu max_j sin(2 pi j / m)
    effective = mu * max(np.sin(2 * np.pi * j / edges) for j in range(edges))
    grasp = graspopt.Grasp(points, normals, effective, lam=RHO**-2, center=[0.0, 0.0])
    EXACT_VS_HULL.assert_close(tool.quality().value, graspopt.quality(grasp, "l1").value)
    EXACT_VS_HULL.assert_close(tool.quality().value, graspit_l1(w))


def test_a_lopsided_projection_is_refused() -> None:
    # an odd edge count on a normal along x: tangentX = n x z lies in the plane, the in-plane
    # edges are n + mu cos(theta_j) t, from -mu cos(pi/5) to mu
    points, normals = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]], [[-1, 0], [1, 0], [0, -1]]
    with pytest.raises(graspopt.InvalidGraspError, match=r"contact 0: .*5 friction edges"):
        conventions.build(
            points, normals, 0.5, convention="graspit", center=[0, 0], max_radius=2.0, edges=5
        )
    v = validate([row(points, normals, 0.5, "l1", 0.1, edges=5)])[0]
    assert v.status == "unreadable" and "not symmetric" in v.message


def test_planar_rows_read_graspits_cog_and_max_radius_in_3d() -> None:
    box = np.array([[x, y, z] for x in (-1, 2) for y in (-1, 1) for z in (-3, 3)], dtype=float)
    faces = ConvexHull(box).simplices.tolist()
    cog = np.array([0.5, 0.0, 0.0])  # the box's surface centroid
    fields = {"points": [[2.0, 0.0], [-1.0, 0.5]], "normals": [[-1, 0], [1, 0]], "mu": 0.5}
    preset = conventions.get_convention("graspit")
    spec = preset.resolve({**fields, "vertices": box.tolist(), "faces": faces})
    np.testing.assert_allclose(spec.center, cog[:2], rtol=0, atol=1e-15)
    rho = np.max(np.linalg.norm(box - cog, axis=1))  # 3-D: the z extent counts
    assert spec.lam == pytest.approx(rho**-2, rel=1e-14)
    assert {"center", "max_radius"} <= set(spec.filled)
    stated = preset.resolve({**fields, "vertices": box.tolist(), "center": cog.tolist()})
    assert stated.lam == pytest.approx(rho**-2, rel=1e-14) and "center" not in stated.filled
    with pytest.raises(graspopt.InvalidGraspError, match="2-D center needs max_radius"):
        preset.resolve({**fields, "vertices": box.tolist(), "center": [0.5, 0.0]})
    with pytest.raises(graspopt.InvalidGraspError, match=r"vertices: .*\(k, 3\)"):
        preset.resolve({**fields, "vertices": box[:, :2].tolist(), "center": cog.tolist()})
    with pytest.raises(graspopt.InvalidGraspError, match="needs max_radius, or"):
        preset.resolve({**fields, "center": [0.5, 0.0]})
    with pytest.raises(graspopt.InvalidGraspError, match="center: GraspIt!'s CoG"):
        preset.resolve({**fields, "center": [0.5], "max_radius": 2.0})


# -- L-infinity: the mis-packing, reproduced -----------------------------------------------------


def test_mispacked_points_are_the_slot_arithmetic() -> None:
    sums = np.arange(12.0).reshape(4, 3) + 1.0  # columns fx, fy, tz
    packed = planar.mispacked_points(sums)
    np.testing.assert_array_equal(packed[:, :2], sums[:, :2])  # slots 3k, 3k + 1
    np.testing.assert_array_equal(packed[1:, 2], sums[:-1, 2])  # tz of k at 3k + 5 = 3(k+1) + 2
    assert packed[0, 2] == planar.UNWRITTEN
    tight = planar.mispacked_points(sums, dims=(0, 1, 2))  # the dimensions GraspIt! means
    np.testing.assert_array_equal(tight, sums)


EXPECTED_CAUSE = {
    "closure, both": "graspit_planar_minkowski",
    "closure, hidden by the packing": "graspit_planar_minkowski+graspit_non_closure",
    "closure, made up by the packing": "graspit_planar_minkowski",
    "closure, neither": "graspit_non_closure",
}


@pytest.mark.parametrize("name", sorted(GRASPS))
def test_the_mispacking_hypothesis_reproduces_graspits_linf_number(name: str) -> None:
    points, normals, mu = GRASPS[name]
    w = edge_wrenches(points, normals, mu, [0, 0], RHO)
    hand, q = graspit_linf(w), true_q(points, normals, mu, "linf")
    tool = conventions.build(
        points, normals, mu, convention="graspit", center=[0, 0], max_radius=RHO, norm="linf"
    )
    number = conventions.GRASPIT.tool_number(tool, tool.quality())
    EXACT_VS_HULL.assert_close(number.value, hand, name)
    v = validate([row(points, normals, mu, "linf", hand)])[0]
    assert (v.status, v.cause) == ("explained", EXPECTED_CAUSE[name]), (v.cause, v.message)
    EXACT_VS_HULL.assert_close(v.ours, q, name)  # graspopt reports the true Q ...
    EXACT_VS_HULL.assert_close(v.explained_value, hand, name)
    if "packing" in v.cause or v.cause == "graspit_planar_minkowski":
        assert v.verdict == "tool-bug"
        assert v.second_opinion == "agrees"  # ... and the independent hull of the tool's edges too
        assert not EXACT_VS_HULL.close(hand, q)
    if name == "closure, both":
        assert abs(hand - q) > 0.1 * q  # the bug is not small


def test_a_fixed_graspit_would_match() -> None:
    # a report of the true L-infinity Q (GraspIt!'s sums packed tightly) matches
    points, normals, mu = GRASPS["closure, both"]
    right = graspit_linf(edge_wrenches(points, normals, mu, [0, 0], RHO), packing="tight")
    v = validate([row(points, normals, mu, "linf", right)])[0]
    assert v.status == "match", (v.status, v.cause)


def test_an_unreproduced_linf_number_is_not_blamed_on_the_packing() -> None:
    # the cause is named only where the model of the mis-packing computes the reported number
    points, normals, mu = GRASPS["closure, both"]
    hand = graspit_linf(edge_wrenches(points, normals, mu, [0, 0], RHO))
    v = validate([row(points, normals, mu, "linf", hand + 0.05)], hypotheses=False)[0]
    assert (v.status, v.cause) == ("unexplained", "")


def test_the_mispacking_is_modelled_with_other_edge_counts() -> None:
    points, normals, mu = GRASPS["closure, both"]
    w = edge_wrenches(points, normals, mu, [0, 0], RHO, edges=6)
    v = validate([row(points, normals, mu, "linf", graspit_linf(w), edges=6)])[0]
    assert (v.status, v.cause) == ("explained", "graspit_planar_minkowski")


def test_a_rounding_size_epsilon_where_the_packing_puts_the_origin_on_the_hull() -> None:
    # the mis-packed sum 0 is the origin: where it is not inside, GraspIt!'s joggled qhull gives
    # -1 or a rounding-size epsilon; on a force-closure grasp that is the packing's doing
    points, normals, mu = GRASPS["closure, hidden by the packing"]
    v = validate([row(points, normals, mu, "linf", 3e-11)])[0]
    assert (v.status, v.cause) == ("explained", "graspit_planar_minkowski+graspit_boundary")
    points, normals, mu = GRASPS["closure, neither"]
    v = validate([row(points, normals, mu, "linf", 3e-11)])[0]
    assert (v.status, v.cause) == ("explained", "graspit_boundary")


def test_the_premerge_bound_of_a_planar_hull_is_three_dimensional() -> None:
    # qhull's one-merge bound is dimension x centrum radius: 3e-4 in the plane, not 6e-4
    from graspopt.research.conventions import _graspit as graspit

    assert graspit.premerge_tol(3) == pytest.approx(graspit.PREMERGE_TOL / 2, rel=1e-15)
    points, normals, mu = GRASPS["closure, both"]
    q = true_q(points, normals, mu, "l1")
    inside = 0.9 * graspit.premerge_tol(3)
    outside = 0.5 * (graspit.premerge_tol(3) + graspit.PREMERGE_TOL)
    near, far = (
        validate([row(points, normals, mu, "l1", q + shift)], hypotheses=False)[0]
        for shift in (inside, outside)
    )
    assert (near.status, near.cause) == ("explained", "graspit_qhull_premerge")
    assert far.status == "unexplained"


def test_the_mispacked_hull_is_measured_on_its_vertices(monkeypatch: pytest.MonkeyPatch) -> None:
    # without friction a contact's edges coincide and so do most sums (of 32 edges on 3 contacts,
    # 32,768 of the 35,937 are one point): the nearest facet must not see the clusters, whose
    # pairwise near-duplicate merging would take memory quadratic in their size
    seen: list[int] = []
    nearest = planar.nearest_facet

    def counting(points: np.ndarray) -> Any:
        seen.append(points.shape[0])
        return nearest(points)

    monkeypatch.setattr(planar, "nearest_facet", counting)
    points, normals, _ = GRASPS["closure, both"]
    w = edge_wrenches(points, normals, 0.0, [0, 0], RHO)
    tool = conventions.build(
        points, normals, 0.0, convention="graspit", center=[0, 0], max_radius=RHO, norm="linf"
    )
    number = conventions.GRASPIT.tool_number(tool, tool.quality())
    packed = graspit_linf_array(w)
    assert seen == [ConvexHull(packed).vertices.size] and seen[0] < len(packed) // 10
    assert number.value == graspit_linf(w) == -1.0  # (three frictionless contacts: no closure)


# -- fuzz: the model against the transcription on random planar grasps ----------------------------


@st.composite
def planar_grasps(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, float, int]:
    """1 to 3 contacts in [-1, 1]^2, normals roughly towards the CoG, mu 0 to 1.2, 4/6/8 edges."""
    n = draw(st.integers(1, 3))
    unit = st.floats(-1, 1, allow_nan=False, allow_subnormal=False)
    points = draw(hnp.arrays(float, (n, 2), elements=unit))
    normals = -points + draw(st.sampled_from([0.2, 0.6, 1.5])) * draw(
        hnp.arrays(float, (n, 2), elements=unit)
    )
    assume(np.all(np.linalg.norm(normals, axis=1) > 1e-2))
    return points, normals, draw(st.floats(0.0, 1.2)), draw(st.sampled_from([4, 6, 8]))


@pytest.mark.fuzz
@given(planar_grasps(), st.sampled_from(["l1", "linf"]))
def test_the_planar_model_is_the_transcription(grasp: Any, norm: str) -> None:
    points, normals, mu, edges = grasp
    w = edge_wrenches(points, normals, mu, [0, 0], RHO, edges)
    hand = graspit_l1(w) if norm == "l1" else graspit_linf(w)
    assume(hand < 0 or hand > 1e-6)  # (not on the force-closure boundary, where rounding decides)
    tool = conventions.build(
        points,
        normals,
        mu,
        convention="graspit",
        center=[0, 0],
        max_radius=RHO,
        edges=edges,
        norm=norm,
    )
    number = conventions.GRASPIT.tool_number(tool, tool.quality())
    note(f"hand {hand!r}, model {number!r}")
    if hand < 0:
        assert number.value == -1.0
    else:
        EXACT_VS_HULL.assert_close(number.value, hand, norm)
