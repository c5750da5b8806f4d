"""The polygon grasp planner (paper §5): input, candidates, feasibility, continuous search, CLI."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import shapely.geometry

import graspopt
from closed_forms import antipodal_q1
from graspopt import (
    GraspOptError,
    InvalidGeometryError,
    InvalidGraspError,
    ThreeJawGripper,
    TwoJawGripper,
    plan,
)
from graspopt.planning import as_planar_object, sweep_orientations
from graspopt.planning._sweep import critical_orientations, features_at
from tolerances import CLOSED_FORM, GEOMETRY, INVARIANCE, ORDERING, ROUNDING, SYMMETRY

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
RECT = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]
TRIANGLE = [(0.0, 0.0), (4.0, 0.0), (1.0, 3.0)]
L_SHAPE = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
METHOD = "hull"  # the reference; the default method is exercised by test_default_method_*


def regular(n: int, radius: float = 1.0, phase: float = 0.0) -> np.ndarray:
    t = phase + 2 * np.pi * np.arange(n) / n
    return radius * np.c_[np.cos(t), np.sin(t)]


def random_convex(rng: np.random.Generator, n: int) -> np.ndarray:
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(0.6, 1.4, n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def contact_sets(candidate: graspopt.planning.Candidate) -> list[tuple[frozenset, tuple]]:
    """Per jaw: the set of contact points and the normal, rounded, for order-free comparison."""
    return [
        (
            frozenset(tuple(round(float(x), 9) + 0.0 for x in p) for p in c.points),
            tuple(round(float(x), 9) + 0.0 for x in c.normal),
        )
        for c in candidate.contacts
    ]


def unit(v: tuple[float, float]) -> tuple[float, float]:
    x, y = v
    n = math.hypot(x, y)
    return (round(x / n, 9) + 0.0, round(y / n, 9) + 0.0)


# -- input --------------------------------------------------------------------------------------


def test_every_input_form_gives_the_same_object(tmp_path: Path) -> None:
    ring = [*L_SHAPE, L_SHAPE[0]]
    geojson = {"type": "Polygon", "coordinates": [ring]}
    wkt = "POLYGON ((" + ", ".join(f"{x} {y}" for x, y in ring) + "))"
    (tmp_path / "a.wkt").write_text(wkt)
    (tmp_path / "b.geojson").write_text(json.dumps({"type": "Feature", "geometry": geojson}))
    (tmp_path / "c.json").write_text(json.dumps(L_SHAPE))
    collection = {
        "type": "FeatureCollection",
        "features": [{"type": "Feature", "geometry": geojson}],
    }
    forms = [
        L_SHAPE,
        np.array(L_SHAPE, dtype=float),
        shapely.geometry.Polygon(L_SHAPE),
        wkt,
        json.dumps(geojson),
        geojson,
        collection,
        tmp_path / "a.wkt",
        str(tmp_path / "b.geojson"),
        tmp_path / "c.json",
    ]
    ref = as_planar_object(L_SHAPE)
    for form in forms:
        obj = as_planar_object(form)
        assert np.array_equal(obj.vertices, ref.vertices), type(form)
        assert np.array_equal(obj.centroid, ref.centroid)


SHAPE_FILES = {  # name: hull vertices
    "paper-triangle-polygon.json": 3,
    "hexagon.wkt": 6,
    "l-shape.geojson": 5,
    "ellipse-100.geojson": 100,
}


@pytest.mark.parametrize(("name", "vertices"), SHAPE_FILES.items())
def test_example_shape_files_load(name: str, vertices: int) -> None:
    assert as_planar_object(EXAMPLES / name).n == vertices


@pytest.mark.parametrize(
    ("shape", "message"),
    [
        ([(0, 0), (1, 0)], "at least 3 vertices"),
        ([(0, 0), (1, 1), (0, 0), (1, 1)], "3 distinct vertices"),
        ([(0, 0), (1, 1), (2, 2)], "zero area"),
        ([(0, 0), (1, 1), (1, 0), (0, 1)], "self-intersect"),
        ([(0, 0), (1, 0), (float("nan"), 1)], "vertex 2 is not finite"),
        ([(0, 0), (1, 0), (1, float("inf"))], "not finite"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], "shape \\(n, 2\\)"),
        ([("a", 0), (1, 0), (0, 1)], "numeric"),
        ("POLYGON ((0 0, 1 0", "WKT"),
        ("no-such-file.wkt", "neither WKT, GeoJSON nor an existing file"),
        ("{not json", "not WKT and not JSON"),
        ('{"type": "Point", "coordinates": [0, 0]}', "expected a Polygon, got a Point"),
        (
            "MULTIPOLYGON (((0 0, 1 0, 0 1, 0 0)), ((5 5, 6 5, 5 6, 5 5)))",
            "MultiPolygon of 2 parts",
        ),
        ({"type": "FeatureCollection", "features": []}, "exactly one polygon feature"),
        ({"type": "Polygon", "coordinates": "x"}, "GeoJSON"),
        ("", "empty"),
        (42, "cannot read a polygon from a int"),
    ],
)
def test_invalid_geometry_is_a_typed_error_with_a_message(shape: object, message: str) -> None:
    with pytest.raises(InvalidGeometryError, match=message) as info:
        plan(shape, method=METHOD)
    assert isinstance(info.value, GraspOptError)


def test_unreadable_file_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.geojson"
    path.write_text("{oops")
    with pytest.raises(InvalidGeometryError, match=r"bad\.geojson"):
        plan(path)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"gripper": "four-jaw"}, "gripper='four-jaw'"),
        ({"search": "random"}, "search='random'"),
        ({"norm": "l2"}, "norm='l2'"),
        ({"mu": -0.1}, "mu must be finite and >= 0"),
        ({"lam": -1.0}, "lam must be a finite number"),
        ({"gripper": "two-jaw", "method": "nope"}, "method='nope'"),
    ],
)
def test_invalid_options_are_typed_errors(kwargs: dict, message: str) -> None:
    kwargs.setdefault("method", METHOD)
    with pytest.raises(InvalidGraspError, match=message):
        plan(RECT, **kwargs)


@pytest.mark.parametrize(
    ("factory", "message"),
    [
        (lambda: TwoJawGripper(max_opening=0.0), "max_opening must be positive"),
        (lambda: TwoJawGripper(jaw_width=float("nan")), "jaw_width must be positive"),
        (lambda: TwoJawGripper(mu="high"), "mu must be a number"),
        (lambda: ThreeJawGripper(jaw_directions=(0, 90, 180)), "do not bound a triangle"),
        (lambda: ThreeJawGripper(jaw_directions=(0, 120)), "three finite angles"),
        (lambda: ThreeJawGripper(finger_length=-1.0), "finger_length must be positive"),
    ],
)
def test_invalid_grippers_are_typed_errors(factory: object, message: str) -> None:
    with pytest.raises(InvalidGraspError, match=message):
        factory()  # type: ignore[operator]


# -- object frame -------------------------------------------------------------------------------


def test_object_frame_centroid_and_default_lambda() -> None:
    obj = as_planar_object(L_SHAPE)
    # the L is a 2x1 slab (centroid (1, 0.5)) plus a 1x1 square (centroid (0.5, 1.5))
    centroid = (2 * np.array([1.0, 0.5]) + 1 * np.array([0.5, 1.5])) / 3
    GEOMETRY.assert_close(obj.centroid[0], centroid[0])
    GEOMETRY.assert_close(obj.centroid[1], centroid[1])
    rho = max(math.dist(v, centroid) for v in obj.vertices)
    GEOMETRY.assert_close(obj.lam, 1 / rho**2, "lambda = 1/rho^2")
    result = plan(L_SHAPE, method=METHOD)
    for c in result.candidates:
        assert np.allclose(c.grasp.center, centroid) and c.grasp.lam == obj.lam


def test_lam_and_mu_overrides_reach_every_grasp() -> None:
    result = plan(RECT, TwoJawGripper(mu=0.3), lam=2.5, method=METHOD)
    assert all(c.grasp.lam == 2.5 and np.all(c.grasp.mu == 0.3) for c in result.candidates)
    assert all(np.all(c.grasp.mu == 0.8) for c in plan(RECT, "three-jaw", mu=0.8).candidates)


def test_holes_are_ignored_for_contact_but_move_the_centroid() -> None:
    shell = [(0, 0), (2, 0), (2, 2), (0, 2)]
    hole = [(0.2, 0.2), (0.8, 0.2), (0.8, 0.8), (0.2, 0.8)]
    obj = as_planar_object(shapely.geometry.Polygon(shell, [hole]))
    expected = (4 * np.array([1.0, 1.0]) - 0.36 * np.array([0.5, 0.5])) / 3.64
    assert np.allclose(obj.centroid, expected) and obj.n == 4
    assert any("hole" in note for note in obj.notes)


def test_quality_is_invariant_to_scale_and_rigid_motion() -> None:
    rng = np.random.default_rng(3)
    pts = random_convex(rng, 7)
    c, s = math.cos(0.7), math.sin(0.7)
    moved = 3.7 * pts @ np.array([[c, -s], [s, c]]).T + [5.0, -2.0]
    for gripper in ("two-jaw", "three-jaw"):
        a = sorted(x.value for x in plan(pts, gripper, method=METHOD).candidates)
        b = sorted(x.value for x in plan(moved, gripper, method=METHOD).candidates)
        assert len(a) == len(b)
        for qa, qb in zip(a, b, strict=True):
            INVARIANCE.assert_close(qb, qa, gripper)


# -- hand-checked candidates --------------------------------------------------------------------


def test_rectangle_two_jaw_candidates_by_hand() -> None:
    result = plan(RECT, TwoJawGripper(mu=0.5), method=METHOD)
    found = {(c.kind, round(c.orientation_deg, 6)): c for c in result.candidates}
    diag = math.degrees(math.atan2(1, 2))
    assert set(found) == {
        ("edge-edge", 0.0),
        ("edge-edge", 90.0),
        ("vertex-vertex", round(diag, 6)),
        ("vertex-vertex", round(180 - diag, 6)),
    }
    expected = {
        ("edge-edge", 0.0): [({(2, 0), (2, 1)}, (-1, 0)), ({(0, 0), (0, 1)}, (1, 0))],
        ("edge-edge", 90.0): [({(0, 1), (2, 1)}, (0, -1)), ({(0, 0), (2, 0)}, (0, 1))],
        ("vertex-vertex", round(diag, 6)): [({(2, 1)}, unit((-2, -1))), ({(0, 0)}, unit((2, 1)))],
        ("vertex-vertex", round(180 - diag, 6)): [
            ({(0, 1)}, unit((2, -1))),
            ({(2, 0)}, unit((-2, 1))),
        ],
    }
    for key, jaws in expected.items():
        got = contact_sets(found[key])
        want = [
            (frozenset((float(x), float(y)) for x, y in pts), tuple(map(float, n)))
            for pts, n in jaws
        ]
        assert got == want, key
    openings = {k: c.details["opening"] for k, c in found.items()}
    GEOMETRY.assert_close(openings[("edge-edge", 0.0)], 2.0)
    GEOMETRY.assert_close(openings[("edge-edge", 90.0)], 1.0)
    # a vertex-vertex grasp is an antipodal pair at distance rho from the centroid, lam = 1/rho^2
    for key in [k for k in found if k[0] == "vertex-vertex"]:
        GEOMETRY.assert_close(openings[key], math.sqrt(5))
        CLOSED_FORM.assert_close(found[key].value, antipodal_q1(0.5, 1.0), "antipodal corner pair")


def test_triangle_two_jaw_candidates_by_hand() -> None:
    result = plan(TRIANGLE, "two-jaw", method=METHOD)
    got = Counter((c.kind, frozenset(contact_sets(c))) for c in result.candidates)
    a, b, c = (0.0, 0.0), (4.0, 0.0), (1.0, 3.0)

    def jaw(points: list, normal: tuple) -> tuple:
        return (frozenset(points), unit(normal))

    edge_vertex = [  # base edge flush with one jaw, opponent the farthest vertex
        [jaw([a, b], (0, 1)), jaw([c], (0, -1))],
        [jaw([b, c], (-1, -1)), jaw([a], (1, 1))],
        [jaw([c, a], (3, -1)), jaw([b], (-3, 1))],
    ]
    # every angle of this triangle is acute, so each pair of vertices is antipodal along its edge
    vertex_vertex = [
        [jaw([a], (1, 0)), jaw([b], (-1, 0))],
        [jaw([b], (-3, 3)), jaw([c], (3, -3))],
        [jaw([c], (-1, -3)), jaw([a], (1, 3))],
    ]
    want = Counter(
        [("edge-vertex", frozenset(j)) for j in edge_vertex]
        + [("vertex-vertex", frozenset(j)) for j in vertex_vertex]
    )
    assert got == want


def test_triangle_three_jaw_candidate_by_hand() -> None:
    result = plan(TRIANGLE, "three-jaw", method=METHOD)
    # base (0,0)-(4,0) on the jaw at 270°; the others at 30° and 150° support (4,0) and (1,3)
    want = {
        (frozenset({(0.0, 0.0), (4.0, 0.0)}), (0.0, 1.0)),
        (frozenset({(4.0, 0.0)}), unit((-math.cos(math.pi / 6), -0.5))),
        (frozenset({(1.0, 3.0)}), unit((math.cos(math.pi / 6), -0.5))),
    }
    matches = [c for c in result.candidates if set(contact_sets(c)) == want]
    assert len(matches) == 1 and matches[0].kind == "edge-vertex-vertex"
    assert matches[0].quality.force_closure


def test_equilateral_triangle_in_equilateral_jaws_clips_and_collides() -> None:
    side = 1.0
    tri = regular(3, side / math.sqrt(3), phase=math.pi / 2)
    for length, feasible in ((0.9, True), (1.1, False)):
        result = plan(tri, ThreeJawGripper(finger_length=length), method=METHOD)
        flush = [c for c in result.candidates if c.kind == "edge-edge-edge"]
        assert len(flush) == 1
        cand = flush[0]
        GEOMETRY.assert_close(cand.details["inradius"], side / (2 * math.sqrt(3)))
        assert cand.feasible is feasible, cand.reason
        if feasible:  # each edge clipped to the jaw's extent, centred on the side's midpoint
            for contact in cand.contacts:
                GEOMETRY.assert_close(float(np.linalg.norm(np.ptp(contact.points, axis=0))), length)
        else:
            assert "inside the closed finger triangle" in cand.reason


# -- symmetry -----------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [5, 6, 7, 8])
@pytest.mark.parametrize("gripper", ["two-jaw", "three-jaw"])
def test_regular_polygons_give_equal_quality_symmetric_candidates(n: int, gripper: str) -> None:
    result = plan(regular(n, phase=0.3), gripper, method=METHOD)
    groups: dict[tuple[str, str], list[float]] = {}
    for c in result.candidates:
        groups.setdefault((c.kind, c.source), []).append(c.value)
    for key, values in groups.items():
        for v in values:
            SYMMETRY.assert_close(v, values[0], f"{n}-gon {gripper} {key}")
    critical = sum(len(v) for k, v in groups.items() if k[1] == "critical")
    if gripper == "two-jaw":  # one per edge, or one per pair of parallel edges
        assert critical == (n if n % 2 else n // 2)
        kind = "edge-vertex" if n % 2 else "edge-edge"
        assert set(k[0] for k in groups if k[1] == "critical") == {kind}
    assert all(c.quality.force_closure for c in result.candidates if c.source == "critical")


def test_star_is_planned_on_its_pentagon_hull() -> None:
    outer = regular(5, 1.0, phase=math.pi / 2)
    inner = regular(5, 0.4, phase=math.pi / 2 + math.pi / 5)
    star = np.empty((10, 2))
    star[0::2], star[1::2] = outer, inner
    a = plan(star, "two-jaw", method=METHOD)
    b = plan(outer, "two-jaw", method=METHOD)
    assert any("not convex" in note for note in a.notes) and not b.notes
    assert [round(c.value, 9) for c in a.candidates] == [round(c.value, 9) for c in b.candidates]


def test_non_convex_contacts_are_hull_vertices() -> None:
    for gripper in ("two-jaw", "three-jaw"):
        result = plan(L_SHAPE, gripper, method=METHOD)
        assert any("convex hull" in note for note in result.notes)
        hull = {tuple(v) for v in shapely.geometry.Polygon(L_SHAPE).convex_hull.exterior.coords}
        assert (1.0, 1.0) not in hull
        for c in result.candidates:
            for contact in c.contacts:
                assert {tuple(p) for p in contact.points} <= hull


# -- feasibility --------------------------------------------------------------------------------


def test_polygon_too_wide_for_the_gripper() -> None:
    result = plan(RECT, TwoJawGripper(max_opening=0.5), method=METHOD)
    assert result.best is None and len(result.candidates) == 4
    assert all(not c.feasible and "exceeds max_opening 0.5" in c.reason for c in result.candidates)
    assert all(c.quality.force_closure for c in result.candidates)  # evaluated, only marked


def test_max_opening_keeps_infeasible_candidates_after_feasible_ones() -> None:
    result = plan(RECT, TwoJawGripper(max_opening=1.5), method=METHOD)
    flags = [c.feasible for c in result.candidates]
    assert flags == sorted(flags, reverse=True) and flags.count(True) == 1
    assert result.best is not None and round(result.best.orientation_deg, 6) == 90.0
    assert result.best.details["opening"] <= 1.5


def test_jaw_width_clips_edge_contacts_around_the_centroid() -> None:
    plate = [(0, 0), (4, 0), (4, 1), (0, 1)]
    result = plan(plate, TwoJawGripper(jaw_width=2.0), method=METHOD)
    long_sides = next(c for c in result.candidates if round(c.orientation_deg, 6) == 90.0)
    xs = sorted({float(p[0]) for contact in long_sides.contacts for p in contact.points})
    assert xs == [1.0, 3.0] and long_sides.feasible
    short_sides = next(c for c in result.candidates if round(c.orientation_deg, 6) == 0.0)
    assert {float(p[1]) for contact in short_sides.contacts for p in contact.points} == {0.0, 1.0}
    narrow = plan(plate, TwoJawGripper(jaw_width=0.5), method=METHOD)
    long_sides = next(c for c in narrow.candidates if round(c.orientation_deg, 6) == 90.0)
    assert sorted({float(p[0]) for c in long_sides.contacts for p in c.points}) == [1.75, 2.25]
    # a vertex off the jaws' centre line: the triangle's apex (1, 3) is 2/3 from the centroid's x
    apex = plan(TRIANGLE, TwoJawGripper(jaw_width=1.0), method=METHOD)
    base = next(
        c
        for c in apex.candidates
        if c.kind == "edge-vertex" and abs(c.contacts[0].normal[0]) < 1e-12
    )
    assert not base.feasible and "vertex contact of jaw" in base.reason and "outside" in base.reason
    wide = plan(TRIANGLE, TwoJawGripper(jaw_width=1.5), method=METHOD)
    assert next(
        c for c in wide.candidates if c.kind == base.kind and c.orientation == base.orientation
    ).feasible


def test_three_jaw_small_object_lies_inside_the_closed_fingers() -> None:
    result = plan(TRIANGLE, ThreeJawGripper(finger_length=50.0), method=METHOD)
    assert result.best is None
    assert all("inside the closed finger triangle" in c.reason for c in result.candidates)
    unlimited = plan(TRIANGLE, "three-jaw", method=METHOD)
    assert all(c.feasible for c in unlimited.candidates)
    assert any("finger_length not given" in n for n in unlimited.notes)


# -- the sweep, the calipers and the continuous search ------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_calipers_agree_with_direct_support(seed: int) -> None:
    rng = np.random.default_rng(seed)
    obj = as_planar_object(random_convex(rng, 9))
    for gripper in (
        TwoJawGripper(),
        ThreeJawGripper(),
        ThreeJawGripper(jaw_directions=(10, 100, 250)),
    ):
        crit, intervals = critical_orientations(obj, gripper.jaw_angles, gripper.period)
        assert 1 <= len(crit) <= len(gripper.jaw_angles) * obj.n and len(intervals) == len(crit)
        for c, iv in zip(crit, intervals, strict=True):
            assert features_at(obj, gripper.jaw_angles, c.theta) == c.features
            mid = features_at(obj, gripper.jaw_angles, 0.5 * (iv.lo + iv.hi))
            assert tuple(f.index for f in mid) == iv.vertices and all(
                f.kind == "vertex" for f in mid
            )
        covered = sum(iv.hi - iv.lo for iv in intervals)
        GEOMETRY.assert_close(covered, gripper.period, "intervals tile one period")


CONTINUOUS_CASES = [
    (TwoJawGripper(mu=0.4), "l1"),
    (TwoJawGripper(mu=0.5, max_opening=1.7), "l1"),
    (ThreeJawGripper(mu=0.6), "l1"),
    (ThreeJawGripper(mu=0.3, jaw_directions=(0, 110, 230)), "linf"),
]


@pytest.mark.parametrize(("gripper", "norm"), CONTINUOUS_CASES)
@pytest.mark.parametrize("seed", [11, 12])
def test_continuous_best_is_never_worse_than_a_dense_sweep(
    gripper: object, norm: str, seed: int
) -> None:
    pts = random_convex(np.random.default_rng(seed), 6)
    cont = plan(pts, gripper, norm=norm, search="continuous", method=METHOD)  # type: ignore[arg-type]
    cand = plan(pts, gripper, norm=norm, method=METHOD)  # type: ignore[arg-type]
    sweep = sweep_orientations(pts, gripper, 720, norm=norm, method=METHOD)  # type: ignore[arg-type]
    best_sweep = max((c.value for c in sweep if c.feasible), default=None)
    assert best_sweep is not None and cont.best is not None
    assert cont.best.value >= best_sweep * (1 - ORDERING), (cont.best, best_sweep)
    assert cand.best is not None and cont.best.value >= cand.best.value * (1 - ORDERING)
    assert any(c.source == "continuous" for c in cont.candidates)


def test_two_jaw_right_angle_rule_is_the_interval_optimum_of_an_antipodal_pair() -> None:
    # the paper: for two vertex contacts the best orientation has the jaws at right angles to v_iv_j
    result = plan(RECT, "two-jaw", search="continuous", method=METHOD)
    diag = math.degrees(math.atan2(1, 2))
    inner = [c for c in result.candidates if c.source == "continuous"]
    assert inner and all(
        min(abs(c.orientation_deg - diag), abs(c.orientation_deg - (180 - diag))) < 1e-4
        for c in inner
    )


def test_right_angle_rule_is_not_optimal_when_the_centroid_is_off_the_contact_line() -> None:
    # beyond the paper: with torques about the centroid, the best orientation of an antipodal vertex
    # pair is at right angles only if the centroid is on the line v_i v_j (as in the rectangle)
    from graspopt.planning import _two_jaw as two_jaw
    from graspopt.planning._continuous import optimise_interval
    from graspopt.planning._model import Model
    from graspopt.planning._polygon import hull_vertices
    from graspopt.planning._sweep import Feature

    obj = as_planar_object(hull_vertices(np.random.default_rng(4).normal(size=(12, 2)) * [1.5, 1]))
    gripper = TwoJawGripper(mu=0.5)
    model = Model(obj, gripper, "l1", METHOD)
    gains = []
    for iv in critical_orientations(obj, gripper.jaw_angles, gripper.period)[1]:
        seeds = two_jaw.interval_orientations(obj, iv)
        if seeds:
            feats = tuple(Feature("vertex", v) for v in iv.vertices)
            right_angle = model.at(seeds[0], feats).value
            gains.append(optimise_interval(model, iv, seeds).value / right_angle - 1)
    assert gains and min(gains) >= -ORDERING and max(gains) > 1e-3


# -- the result ---------------------------------------------------------------------------------


def test_plan_is_sorted_and_each_quality_is_reproducible() -> None:
    result = plan(random_convex(np.random.default_rng(5), 8), "three-jaw", method=METHOD)
    keys = [(not c.feasible, -c.value) for c in result.candidates]
    assert keys == sorted(keys) and result.best is result.candidates[0]
    for c in result.candidates:
        points = np.vstack([contact.points for contact in c.contacts])
        assert np.array_equal(c.grasp.points, points)
        again = graspopt.quality(c.grasp, "l1", method="hull").value
        # (planned in the local frame, re-evaluated in the user's: equal to rounding)
        assert (
            again == pytest.approx(c.value, rel=ROUNDING, abs=ROUNDING) and c.quality.norm == "l1"
        )
        assert 0.0 <= c.orientation < result.gripper.period + 1e-12
    data = json.loads(json.dumps(result.to_dict()))
    assert data["best"] == 0 and len(data["candidates"]) == len(result.candidates)


def test_linf_is_never_below_l1_candidate_by_candidate() -> None:
    pts = random_convex(np.random.default_rng(8), 7)
    l1 = plan(pts, "two-jaw", norm="l1", method=METHOD).candidates
    linf = plan(pts, "two-jaw", norm="linf", method=METHOD).candidates
    by_key = {(c.kind, round(c.orientation, 9)): c.value for c in l1}
    for c in linf:
        q1 = by_key[(c.kind, round(c.orientation, 9))]
        assert c.value >= q1 * (1 - ORDERING)


def test_default_method_is_looked_up_at_call_time(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    qmod = importlib.import_module("graspopt.methods")
    original = qmod.quality_many
    calls: list[tuple[str, int]] = []

    def spy(grasps: list[graspopt.Grasp], norm: str, method: str, **options: object) -> object:
        calls.append((method, len(grasps)))
        return original(grasps, norm, method="hull")

    monkeypatch.setattr(qmod, "DEFAULT_METHOD", "lead-default")
    monkeypatch.setattr(qmod, "quality_many", spy)
    result = plan(RECT)
    assert result.method == "lead-default"
    assert [m for m, _ in calls] == ["lead-default"] * len(calls)
    assert sum(n for _, n in calls) == len(result.candidates)  # (a batch per evaluation)


def test_default_method_plans_like_the_hull_reference() -> None:
    pts = random_convex(np.random.default_rng(9), 6)
    ref = plan(pts, "three-jaw", method="hull")
    default = plan(pts, "three-jaw")
    assert [c.kind for c in default.candidates] == [c.kind for c in ref.candidates]
    for a, b in zip(default.candidates, ref.candidates, strict=True):
        CLOSED_FORM.assert_close(a.value, b.value, f"{default.method} against hull")


# -- command line, figure, demo -----------------------------------------------------------------


def test_cli_plan_prints_a_table_and_json(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from graspopt.cli import main

    shape = EXAMPLES / "paper-triangle-polygon.json"
    assert (
        main(["plan", str(shape), "--gripper", "three-jaw", "--norm", "linf", "--method", METHOD])
        == 0
    )
    out = capsys.readouterr().out
    assert "edge-vertex-vertex" in out and "best:" in out
    figure = tmp_path / "plan.png"
    args = ["plan", str(EXAMPLES / "l-shape.geojson"), "--json", "--search", "continuous"]
    assert main([*args, "--method", METHOD, "--plot", str(figure)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["search"] == "continuous" and "convex hull" in data["notes"][0]
    assert figure.stat().st_size > 1000


def test_cli_reports_bad_shapes_and_infeasible_plans(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from graspopt.cli import main

    assert main(["plan", str(tmp_path / "missing.wkt")]) == 2
    assert "graspopt: error:" in capsys.readouterr().err
    shape = EXAMPLES / "hexagon.wkt"
    assert main(["plan", str(shape), "--max-opening", "0.1", "--method", METHOD]) == 1
    assert "no feasible grasp" in capsys.readouterr().out


def test_demo_planning_example_writes_its_figure(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from graspopt.cli import main

    assert main(["demo", "--methods", "exact", "--plan-figure", str(tmp_path / "demo.png")]) == 0
    assert (tmp_path / "demo.png").stat().st_size > 1000
    assert "best:" in capsys.readouterr().out
