"""Issue 11, the planner's local frame and its input: far-away, tiny and huge polygons plan as the
same shape at the origin, results come back in the user's frame, and bad polygon input is a typed
error (regression tests for each example of the issue)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspopt import GraspOptError, InvalidGeometryError, InvalidGraspError, TwoJawGripper, plan
from graspopt.planning import as_planar_object, sweep_orientations
from graspopt.planning._polygon import Frame
from graspopt.plot._plans import plot_plan
from tolerances import INVARIANCE

SQUARE_16 = np.array([[0.0, 0.0], [16.0, 0.0], [16.0, 16.0], [0.0, 16.0]])
PENTAGON = np.array([[0.0, 0.0], [4.0, 0.0], [5.0, 2.0], [2.5, 3.5], [0.5, 3.0]])
"""Coordinates with few binary digits, so the shifted shapes below are the same shapes exactly."""

SAME_PLAN = 1e-12
"""Relative agreement of a plan and the plan of the same shape elsewhere: rounding only."""


def values(result: Any) -> list[float]:
    return [c.value for c in result.candidates]


def assert_same_plan(moved: Any, reference: Any, offset: np.ndarray, scale: float = 1.0) -> None:
    assert len(moved.candidates) == len(reference.candidates)
    for a, b in zip(moved.candidates, reference.candidates, strict=True):
        assert a.kind == b.kind and math.isclose(a.orientation, b.orientation, abs_tol=1e-9)
        assert math.isclose(a.value, b.value, rel_tol=SAME_PLAN), (a, b)
        assert a.feasible == b.feasible
        for ca, cb in zip(a.contacts, b.contacts, strict=True):
            assert np.allclose(ca.points, cb.points * scale + offset, rtol=1e-15, atol=0), (ca, cb)
            assert np.array_equal(ca.normal, cb.normal) or np.allclose(ca.normal, cb.normal)
    spacing = np.spacing(np.abs(offset) + np.abs(reference.object.centroid * scale))
    error = np.abs(moved.object.centroid - (reference.object.centroid * scale + offset))
    assert np.all(error <= 2 * spacing + 1e-12 * scale)


@pytest.mark.parametrize("gripper", ["two-jaw", "three-jaw"])
@pytest.mark.parametrize(
    ("shape", "offset"),
    [(SQUARE_16, 1e17), (SQUARE_16, 1e15), (SQUARE_16, 1e8), (PENTAGON, 1e15), (PENTAGON, -3e9)],
)
def test_far_away_polygons_plan_like_the_same_shape_at_the_origin(
    shape: np.ndarray, offset: float, gripper: str
) -> None:
    reference = plan(shape, gripper)
    moved = plan(shape + offset, gripper)
    assert_same_plan(moved, reference, np.array([offset, offset]))
    assert moved.notes == reference.notes


def test_issue_square_at_1e17_keeps_its_best_q() -> None:
    # the issue: 0.397 instead of 0.5 (a square's two-jaw edge-edge grasp: Q1 = mu)
    best = plan(SQUARE_16 + 1e17, "two-jaw").best
    assert best is not None and math.isclose(best.value, plan(SQUARE_16, "two-jaw").best.value)
    assert best.contacts[0].points.min() >= 1e17


@pytest.mark.parametrize("offset", [1e8, 1e15])
def test_convex_squares_far_away_are_convex(offset: float) -> None:
    assert not any("not convex" in note for note in as_planar_object(SQUARE_16 + offset).notes)


@pytest.mark.parametrize("scale", [2.0**-300, 1e-120, 1e-12, 1e12, 1e120])
def test_tiny_and_huge_polygons_plan_like_the_unit_shape(scale: float) -> None:
    reference = plan(PENTAGON, "three-jaw")
    moved = plan(PENTAGON * scale, "three-jaw")
    for a, b in zip(moved.candidates, reference.candidates, strict=True):
        INVARIANCE.assert_close(a.value, b.value, f"scale {scale:g}")
    assert moved.object.lam == pytest.approx(reference.object.lam / scale**2, rel=1e-12)


def test_results_are_in_the_users_frame() -> None:
    offset = np.array([1e15, -2e15])
    result = plan(PENTAGON + offset, TwoJawGripper(max_opening=4.5, jaw_width=3.0))
    reference = plan(PENTAGON, TwoJawGripper(max_opening=4.5, jaw_width=3.0))
    assert_same_plan(result, reference, offset)
    for c, r in zip(result.candidates, reference.candidates, strict=True):
        assert np.array_equal(c.grasp.points, np.vstack([j.points for j in c.contacts]))
        assert np.array_equal(c.grasp.center, result.object.centroid)
        assert c.grasp.lam == result.object.lam
        assert c.reason == r.reason  # lengths in messages are the user's
        assert math.isclose(c.details["opening"], r.details["opening"], rel_tol=SAME_PLAN)
    assert np.array_equal(result.object.vertices, as_planar_object(PENTAGON + offset).vertices)
    data = json.loads(json.dumps(result.to_dict()))
    assert data["candidates"][0]["contacts"][0]["points"][0][0] > 1e14


def test_lengths_of_the_gripper_are_scaled_with_the_polygon() -> None:
    small = plan(PENTAGON * 1e-9, TwoJawGripper(max_opening=4.5e-9))
    reference = plan(PENTAGON, TwoJawGripper(max_opening=4.5))
    assert [c.feasible for c in small.candidates] == [c.feasible for c in reference.candidates]
    infeasible = [c for c in small.candidates if not c.feasible]
    assert infeasible and "e-09" in infeasible[0].reason


def test_three_jaw_gripper_centre_is_in_the_users_frame() -> None:
    offset = np.array([5e12, 5e12])
    moved = plan(PENTAGON + offset, "three-jaw").best
    reference = plan(PENTAGON, "three-jaw").best
    assert moved is not None and reference is not None
    assert np.allclose(
        moved.details["gripper_center"], np.add(reference.details["gripper_center"], offset)
    )
    assert math.isclose(moved.details["inradius"], reference.details["inradius"], rel_tol=1e-9)


def test_the_figure_of_a_far_plan_is_drawn_where_the_polygon_is(tmp_path: Path) -> None:
    fig = plot_plan(plan(PENTAGON + 1e6, "two-jaw"), path=tmp_path / "far.png")
    x_low, _ = fig.axes[0].get_xlim()
    assert x_low > 1e6 - 10 and (tmp_path / "far.png").stat().st_size > 0


def test_frame_scaling_is_exact() -> None:
    frame = Frame.of(SQUARE_16 * 3 + 1e17)
    assert math.frexp(frame.scale)[0] == 0.5  # a power of two
    local = frame.to_local(SQUARE_16 * 3 + 1e17)
    assert np.all(np.abs(local) < 2)


def test_lam_auto_is_the_default_weight() -> None:
    assert values(plan(PENTAGON, lam="auto")) == values(plan(PENTAGON))
    assert plan(PENTAGON, lam="auto").object.lam == as_planar_object(PENTAGON).lam


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"lam": "x"}, "lam='x'"),
        ({"lam": True}, "lam must be"),
        ({"lam": [1.0]}, "lam must be"),
        ({"lam": 1.0, "shape": PENTAGON * 1e-300}, "not a normal float"),
        ({"shape": PENTAGON * 1e-160}, "not representable"),
        ({"shape": PENTAGON * 1e200}, "not representable"),
    ],
)
def test_unrepresentable_or_bad_torque_weights_are_refused(kwargs: dict, message: str) -> None:
    shape = kwargs.pop("shape", PENTAGON)
    with pytest.raises(InvalidGraspError, match=message):
        plan(shape, **kwargs)


def nested(depth: int) -> dict:
    data: dict = {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1], [0, 0]]]}
    for _ in range(depth):
        data = {"type": "Feature", "geometry": data}
    return data


@pytest.mark.parametrize(
    ("shape", "message"),
    [
        ({"type": "FeatureCollection", "features": 5}, "needs a list of features, got int"),
        ({"type": "FeatureCollection", "features": "abc"}, "needs a list of features, got str"),
        ({"type": "FeatureCollection", "features": ["abc"]}, "feature must be an object"),
        ({"type": "FeatureCollection", "features": [5]}, "feature must be an object"),
        (nested(5000), "nested too deeply"),
        ("[" * 5000 + "]" * 5000, "nested too deeply"),
        (json.dumps(nested(100)), "nested"),
        ("\x00abc", "embedded null"),
        ([["1", "0"], [1, 0], [0, 1]], "numbers"),
    ],
)
def test_bad_polygon_input_is_a_typed_error(shape: object, message: str) -> None:
    with pytest.raises(InvalidGeometryError, match=message):
        plan(shape)


def test_the_two_deepest_geojson_forms_still_work() -> None:
    collection = {"type": "FeatureCollection", "features": [nested(1)]}
    assert plan(collection).best is not None and plan(nested(1)).best is not None


@pytest.mark.parametrize(
    ("data", "readable"),
    [
        ("[[0, 0], [1, 0], [0, 1]]".encode("utf-8-sig"), True),
        ("[[0, 0], [1, 0], [0, 1]]".encode("utf-16"), True),
        (b"[[0, 0], [1, 0], [0, 1]]\r\n", True),
        ('{"type": "Polygon", "name": "caf\xe9"}'.encode("latin-1"), False),
        (b"\x00\x01\x02\x03binary", False),
    ],
)
def test_polygon_files_are_decoded_like_tables(tmp_path: Path, data: bytes, readable: bool) -> None:
    path = tmp_path / "shape.json"
    path.write_bytes(data)
    if readable:
        assert plan(path).best is not None
    else:
        with pytest.raises(InvalidGeometryError, match=r"shape\.json"):
            plan(path)


@pytest.mark.parametrize("orientations", [0, -3, True, 10**9, "abc", [], [np.nan], [[0.1]]])
def test_sweep_orientations_are_checked(orientations: Any) -> None:
    with pytest.raises(GraspOptError, match="orientations"):
        sweep_orientations(PENTAGON, orientations=orientations)


def test_sweep_reports_in_the_users_frame() -> None:
    far = sweep_orientations(PENTAGON + 1e15, orientations=8)
    near = sweep_orientations(PENTAGON, orientations=8)
    for a, b in zip(far, near, strict=True):
        assert math.isclose(a.value, b.value, rel_tol=SAME_PLAN)
        assert np.allclose(a.contacts[0].points, b.contacts[0].points + 1e15, rtol=1e-15)


def test_sweep_takes_huge_angles_modulo_a_turn() -> None:
    (far,) = sweep_orientations(PENTAGON, orientations=[1e154])
    (near,) = sweep_orientations(PENTAGON, orientations=[math.fmod(1e154, 2 * math.pi)])
    assert far.value == near.value and far.kind == near.kind
