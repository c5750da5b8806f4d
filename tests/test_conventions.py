"""The presets rebuild each tool's own wrench set, element by element, and its numbers.

The reference data are the tools' own outputs (tests/data/validation, copied from the real runs
of Dex-Net's and GraspIt!'s code): Dex-Net's first tangents, slip flags, cosine factors and grasp
matrix; GraspIt!'s ``tangentX``, ``maxRadius`` and per-contact wrenches. Each comparison is
paired with a control showing that it fails when the frame, the torque scaling or the edge order
is off.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt.core._wrench import primitive_wrenches
from graspopt.research import conventions
from graspopt.research.conventions import _frames as frames
from graspopt.research.conventions import _graspit as graspit
from tolerances import TOOL_QUALITY, TOOL_WRENCH
from validation_tables import (
    DEXNET_SAMPLE,
    GRASPIT_SAMPLE,
    dexnet_extras,
    dexnet_rows,
    graspit_extras,
    graspit_rows,
)

DEXNET_ROWS = {r["id"]: r for r in dexnet_rows()}
DEXNET_EXTRAS = {i: dexnet_extras()[i] for i in DEXNET_SAMPLE}
GRASPIT_ROWS = {r["id"]: r for r in graspit_rows()}
GRASPIT_EXTRAS = {i: graspit_extras()[i] for i in GRASPIT_SAMPLE}


def dexnet_fields(row_id: str) -> dict[str, Any]:
    """A Dex-Net row, with the soft-finger configuration the tool ran with (from its extras)."""
    extras = DEXNET_EXTRAS[row_id]
    fields = dict(DEXNET_ROWS[row_id])
    if extras["soft"]:
        fields.update(soft_fingers=True, finger_radius=extras["finger_radius"])
    return fields


def dexnet_tool(row_id: str, **changes: Any) -> conventions.ToolGrasp:
    preset = conventions.get_convention("dexnet")
    return preset.build(preset.resolve({**dexnet_fields(row_id), **changes}))


def graspit_tool(row_id: str, **changes: Any) -> conventions.ToolGrasp:
    preset = conventions.get_convention("graspit")
    return preset.build(preset.resolve({**GRASPIT_ROWS[row_id], **changes}))


def mismatch(ours: np.ndarray, theirs: np.ndarray) -> float:
    """Largest element difference relative to the largest element of the tool's array."""
    return float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs)))


WITH_MATRIX = [k for k, v in DEXNET_EXTRAS.items() if "wrenches" in v]


# -- Dex-Net ------------------------------------------------------------------------------------


@pytest.mark.parametrize("row_id", sorted(DEXNET_EXTRAS))
def test_dexnet_frame_is_its_1000_angle_search(row_id: str) -> None:
    normals_in = -np.asarray(DEXNET_ROWS[row_id]["normals"], dtype=float)
    t1 = frames.dexnet_tangents(normals_in)
    assert mismatch(t1, np.asarray(DEXNET_EXTRAS[row_id]["t1"])) <= TOOL_WRENCH.rtol


def test_dexnet_frame_is_not_the_projection_of_x() -> None:
    # the control: the exact projection of x-hat is a different frame (up to pi/1000 away)
    gaps = []
    for row_id, extras in DEXNET_EXTRAS.items():
        normals_in = -np.asarray(DEXNET_ROWS[row_id]["normals"], dtype=float)
        gaps.append(mismatch(frames.x_projection_tangents(normals_in), np.asarray(extras["t1"])))
    assert max(gaps) > 1e-4


@pytest.mark.parametrize("row_id", sorted(DEXNET_EXTRAS))
def test_dexnet_slip_flags_and_cosines(row_id: str) -> None:
    tool = dexnet_tool(row_id)
    extras = DEXNET_EXTRAS[row_id]
    assert tool.slipping.tolist() == extras["slip"]
    cos = conventions.cosine_factors(tool.spec.normals, tool.spec.approach)
    np.testing.assert_allclose(cos, extras["cosine"], rtol=0, atol=1e-15)


@pytest.mark.parametrize("row_id", sorted(WITH_MATRIX))
def test_dexnet_grasp_matrix_element_by_element(row_id: str) -> None:
    tool = dexnet_tool(row_id)
    theirs = np.asarray(DEXNET_EXTRAS[row_id]["wrenches"])  # 6 x columns, Dex-Net's order
    assert tool.wrenches.T.shape == theirs.shape
    assert mismatch(tool.wrenches.T, theirs) <= TOOL_WRENCH.rtol


@pytest.mark.parametrize("row_id", sorted(WITH_MATRIX))
def test_the_grasp_and_force_set_are_the_tool_wrench_set(row_id: str) -> None:
    tool = dexnet_tool(row_id)
    if tool.is_finite_set:
        pytest.skip("soft-finger torsion columns: a finite set, not a Grasp")
    grasp, force_set = tool
    cos = np.asarray(DEXNET_EXTRAS[row_id]["cosine"])
    w = primitive_wrenches(grasp) * cos[:, None, None]
    theirs = np.asarray(DEXNET_EXTRAS[row_id]["wrenches"])
    assert mismatch(w.reshape(-1, 6).T, theirs) <= TOOL_WRENCH.rtol
    expected = "l1" if np.all(cos == 1) else "l1-scaled"
    assert force_set.name == expected


@pytest.mark.parametrize(
    "change",
    [
        {"frame": "x_projection"},
        {"frame": "graspopt"},
        {"torque_scaling": None},  # replaced below by 1.01 x the value
        {"edges_rolled": True},
    ],
    ids=["x-projection frame", "graspopt frame", "torque scaling", "edge order"],
)
def test_dexnet_matrix_comparison_fails_when_a_convention_is_off(change: dict[str, Any]) -> None:
    row_id = "dexnet-dev-A000"
    theirs = np.asarray(DEXNET_EXTRAS[row_id]["wrenches"])
    if "edges_rolled" in change:
        w = dexnet_tool(row_id).wrenches.reshape(4, 8, 6)
        ours = np.roll(w, 1, axis=1).reshape(-1, 6).T
    elif "torque_scaling" in change:
        scaling = 1.01 * DEXNET_ROWS[row_id]["torque_scaling"]
        ours = dexnet_tool(row_id, torque_scaling=scaling).wrenches.T
    else:
        ours = dexnet_tool(row_id, **change).wrenches.T
    assert mismatch(ours, theirs) > 1e3 * TOOL_WRENCH.rtol


def test_dexnet_soft_fingers_append_torsion_columns_last() -> None:
    tool = dexnet_tool("dexnet-dev-S130")
    n, m = 2, 8
    assert tool.wrenches.shape == (n * m + 2 * n, 6)
    assert tool.free.tolist() == [False] * (n * m) + [True] * (2 * n)
    torsion = tool.wrenches[n * m :]
    np.testing.assert_allclose(torsion[:n], -torsion[n:], rtol=0, atol=0)
    assert np.all(torsion[:, :3] == 0)


@pytest.mark.parametrize(
    "row_id", ["dexnet-dev-A000", "dexnet-dev-A001", "dexnet-dev-A004", "dexnet-dev-B047"]
)
def test_graspopt_quality_on_the_dexnet_set_is_dexnet_q(row_id: str) -> None:
    grasp, force_set = dexnet_tool(row_id)
    q = graspopt.quality(grasp, force_set).value
    TOOL_QUALITY.assert_close(q, DEXNET_ROWS[row_id]["reported_q"], row_id)


def test_dexnet_torque_scaling_fallback_from_the_bounding_box() -> None:
    fields = dexnet_fields("dexnet-dev-A001")
    fields.pop("torque_scaling")
    box_max = [0.04, 0.08, 0.05]
    spec = conventions.get_convention("dexnet").resolve({**fields, "bounding_box_max": box_max})
    assert spec.lam == pytest.approx((1 / 0.05) ** 2, rel=1e-14)
    assert "torque_scaling" in spec.filled
    vertices = [[-0.01, -0.02, 0.0], [0.04, 0.08, 0.05], [0.0, 0.0, -0.03]]
    spec = conventions.get_convention("dexnet").resolve({**fields, "vertices": vertices})
    assert spec.lam == pytest.approx((1 / 0.05) ** 2, rel=1e-14)
    with pytest.raises(graspopt.InvalidGraspError, match="bounding"):
        conventions.get_convention("dexnet").resolve(fields)


# -- GraspIt! -----------------------------------------------------------------------------------


def graspit_ids() -> list[str]:
    return sorted(GRASPIT_EXTRAS)


def graspit_row(grasp_id: str) -> str:
    return f"{grasp_id}-l1"


@pytest.mark.parametrize("grasp_id", graspit_ids())
def test_graspit_frame_is_n_cross_x(grasp_id: str) -> None:
    normals = np.asarray(GRASPIT_ROWS[graspit_row(grasp_id)]["normals"], dtype=float)
    theirs = np.asarray(GRASPIT_EXTRAS[grasp_id]["tangentX"], dtype=float)
    assert np.max(np.abs(frames.graspit_tangents(normals) - theirs)) <= TOOL_WRENCH.rtol


@pytest.mark.parametrize("grasp_id", graspit_ids())
def test_graspit_max_radius_and_centre_from_the_mesh(grasp_id: str) -> None:
    row = GRASPIT_ROWS[graspit_row(grasp_id)]
    rho = conventions.max_radius(row["vertices"], row["center"])
    assert rho == pytest.approx(GRASPIT_EXTRAS[grasp_id]["maxRadius"], rel=1e-14)
    # the objects are convex: their faces are the hull's triangles; GraspIt!'s default CoG is
    # the area-weighted centroid of the surface
    from scipy.spatial import ConvexHull

    faces = ConvexHull(np.asarray(row["vertices"])).simplices.tolist()
    centre = conventions.surface_centroid(row["vertices"], faces)
    np.testing.assert_allclose(centre, row["center"], rtol=1e-12, atol=1e-9)
    spec = conventions.get_convention("graspit").resolve(
        {k: v for k, v in row.items() if k != "center"} | {"faces": faces}
    )
    assert "center" in spec.filled and "max_radius" in spec.filled
    assert spec.lam == pytest.approx(rho**-2, rel=1e-9)
    # without faces: the surface of the vertices' hull (the mesh of a convex object)
    no_faces = conventions.get_convention("graspit").resolve(
        {k: v for k, v in row.items() if k != "center"}
    )
    np.testing.assert_allclose(no_faces.center, row["center"], rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("grasp_id", graspit_ids())
def test_graspit_wrenches_element_by_element(grasp_id: str) -> None:
    tool = graspit_tool(graspit_row(grasp_id))
    theirs = [np.asarray(w) for w in GRASPIT_EXTRAS[grasp_id]["wrenches"]]
    ours = tool.contact_sets()
    assert [w.shape for w in ours] == [w.shape for w in theirs]
    for mine, tool_w in zip(ours, theirs, strict=True):
        assert mismatch(mine, tool_w) <= TOOL_WRENCH.rtol


@pytest.mark.parametrize(
    "change",
    [{"frame": "graspopt"}, {"frame": "dexnet"}, {"max_radius": "scaled"}, {"roll": True}],
    ids=["graspopt frame", "dexnet frame", "torque scale", "edge order"],
)
def test_graspit_comparison_fails_when_a_convention_is_off(change: dict[str, Any]) -> None:
    grasp_id = "dev-o17pol-g1-n3m8"
    row = GRASPIT_ROWS[graspit_row(grasp_id)]
    theirs = np.vstack([np.asarray(w) for w in GRASPIT_EXTRAS[grasp_id]["wrenches"]])
    if "roll" in change:
        w = graspit_tool(graspit_row(grasp_id)).wrenches.reshape(3, 8, 6)
        ours = np.roll(w, 1, axis=1).reshape(-1, 6)
    elif "max_radius" in change:
        scaled = 1.01 * GRASPIT_EXTRAS[grasp_id]["maxRadius"]
        ours = graspit_tool(graspit_row(grasp_id), max_radius=scaled).wrenches
    else:
        ours = graspit_tool(graspit_row(grasp_id), **change).wrenches
    assert row["edges"] == 8
    assert mismatch(ours, theirs) > 1e3 * TOOL_WRENCH.rtol


@pytest.mark.parametrize("row_id", sorted(GRASPIT_ROWS))
def test_graspopt_quality_on_the_graspit_set_is_its_epsilon(row_id: str) -> None:
    tool = graspit_tool(row_id)
    result = graspopt.quality(*tool)
    reported = GRASPIT_ROWS[row_id]["reported_q"]
    number = conventions.get_convention("graspit").tool_number(tool, result)
    if reported == -1:
        assert number.value == -1 and not result.force_closure
    elif not result.force_closure:
        assert 0 < reported < 1e-9  # a boundary grasp: GraspIt!'s rounding-size epsilon
    elif "o30pri" in row_id and row_id.endswith("linf"):
        assert abs(reported - result.value) < graspit.PREMERGE_TOL
    else:
        TOOL_QUALITY.assert_close(result.value, reported, row_id)


def test_two_contacts_are_a_flat_set_for_both_tools() -> None:
    tool = graspit_tool("dev-o09box-g0-n2m8-l1")
    assert conventions.affine_dimension(tool.wrenches) < 6
    assert GRASPIT_EXTRAS["dev-o09box-g0-n2m8"]["l1"]["planes"] == 0  # qhull failed in GraspIt!
    dex = dexnet_tool("dexnet-dev-D105")
    assert conventions.get_convention("dexnet").tool_number(dex, dex.quality()).rule == (
        "dexnet_flat_hull"
    )


# -- presets fill what is missing and never override ---------------------------------------------


def test_presets_never_override_stated_fields() -> None:
    fields = dexnet_fields("dexnet-dev-B047")
    spec = conventions.get_convention("dexnet").resolve(
        {**fields, "cosine_weighted": False, "slip_check": False, "edges": 16, "frame": "graspit"}
    )
    assert (spec.cosine_weighted, spec.slip_check, spec.edges, spec.frame) == (
        False,
        False,
        16,
        "graspit",
    )
    bare = {k: v for k, v in fields.items() if k not in ("normals_point", "cosine_weighted")}
    silent = conventions.get_convention("dexnet").resolve(bare)
    assert {"cosine_weighted", "slip_check", "frame", "normals_point"} <= set(silent.filled)
    assert silent.cosine_weighted and silent.slip_check  # Dex-Net's, from in_direction
    stated_in = conventions.get_convention("dexnet").resolve(
        {**fields, "normals": (-np.asarray(fields["normals"])).tolist(), "normals_point": "in"}
    )
    np.testing.assert_allclose(stated_in.normals, -np.asarray(fields["normals"]))


def test_a_stated_tangent_overrides_the_frame_rule() -> None:
    fields = dexnet_fields("dexnet-dev-A000")
    t1 = np.asarray(DEXNET_EXTRAS["dexnet-dev-A000"]["t1"])
    tool = conventions.get_convention("graspopt").build(
        conventions.get_convention("graspopt").resolve(
            {
                **fields,
                "normals_point": "out",
                "tangent": t1.tolist(),
                "torque": "scaling",
            }
        )
    )
    theirs = np.asarray(DEXNET_EXTRAS["dexnet-dev-A000"]["wrenches"])
    assert mismatch(tool.wrenches.T, theirs) <= TOOL_WRENCH.rtol


def test_graspopt_grasp_files_give_the_same_grasp(tmp_path: Path) -> None:
    from graspopt.io import read_grasps, write_grasps

    g = graspopt.Grasp(
        [[1, 0, 0], [-1, 0.2, 0], [0, 1, 0.1]],
        [[-1, 0, 0], [1, 0, 0], [0, -1, 0]],
        mu=[0.4, 0.5, 0.6],
        contact="soft",
        torsion=0.1,
        cone="exact",
        edges=6,
        lam=0.7,
        center=[0.1, 0, 0],
        tangent=[[0, 1, 0], [0, 0, 1], [1, 0, 0]],
    )
    path = write_grasps([g], tmp_path / "g.json", ids=["a"])
    from graspopt.research.validation import read_table

    record = read_table(path, reported_required=False)[0]
    built = conventions.build(**record.fields).grasp
    assert built is not None
    assert built.to_dict() == read_grasps(path).grasps[0].to_dict() == g.to_dict()


def test_unknown_convention_names_the_presets() -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="graspit"):
        conventions.get_convention("openrave")
    assert conventions.get_convention("Dex-Net").name == "dexnet"


def test_dexnet_zero_for_a_q_its_qps_cannot_resolve() -> None:
    from graspopt.methods._result import QualityResult

    tool = dexnet_tool("dexnet-dev-A000")
    preset = conventions.get_convention("dexnet")

    def closure(q: float) -> QualityResult:
        return QualityResult(q, q, q, True, "l1", "exact")

    tol = conventions.MATCH
    assert [f.cause for f in preset.explain(0.0, tool, closure(2e-4), tol)] == [
        "dexnet_qp_accuracy"
    ]
    assert preset.explain(0.0, tool, closure(1e-3), tol) == []  # Q**2 = 1e-6 > cvxopt's 1e-7
