"""GraspNet-1Billion's evaluator, reproduced: every development row, its quirks, the audit, validate.

The rows (tests/data/validation/graspnet-dev.json, with the objects' OBJ and SDF files in
graspnet-dev/) were computed by graspnetAPI's own ``get_grasp_score``; provenance in that folder's
README. Everything else is derived here: analytic SDFs (a sphere, a plane) whose contacts,
normals and scores have closed forms.
"""

from __future__ import annotations

import gzip
import hashlib
import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspopt.cli import main
from graspopt.errors import InvalidGeometryError, InvalidGraspError
from graspopt.io import SdfGrid, read_sdf, write_sdf
from graspopt.research.conventions import DexNetSdf, dexnet_grasps, graspnet_scores
from graspopt.research.conventions._graspnet import GRASPNET_MUS, scan_scores
from graspopt.research.conventions._graspnet_fingers import FLAT_CURVATURE, zero_crossings
from graspopt.research.validation import validate_graspnet
from validation_tables import DATA

TABLE = DATA / "graspnet-dev.json"
OBJECTS = DATA / "graspnet-dev"
POINT_TOL = 1e-6
"""Contact points must agree to 1e-6 m (the table prints 10 digits)."""


def rows_by_object() -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in json.loads(TABLE.read_text()):
        out[row["mesh"].split(".")[0]].append(row)
    return out


ROWS = rows_by_object()


def model_of(stem: str) -> DexNetSdf:
    seed = ROWS[stem][0]["sdf"]["np_random_seed"]
    return DexNetSdf(read_sdf(OBJECTS / f"{stem}.sdf.gz"), seed)


@pytest.fixture(scope="module", params=sorted(ROWS))
def scored(request: Any) -> tuple[list[dict[str, Any]], Any]:
    stem = request.param
    rows = ROWS[stem]
    return rows, graspnet_scores(model_of(stem), np.array([r["grasp"] for r in rows]))


# -- every development row ------------------------------------------------------------------------


def test_every_row_is_reproduced(scored: Any) -> None:
    rows, result = scored
    for k, row in enumerate(rows):
        assert result.scores[k] == row["score"], row["id"]
        assert bool(result.contacts_found[k]) == row["contacts_found"], row["id"]
        for j, contact in enumerate(row["contacts"]):
            assert bool(result.contacts.found[k, j]) == (contact is not None), (row["id"], j)
            if contact is None:
                continue
            gap = np.abs(result.contacts.points[k, j] - contact["point"]).max()
            assert gap <= POINT_TOL, (row["id"], j, gap)
            if result.contacts.planar[k, j]:  # (a 2-point fit is LAPACK's rounding noise)
                normal = result.contacts.normals[k, j]
                assert np.abs(normal - contact["normal"]).max() <= 1e-6, (row["id"], j)


def test_the_conversion_to_dexnet_is_graspnets(scored: Any) -> None:
    rows, result = scored
    g = result.grasps
    for k, row in enumerate(rows):
        d = row["dexnet_grasp"]
        np.testing.assert_allclose(g.centers[k], d["center"], atol=1e-9)
        np.testing.assert_allclose(g.axes[k], d["axis"], atol=1e-9)
        assert g.widths[k] == pytest.approx(d["open_width"], abs=1e-9)
        assert g.approach_angles[k] == pytest.approx(d["approach_angle"], abs=1e-8)


def test_the_copies_are_the_files_graspnet_read() -> None:
    for stem, rows in ROWS.items():
        data = gzip.decompress((OBJECTS / f"{stem}.sdf.gz").read_bytes())
        assert hashlib.sha256(data).hexdigest() == rows[0]["sdf"]["sha256"]
        obj = gzip.decompress((OBJECTS / f"{stem}.obj.gz").read_bytes())
        assert hashlib.sha256(obj).hexdigest() == rows[0]["obj_sha256"]
        grid = read_sdf(OBJECTS / f"{stem}.sdf.gz")
        assert list(grid.dims) == rows[0]["sdf"]["dims"]
        assert grid.dx == pytest.approx(rows[0]["sdf"]["dx"], rel=1e-9)


def test_validate_reports_every_row_match_or_explained(tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "report.csv"
    assert main(["validate", str(TABLE), "--convention", "graspnet", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "unexplained" not in text
    results = validate_graspnet(TABLE)
    assert {v.status for v in results} <= {"match", "explained"}
    rows = [r for stem in ROWS for r in ROWS[stem]]
    by_id = {r["id"]: r for r in rows}
    for v in results:
        assert v.tool_value == by_id[v.id]["score"] == v.reported
        assert (v.status == "match") == (v.cause == "")
    assert out.read_text().count("\n") == len(rows) + 1
    again = tmp_path / "again.csv"
    assert main(["validate", str(TABLE), "--out", str(again)]) == 0  # (recognised as GraspNet's)
    import pandas as pd

    first, second = pd.read_csv(out), pd.read_csv(again)
    assert first.drop(columns="seconds").equals(second.drop(columns="seconds"))
    assert set(second.convention) == {"graspnet"}


# -- the quirks, on analytic fields ---------------------------------------------------------------


def sphere_grid(radius: float = 0.03, dims: int = 60, padding: int = 5) -> SdfGrid:
    """An exact sphere SDF centred at 0, Dex-Net's layout (dx = extent / (dims - 2 padding))."""
    dx = 2 * radius / (dims - 2 * padding)
    origin = np.full(3, -radius - padding * dx)
    axis = origin[0] + dx * np.arange(dims)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    return SdfGrid(np.sqrt(x**2 + y**2 + z**2) - radius, origin, dx)


def grasp_rows(centers: Any, axes: Any, width: float) -> np.ndarray:
    """17-float GraspNet grasps closing along ``axes`` (depth 0: the centre is the translation)."""
    rows = []
    for c, a in zip(np.atleast_2d(centers), np.atleast_2d(axes), strict=True):
        a = np.asarray(a, float) / np.linalg.norm(a)
        helper = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        approach = np.cross(a, helper)
        approach /= np.linalg.norm(approach)
        rotation = np.column_stack([approach, a, np.cross(approach, a)])
        rows.append([0, width, 0.02, 0.0, *rotation.ravel(), *c, 0])
    return np.array(rows)


def test_a_sphere_through_its_centre_scores_the_smallest_mu() -> None:
    grid = sphere_grid()
    directions = np.random.default_rng(5).normal(size=(20, 3))
    result = graspnet_scores(grid, grasp_rows(np.zeros((20, 3)), directions, 0.08))
    assert result.contacts_found.all()
    radii = np.linalg.norm(result.contacts.points, axis=2)
    assert np.abs(radii - 0.03).max() < 0.1 * grid.dx  # (trilinear zero crossings)
    outward = result.contacts.points / radii[:, :, None]
    cosine = np.abs(np.einsum("nki,nki->nk", outward, result.contacts.normals))
    assert cosine.min() > np.cos(np.radians(10))  # (a plane fit over a 1.5-cell stencil)
    assert np.all(result.scores == min(GRASPNET_MUS))


def test_an_offset_chord_needs_the_friction_of_its_angle() -> None:
    grid = sphere_grid()
    radius = 0.03
    axis = np.array([1.0, 0.05, 0.07]) / np.linalg.norm([1.0, 0.05, 0.07])  # (off the grid lines)
    offsets = np.linspace(0.0, 0.8, 9) * radius
    centers = np.column_stack([np.zeros(9), offsets, np.zeros(9)])
    result = graspnet_scores(grid, grasp_rows(centers, [axis] * 9, 0.08))
    distance = np.linalg.norm(np.cross(centers, axis), axis=1)
    angle = np.arcsin(distance / radius)  # the chord's angle to the sphere's normal
    assert result.contacts_found.all()
    # GraspNet's angle is the chord's within its normals' quantisation (a 1.5-cell plane fit) ...
    assert np.abs(np.arctan(result.needed_mu) - angle).max() < np.radians(10)
    # ... and its score the smallest grid value at least the friction that angle needs
    for needed, score in zip(result.needed_mu, result.scores, strict=True):
        passing = [m for m in GRASPNET_MUS if m >= needed]
        assert score == (min(passing) if passing else -1.0), (needed, score)
    assert result.scores[0] == min(GRASPNET_MUS) and result.scores[-1] == -1.0


def test_a_line_along_the_grid_sees_a_piecewise_linear_field_and_passes_through() -> None:
    # trilinear interpolation is linear along a grid axis between nodes: the quadratic fit of
    # three samples half a cell apart has no curvature, so Dex-Net finds no zero crossing
    result = graspnet_scores(sphere_grid(), grasp_rows([[0.0, 0, 0]], [[1.0, 0, 0]], 0.08))
    assert not result.contacts.found[0].any()
    assert result.scores[0] == -1.0


def test_a_linear_field_has_no_zero_crossing() -> None:
    # Dex-Net's quadratic fit returns "no crossing" below 1e-10 curvature: a flat face is passed
    t = np.array([0.0, 0.5, 1.0])
    points = np.stack([np.outer(t, [1.0, 0, 0]) + 10]).repeat(2, axis=0)
    linear = np.array([[0.3, -0.2, -0.7], [0.3, -0.2, -0.7]])
    curved = linear + np.array([0, 0.5, 2.0]) * 4 * FLAT_CURVATURE
    assert np.all(np.isnan(zero_crossings(points, linear)))
    crossing = zero_crossings(points, curved)
    assert np.all(np.isfinite(crossing))
    assert crossing[0, 0] - 10 == pytest.approx(0.3 / 1.0, rel=1e-6)  # (root of the near-line)


def test_a_flat_face_is_passed_through() -> None:
    # a half-space x > 0: the SDF along the closing line is exactly linear, so no finger stops
    dims, dx = 40, 0.001
    origin = np.full(3, -20 * dx)
    x = origin[0] + dx * np.arange(dims)
    values = np.broadcast_to(-x[:, None, None], (dims, dims, dims)).copy()
    grid = SdfGrid(values, origin, dx)
    result = graspnet_scores(grid, grasp_rows([[0.0, 0, 0]], [[1.0, 0, 0]], 0.02))
    assert not result.contacts.found[0].any()
    assert result.scores[0] == -1.0


def test_the_scan_returns_the_last_mu_before_the_first_failure() -> None:
    mus = GRASPNET_MUS
    passed = np.array(
        [
            [True] * 6,
            [True, True, True, False, False, False],
            [False] * 6,
            [True, False, True, True, True, True],  # (the scan stops at the first failure)
        ]
    )
    assert scan_scores(passed, mus).tolist() == [0.2, 0.8, -1.0, 1.2]


# -- inputs ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda g: g[:, :16], r"shape \(n, 17\)"),
        (lambda g: np.where(np.arange(17) == 1, 0.0, g), "width must be positive"),
        (lambda g: np.where(np.arange(17) == 5, 0.9, g), "length 1"),
        (lambda g: np.where(np.arange(17) == 14, np.nan, g), "not finite"),
    ],
)
def test_bad_grasps_are_refused_naming_what(change: Any, message: str) -> None:
    grasps = change(grasp_rows([[0.0, 0, 0]], [[1.0, 0, 0]], 0.05))
    with pytest.raises(InvalidGraspError, match=message):
        graspnet_scores(sphere_grid(), grasps)


def test_sdf_files_round_trip_and_bad_ones_name_the_file(tmp_path: Path) -> None:
    grid = sphere_grid(dims=12, padding=2)
    for name in ("s.sdf", "s.sdf.gz"):
        back = read_sdf(write_sdf(grid, tmp_path / name, digits=17))
        assert np.array_equal(back.values, grid.values)
        assert np.array_equal(back.origin, grid.origin) or np.allclose(back.origin, grid.origin)
    bad = tmp_path / "bad.sdf"
    for text, message in [
        ("2 2\n0 0 0\n1\n" + "0\n" * 8, "nx ny nz"),
        ("2 2 2\n0 0 0\n1\n" + "0\n" * 7, "7 values"),
        ("2 2 2\n0 0 0\n1\n" + "x\n" * 8, "not all numbers"),
    ]:
        bad.write_text(text)
        with pytest.raises(InvalidGraspError, match=r"bad\.sdf"):
            read_sdf(bad)
        with pytest.raises(InvalidGraspError, match=message):
            read_sdf(bad)
    bad.write_text("2 2 2\n0 0 0\n-1\n" + "0\n" * 8)
    with pytest.raises(InvalidGeometryError, match="dx"):
        read_sdf(bad)
    (tmp_path / "broken.sdf.gz").write_bytes(b"\x1f\x8b not gzip")
    with pytest.raises(InvalidGraspError, match="gzip"):
        read_sdf(tmp_path / "broken.sdf.gz")


def test_rows_without_their_objects_are_unreadable_and_the_others_run(tmp_path: Path) -> None:
    rows = json.loads(TABLE.read_text())[:3]
    rows[1] = {**rows[1], "mesh": "missing.ply"}
    rows[2] = {**rows[2], "grasp": [1, 2, 3]}
    table = tmp_path / "t.json"
    table.write_text(json.dumps(rows))
    (tmp_path / "t").mkdir()
    for name in ("bunny.obj.gz", "bunny.sdf.gz"):
        (tmp_path / "t" / name).symlink_to(OBJECTS / name)
    results = validate_graspnet(table)
    assert [v.status for v in results][1:] == ["unreadable", "unreadable"]
    assert results[0].status in ("match", "explained")
    assert "'missing'" in results[1].message and "no OBJ file" in results[1].message
    assert "shape (n, 17)" in results[2].message
    assert main(["validate", str(table), "--convention", "graspnet"]) == 1


def test_dexnet_grasps_take_one_grasp_too() -> None:
    one = grasp_rows([[0.0, 0, 0]], [[0.0, 1.0, 0]], 0.05)[0]
    g = dexnet_grasps(one)
    np.testing.assert_allclose(g.axes, [[0.0, 1.0, 0.0]], atol=1e-15)


# -- graspopt sdf: Dex-Net's layout from a mesh ---------------------------------------------------


def box_sdf(points: np.ndarray, half: np.ndarray) -> np.ndarray:
    """The exact signed distance of an axis-aligned box centred at 0 (negative inside)."""
    q = np.abs(points) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(np.max(q, axis=-1), 0.0)


def test_a_box_grid_has_dexnets_layout_exact_distances_and_signs() -> None:
    import trimesh

    from graspopt.mesh import load_object, signed_distance_grid

    half = np.array([0.02, 0.03, 0.025])
    box = load_object(trimesh.creation.box(2 * half))
    dims, padding = 30, 3
    grid = signed_distance_grid(box, dims=dims, padding=padding)
    assert grid.dims == (dims, dims, dims)
    assert grid.dx == pytest.approx(2 * half.max() / (dims - 2 * padding), rel=1e-12)
    np.testing.assert_allclose(grid.origin + dims / 2 * grid.dx, 0.0, atol=1e-15)  # (centred)
    axis = [grid.origin[k] + grid.dx * np.arange(dims) for k in range(3)]
    cells = np.stack(np.meshgrid(*axis, indexing="ij"), axis=-1)
    exact = box_sdf(cells, half)
    band = np.abs(exact) <= 3 * grid.dx
    np.testing.assert_allclose(grid.values[band], exact[band], atol=1e-9)  # (1e-6 of a cell)
    clear = np.abs(exact) > 1e-9
    assert np.array_equal(grid.values[clear] < 0, exact[clear] < 0)
    far = ~band
    assert np.all(grid.values[far] * np.sign(exact[far]) >= np.abs(exact[far]) - 1e-12)


def test_the_sdf_command_writes_a_file_graspnets_reader_reads(tmp_path: Path) -> None:
    import trimesh

    mesh = tmp_path / "box.stl"
    trimesh.creation.box([0.04, 0.06, 0.05]).export(mesh)
    out = tmp_path / "box.sdf.gz"
    assert main(["sdf", str(mesh), "--out", str(out), "--dims", "20", "--padding", "2"]) == 0
    grid = read_sdf(out)
    assert grid.dims == (20, 20, 20)
    assert grid.values[10, 10, 10] < 0 < grid.values[0, 0, 0]
    assert main(["sdf", str(mesh), "--out", str(tmp_path / "box.txt")]) == 2


def test_graspnet_scores_on_graspopts_sdf_agree_with_graspnet_on_its_own() -> None:
    from graspopt.mesh import signed_distance_grid
    from graspopt.research.validation import graspnet_mesh

    rows = ROWS["fuze"]
    grid = signed_distance_grid(graspnet_mesh(OBJECTS / "fuze.obj.gz"))
    reference = read_sdf(OBJECTS / "fuze.sdf.gz")
    np.testing.assert_allclose(grid.origin, reference.origin, atol=1e-9)
    assert grid.dx == pytest.approx(reference.dx, rel=1e-9)
    result = graspnet_scores(DexNetSdf(grid, 0), np.array([r["grasp"] for r in rows]))
    agree = np.mean(result.scores == np.array([r["score"] for r in rows]))
    assert agree >= 0.95  # (open3d's distances and signs differ from these near a few cells)


def test_an_unseeded_model_is_deterministic() -> None:
    # GraspNet's own unseeded runs draw the cells for lookups past the grid from numpy's global
    # state; graspopt's default takes seed 0, so two runs give one answer
    grid = sphere_grid(dims=20, padding=3)
    one, two = DexNetSdf(grid), DexNetSdf(grid)
    assert np.array_equal(one.surface_sample, two.surface_sample)
    assert np.array_equal(one.surface_sample, DexNetSdf(grid, 0).surface_sample)
    far = np.array([[-5.0, 3.0, 40.0], [25.0, 25.0, 25.0]])  # (past the 20-cell grid)
    assert np.array_equal(one.values(far), two.values(far))
