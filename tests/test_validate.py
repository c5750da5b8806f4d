"""Validation of other tools' Q values, against an independent simulator of those tools.

``simulate`` below builds a tool's wrench set from scratch (numpy + qhull, none of graspopt's
code) under explicit conventions: torque multiplier, edges, 0 in the L∞ sum or not, cosine
weights, value reported without force closure. The validator must call its numbers matches when
the conventions agree, and name the convention that differs when they do not.
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import graspopt
from graspopt import examples
from graspopt.research import conventions
from graspopt.research.validation import (
    Record,
    format_report,
    read_table,
    validate,
    validate_record,
    write_table,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "validation"


# -- an independent "other tool" ----------------------------------------------------------------


def tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """graspopt's documented tangent convention, re-derived: t1 from the least-aligned axis."""
    axis = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = axis - axis.dot(n) * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def contact_wrenches(p: np.ndarray, n: np.ndarray, mu: float, edges: int, s: float) -> np.ndarray:
    n = n / np.linalg.norm(n)
    if p.shape[0] == 2:
        t = np.array([-n[1], n[0]])
        forces = [n + mu * t, n - mu * t]
        return np.array([[*f, s * (p[0] * f[1] - p[1] * f[0])] for f in forces])
    t1, t2 = tangents(n)
    th = 2 * np.pi * np.arange(edges) / edges
    forces = [n + mu * (np.cos(a) * t1 + np.sin(a) * t2) for a in th]
    return np.array([[*f, *(s * np.cross(p, f))] for f in forces])


def simulate(
    points: Any,
    normals: Any,
    mu: float,
    *,
    norm: str = "l1",
    edges: int = 8,
    s: float = 1.0,
    include_zero: bool = True,
    cosine: Any = None,
    non_closure: float | None = 0.0,
) -> float:
    """A hull-based tool: Q, or ``non_closure`` (None: the signed distance) without closure."""
    pts, nrm = np.asarray(points, float), np.asarray(normals, float)
    c = np.ones(len(pts)) if cosine is None else np.asarray(cosine, float)
    sets = [ci * contact_wrenches(p, n, mu, edges, s) for p, n, ci in zip(pts, nrm, c, strict=True)]
    p_dim = sets[0].shape[1]
    if norm == "l1":
        cloud = np.vstack([np.zeros((1 if include_zero else 0, p_dim)), *sets])
    else:
        options = [np.vstack([np.zeros((1, p_dim)), w]) if include_zero else w for w in sets]
        cloud = np.zeros((1, p_dim))
        for opt in options:
            cloud = (cloud[:, None, :] + opt[None, :, :]).reshape(-1, p_dim)
            if (
                np.linalg.matrix_rank(cloud - cloud.mean(axis=0)) == p_dim
            ):  # prune; partial sums may be flat
                cloud = cloud[ConvexHull(cloud).vertices]
    q = float(np.min(-ConvexHull(cloud).equations[:, -1]))
    if q > 1e-9 or non_closure is None:
        return q
    return non_closure


def sphere_contacts(rng: np.random.Generator, n: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    pts = rng.normal(size=(n, dim))
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    return pts, -pts + 0.3 * rng.normal(size=(n, dim))


def record(points: Any, normals: Any, mu: float, reported: float, **fields: Any) -> Record:
    row = {
        "points": np.asarray(points).tolist(),
        "normals": np.asarray(normals).tolist(),
        "mu": mu,
        "reported_q": reported,
        **fields,
    }
    return Record.from_mapping(row)


# -- matches ------------------------------------------------------------------------------------


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_graspopt_values_match_the_simulator(rng: np.random.Generator, norm: str) -> None:
    for _ in range(4):
        pts, nrm = sphere_contacts(rng, 3, 2)
        lam = 0.7
        q = simulate(pts, nrm, 0.5, norm=norm, s=math.sqrt(lam))
        v = validate_record(record(pts, nrm, 0.5, q, lam=lam, norm=norm))
        assert v.status == "match", v
        assert abs(v.difference) <= 1e-6 * max(q, 1e-9)


def test_graspit_preset_matches_a_graspit_style_tool(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 4, 3)
    vertices = 1.3 * np.vstack([np.eye(3), -np.eye(3)])
    rho = 1.3  # largest centre-to-vertex distance of those vertices
    q = simulate(pts, nrm, 0.6, edges=8, s=1 / rho, non_closure=-1.0)
    rec = record(pts, nrm, 0.6, q, vertices=vertices.tolist(), source="graspit")
    v = validate_record(rec)
    assert v.status == "match", v
    assert v.settings["edges"] == 8 and v.settings["torque"] == "max_radius"


def test_convention_option_overrides_the_source(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 4, 3)
    vertices = 2.0 * np.eye(3)
    q = simulate(pts, nrm, 0.6, edges=8, s=1 / 2.0)
    rec = record(pts, nrm, 0.6, q, vertices=vertices.tolist(), edges=5)
    assert validate_record(rec, "graspit").status == "match"
    assert validate_record(rec).status != "match"  # the record says 5 edges and no torque scaling


def test_dexnet_preset_uses_torque_scaling_and_cosines(rng: np.random.Generator) -> None:
    pts, inward = sphere_contacts(rng, 3, 3)
    pts = 0.03 * pts
    inward /= np.linalg.norm(inward, axis=1, keepdims=True)
    approach = -pts / np.linalg.norm(pts, axis=1, keepdims=True)  # fingers close on the centre
    cos = np.maximum(np.sum(approach * inward, axis=1), 0)
    assert np.all(cos > 0.3) and not np.allclose(cos, 1)
    for norm in ("l1", "linf"):
        q = simulate(pts, inward, 0.8, norm=norm, s=30.0, cosine=cos)
        rec = record(
            pts,
            -inward,
            0.8,
            q,
            normals_point="out",
            torque_scaling=30.0,
            source="dexnet",
            norm=norm,
            approach=approach.tolist(),
        )
        v = validate_record(rec)
        assert v.status == "match", v


# -- explained mismatches -----------------------------------------------------------------------


def test_missing_zero_in_the_linf_sum_is_found(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 4, 2)
    q_tool = simulate(pts, nrm, 0.4, norm="linf", include_zero=False, non_closure=None)
    v = validate_record(record(pts, nrm, 0.4, q_tool, norm="linf", lam=1.0))
    assert v.status == "explained"
    assert any("0 is missing" in c for c in v.causes), v.causes


def test_missing_zero_sphere_tetrahedron() -> None:
    g = examples.sphere_tetrahedron(edges=6)
    q_tool = simulate(
        g.points, g.normals, 0.5, norm="linf", edges=6, include_zero=False, non_closure=None
    )
    v = validate_record(record(g.points, g.normals, 0.5, q_tool, norm="linf", lam=1.0, edges=6))
    assert q_tool < v.ours  # the 0-less sum is a subset of the true set
    assert v.status == "explained"
    assert any("0 is missing" in c for c in v.causes)


def test_torque_scaling_mismatch_is_found(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 2)
    pts = 3.0 * pts
    vertices = 3.5 * np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
    q_raw = simulate(pts, nrm, 0.5, s=1.0)  # the tool forgot to divide by maxRadius
    v = validate_record(record(pts, nrm, 0.5, q_raw, source="graspit", vertices=vertices.tolist()))
    assert v.status == "explained"
    assert any("raw torque" in c for c in v.causes), v.causes


@pytest.mark.parametrize("tool_edges", [4, 16])
def test_edge_count_mismatch_is_found(rng: np.random.Generator, tool_edges: int) -> None:
    pts, nrm = sphere_contacts(rng, 4, 3)
    q = simulate(pts, nrm, 0.7, edges=tool_edges)
    v = validate_record(record(pts, nrm, 0.7, q, edges=8, lam=1.0))
    assert v.status == "explained", v
    assert f"number of cone edges: {tool_edges} instead of 8" in v.causes


def test_cosine_weighting_mismatch_is_found() -> None:
    pts = np.array([[0.0, 1.0], [0.3, -1.0]])
    nrm = np.array([[0.3, -1.0], [0.0, 1.0]])
    axis = (pts[1] - pts[0]) / np.linalg.norm(pts[1] - pts[0])
    unit = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    cos = [unit[0] @ axis, unit[1] @ -axis]
    q = simulate(pts, nrm, 0.6, cosine=cos)
    v = validate_record(record(pts, nrm, 0.6, q, lam=1.0))
    assert v.status == "explained"
    assert any("cosine-weighted" in c for c in v.causes), v.causes


@pytest.mark.parametrize("reported", [-1.0, None])
def test_non_force_closure_sign_conventions(reported: float | None) -> None:
    pts = np.array([[1.0, 0.0], [-1.0, 0.0]])
    nrm = np.array([[-1.0, 0.2], [1.0, 0.2]])  # both push upwards a little: no closure at mu=0.1
    value = simulate(pts, nrm, 0.1, include_zero=reported is not None, non_closure=reported)
    assert value < 0
    v = validate_record(record(pts, nrm, 0.1, value, lam=1.0))
    assert v.ours == 0 and not v.force_closure
    assert v.status == "explained"
    word = "reports -1" if reported == -1.0 else "signed facet distance"
    assert any(word in c for c in v.causes), v.causes


def test_two_changes_at_once_are_found_as_a_pair(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 2)
    q = simulate(pts, nrm, 0.5, norm="linf", s=1.0)  # linf and raw torque
    v = validate_record(record(pts, nrm, 0.5, q, lam=4.0, norm="l1"))
    assert v.status == "explained"
    assert any("linf instead of l1" in c and "raw torque" in c for c in v.causes), v.causes


def test_an_arbitrary_error_stays_unexplained(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 2)
    q = simulate(pts, nrm, 0.5)
    v = validate_record(record(pts, nrm, 0.5, 1.37 * q, lam=1.0))
    assert v.status == "unexplained" and not v.causes


# -- tables -------------------------------------------------------------------------------------


def _records(rng: np.random.Generator, k: int) -> list[Record]:
    out = []
    for i in range(k):
        pts, nrm = sphere_contacts(rng, 3, 2)
        out.append(record(pts, nrm, 0.5, simulate(pts, nrm, 0.5), lam=1.0, id=f"g{i}"))
    return out


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_table_round_trip(tmp_path: Path, rng: np.random.Generator, suffix: str) -> None:
    records = _records(rng, 3)
    path = tmp_path / f"table{suffix}"
    write_table(records, path)
    back = read_table(path)
    assert [r.id for r in back] == [r.id for r in records]
    for a, b in zip(records, back, strict=True):
        np.testing.assert_array_equal(a.points, b.points)
        assert a.reported == b.reported
    results = validate(path)
    assert [v.status for v in results] == ["match"] * 3
    text = format_report(results)
    assert "3 match" in text and "g2" in text


def test_validate_in_a_process_pool_equals_serial(rng: np.random.Generator) -> None:
    records = _records(rng, 10)
    serial = validate(records)
    pooled = validate(records, processes=2)
    assert [(v.id, v.ours, v.status) for v in pooled] == [(v.id, v.ours, v.status) for v in serial]


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ({"normals": [[1, 0]], "mu": 0.5, "reported_q": 1}, "missing required field"),
        (
            {"points": [[0, 1]], "normals": [[1, 0]], "mu": 0.5, "reported_q": 1, "colour": 1},
            "unknown field",
        ),
        ({"points": [[0, 1]], "normals": [[1, 0, 0]], "mu": 0.5, "reported_q": 1}, "differ"),
        ({"points": "[[0, 1]", "normals": [[1, 0]], "mu": 0.5, "reported_q": 1}, "JSON"),
        (
            {"points": [[0, 1]], "normals": [[1, 0]], "mu": 0.5, "reported_q": 1, "norm": "l2"},
            "norm",
        ),
        (
            {"points": [[0, 1]], "normals": [[1, 0]], "mu": 0.5, "reported_q": 1, "torque": "x"},
            "torque",
        ),
    ],
)
def test_schema_errors_name_the_row_and_field(row: dict[str, Any], message: str) -> None:
    with pytest.raises(graspopt.InvalidGraspError, match=message) as info:
        Record.from_mapping(row, 7)
    assert "row 7" in str(info.value)


def test_bad_files(tmp_path: Path) -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="does not exist"):
        read_table(tmp_path / "nope.csv")
    (tmp_path / "t.txt").write_text("x")
    with pytest.raises(graspopt.InvalidGraspError, match=r"\.csv or \.json"):
        read_table(tmp_path / "t.txt")
    (tmp_path / "t.json").write_text("{bad")
    with pytest.raises(graspopt.InvalidGraspError, match="not valid JSON"):
        read_table(tmp_path / "t.json")


def test_a_bad_grasp_is_an_error_row_not_a_crash() -> None:
    rec = record([[1.0, 0.0]], [[-1.0, 0.0]], 0.5, 0.1, torque="scaling")  # no torque_scaling
    v = validate_record(rec)
    assert v.status == "error" and "torque_scaling" in v.message


# -- conventions --------------------------------------------------------------------------------


def test_conventions_build_matches_the_simulator(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 3)
    grasp, force_set = conventions.build(
        pts, nrm, 0.5, convention="graspit", norm="l1", edges=4, vertices=2 * pts
    )
    assert grasp.edges == 8
    q = graspopt.quality(grasp, force_set, method="hull").value
    assert math.isclose(q, simulate(pts, nrm, 0.5, edges=8, s=0.5), rel_tol=1e-9, abs_tol=1e-12)


def test_scaled_l1_support_is_the_hull_support(rng: np.random.Generator) -> None:
    factors = rng.uniform(0.2, 1.0, size=3)
    fs = conventions.ScaledL1(factors)
    for scores in rng.normal(size=(20, 3)):
        expected = max(0.0, float(np.max(scores * factors)))
        assert math.isclose(float(fs.support(scores)), expected, rel_tol=1e-12)
        g = fs.maximizer(scores)
        assert float(np.sum(g / factors)) <= 1 + 1e-12
        assert math.isclose(float(scores @ g), expected, rel_tol=1e-12, abs_tol=1e-15)


def test_unknown_convention() -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="graspit"):
        conventions.get_convention("openrave")
    assert conventions.get_convention("GraspIt!").name == "graspit"


# -- shipped example tables ---------------------------------------------------------------------


@pytest.mark.parametrize("name", ["graspit-style.csv", "dexnet-style.json"])
def test_example_tables_validate(name: str) -> None:
    path = EXAMPLES / name
    if not path.exists():
        pytest.skip(f"{path} not written yet")
    results = validate(path)
    assert results and all(v.status in ("match", "explained") for v in results), [
        (v.id, v.status, v.message) for v in results
    ]
    statuses = {v.status for v in results}
    assert "explained" in statuses  # the examples carry deliberate convention mistakes
    json.dumps([v.row() for v in results])
    list(itertools.chain.from_iterable(v.causes for v in results))
