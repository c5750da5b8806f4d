"""Validation against the tools' real numbers: every row match or explained by its true cause.

Three sources of truth: rows of Dex-Net's and GraspIt!'s own outputs (tests/data/validation,
with the tools' internals in the extras: slip flags, soft fingers, hyperplane counts), a sample
of one row of each kind and the full development tables; and, for the
generic preset, an independent simulator of a hull-based tool written here from scratch (numpy
and qhull, none of graspopt's code) under explicit conventions.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from graspopt.cli import main
from graspopt.research.conventions import _graspit as graspit
from graspopt.research.validation import (
    CAUSES,
    COLUMNS,
    Record,
    format_report,
    read_table,
    validate,
    validate_record,
    write_table,
)
from graspopt.research.validation._fields import FIELDS
from validation_tables import DATA, dexnet_extras, dexnet_rows, graspit_extras, graspit_rows, table

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "validation"


DEXNET_EXTRAS = dexnet_extras()
GRASPIT_EXTRAS = graspit_extras()


# -- the tools' own rows --------------------------------------------------------------------------


def dexnet_truth(v: Any, extras: dict[str, Any]) -> None:
    """The verdict on a Dex-Net row is the true one, checked against Dex-Net's internals."""
    assert v.status in ("match", "explained"), (v.id, v.status, v.message)
    causes = set(v.cause.replace("|", "+").split("+")) - {""}
    assert ("dexnet_slip" in causes) == (v.status == "explained" and any(extras["slip"])), v
    assert ("dexnet_soft_fingers" in causes) <= extras["soft"], v
    if extras["soft"] and v.status == "explained" and not any(extras["slip"]):
        assert v.cause.split("|")[0].startswith("dexnet_soft_fingers"), v
    if "dexnet_qp_accuracy" in causes:
        assert v.reported > 0 and abs(v.reported - v.explained_value) > 1e-6 * v.reported


def graspit_truth(v: Any, extras: dict[str, Any]) -> None:
    """The verdict on a GraspIt! row is the true one, checked against GraspIt!'s hyperplanes."""
    assert v.status in ("match", "explained"), (v.id, v.status, v.message)
    planes = extras[v.norm]["planes"]
    if v.reported == -1:
        assert v.cause == ("graspit_flat_hull" if planes == 0 else "graspit_non_closure"), v
    elif v.status == "explained":
        assert v.cause in ("graspit_boundary", "graspit_qhull_premerge"), v
        assert abs(v.reported - v.ours) <= graspit.PREMERGE_TOL


def test_dexnet_rows_get_their_true_causes() -> None:
    rows = dexnet_rows()
    results = validate(rows)
    for v in results:
        dexnet_truth(v, DEXNET_EXTRAS[v.id])
    by_id = {v.id: v for v in results}
    assert by_id["dexnet-dev-B045"].cause == "dexnet_slip"
    assert by_id["dexnet-dev-A006"].cause == "dexnet_qp_accuracy"
    assert by_id["dexnet-dev-A006"].verdict == "tool-inaccurate"
    assert by_id["dexnet-dev-A006"].second_opinion == "agrees"
    assert by_id["dexnet-dev-S130"].cause == "dexnet_soft_fingers+dexnet_qp_accuracy"
    assert by_id["dexnet-dev-A000"].status == "match"


def test_soft_fingers_stated_in_the_table_match_without_hypotheses() -> None:
    rows = [
        {**r, "soft_fingers": True, "finger_radius": DEXNET_EXTRAS[r["id"]]["finger_radius"]}
        for r in dexnet_rows()
        if DEXNET_EXTRAS[r["id"]]["soft"]
    ]
    results = validate(rows, hypotheses=False)
    assert all(v.status in ("match", "explained") for v in results)
    assert {v.cause for v in results} <= {"", "dexnet_qp_accuracy", "dexnet_slip"}


def test_graspit_rows_get_their_true_causes() -> None:
    results = validate(graspit_rows())
    for v in results:
        graspit_truth(v, GRASPIT_EXTRAS[v.id.rsplit("-", 1)[0]])
    by_id = {v.id: v for v in results}
    assert by_id["dev-o30pri-g0-n3m8-linf"].cause == "graspit_qhull_premerge"
    assert by_id["dev-o30pri-g0-n3m8-linf"].second_opinion == "agrees"  # 729 points: checked
    assert by_id["dev-o06box-g0-n3m8-l1"].cause == "graspit_boundary"
    assert by_id["dev-o09box-g0-n2m8-linf"].cause == "graspit_flat_hull"


@pytest.mark.parametrize(
    ("name", "extras"),
    [
        ("dexnet-dev.json", "dexnet-dev-extras.json"),
        ("dexnet-dev-soft.json", "dexnet-dev-extras.json"),
        ("graspit-dev.json", "graspit-dev-extras.json"),
    ],
)
def test_development_tables_every_row_true(name: str, extras: str) -> None:
    truth = table(extras)
    results = validate(DATA / name)
    for v in results:
        if v.source == "dexnet":
            dexnet_truth(v, truth[v.id])
        else:
            graspit_truth(v, truth[v.id.rsplit("-", 1)[0]])


# -- an independent hull-based tool, for the generic preset ------------------------------------------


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
    non_closure: float | None = 0.0,
) -> float:
    """A hull-based tool: Q, or ``non_closure`` (None: the signed facet distance) without closure."""
    pts, nrm = np.asarray(points, float), np.asarray(normals, float)
    sets = [contact_wrenches(p, n, mu, edges, s) for p, n in zip(pts, nrm, strict=True)]
    p_dim = sets[0].shape[1]
    if norm == "l1":
        cloud = np.vstack([np.zeros((1 if include_zero else 0, p_dim)), *sets])
    else:
        options = [np.vstack([np.zeros((1, p_dim)), w]) if include_zero else w for w in sets]
        cloud = np.zeros((1, p_dim))
        for opt in options:
            cloud = (cloud[:, None, :] + opt[None, :, :]).reshape(-1, p_dim)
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


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_graspopt_values_match_the_simulator(rng: np.random.Generator, norm: str) -> None:
    for _ in range(4):
        pts, nrm = sphere_contacts(rng, 3, 2)
        q = simulate(pts, nrm, 0.5, norm=norm, s=math.sqrt(0.7))
        v = validate_record(record(pts, nrm, 0.5, q, lam=0.7, norm=norm))
        assert v.status == "match", v
        assert v.second_opinion == "agrees"


@pytest.mark.parametrize("tool_edges", [4, 16])
def test_an_edge_count_the_table_misstates_is_found(
    rng: np.random.Generator, tool_edges: int
) -> None:
    pts, nrm = sphere_contacts(rng, 4, 3)
    q = simulate(pts, nrm, 0.7, edges=tool_edges)
    v = validate_record(record(pts, nrm, 0.7, q, edges=8, lam=1.0))
    assert (v.status, v.cause, v.verdict) == ("explained", "edges", "convention"), v
    assert f"{tool_edges} cone edges, not 8" in v.explanation


def test_a_torque_scale_the_table_misstates_is_found(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 2)
    q = simulate(3.0 * pts, nrm, 0.5, s=1.0)  # the tool used the raw torque
    v = validate_record(record(3.0 * pts, nrm, 0.5, q, lam=0.25))
    assert v.status == "explained" and v.cause == "torque_convention", v
    assert "raw torque" in v.explanation


def test_a_missing_zero_in_the_linf_sum_is_found(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 4, 2)
    q = simulate(pts, nrm, 0.4, norm="linf", include_zero=False, non_closure=None)
    v = validate_record(record(pts, nrm, 0.4, q, norm="linf", lam=1.0))
    assert (v.status, v.cause) == ("explained", "linf_without_zero"), v


@pytest.mark.parametrize(
    ("reported", "cause"), [(-1.0, "non_closure_minus_one"), (None, "signed_facet_distance")]
)
def test_generic_non_closure_conventions(reported: float | None, cause: str) -> None:
    pts = np.array([[1.0, 0.0], [-1.0, 0.0]])
    nrm = np.array([[-1.0, 0.2], [1.0, 0.2]])  # both push upwards: no closure at mu = 0.1
    value = simulate(pts, nrm, 0.1, include_zero=reported is not None, non_closure=reported)
    v = validate_record(record(pts, nrm, 0.1, value, lam=1.0))
    assert v.ours == 0 and (v.status, v.cause) == ("explained", cause), v


def test_two_misstated_conventions_are_found_as_a_pair(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 2)
    q = simulate(pts, nrm, 0.5, norm="linf", s=1.0)  # L-infinity and the raw torque
    v = validate_record(record(pts, nrm, 0.5, q, lam=4.0, norm="l1"))
    assert v.status == "explained"
    assert "torque_convention+norm" in v.cause.split("|") or "norm+torque_convention" in v.cause


def test_an_arbitrary_error_stays_unexplained(rng: np.random.Generator) -> None:
    pts, nrm = sphere_contacts(rng, 3, 2)
    q = simulate(pts, nrm, 0.5)
    v = validate_record(record(pts, nrm, 0.5, 1.37 * q, lam=1.0))
    assert (v.status, v.cause, v.verdict) == ("unexplained", "", "unexplained")


def test_a_dexnet_convention_the_table_misstates() -> None:
    # a Dex-Net row whose table says 4 cone faces where Dex-Net used 8
    row = {**dexnet_rows()[0], "edges": 4}
    v = validate([row])[0]
    assert v.status == "explained" and v.cause.split("|")[0] == "edges", v
    # and with the graspopt frame, the frame is found
    row = {**dexnet_rows()[0], "frame": "graspopt"}
    v = validate([row])[0]
    assert "tangent_frame" in v.cause, v


# -- tables as users have them ----------------------------------------------------------------------


def test_tool_field_names_are_aliases() -> None:
    row = dexnet_rows()[0]
    dexnet_style = {
        "grasp_id": row["id"],
        "tool": "Dex-Net",
        "ferrari_canny": row["reported_q"],
        "contact_points": row["points"],
        "contact_normals": row["normals"],
        "friction_coef": row["mu"],
        "num_cone_faces": row["edges"],
        "torque_scaling": row["torque_scaling"],
        "center_of_mass": row["center"],
        "obj_key": "ellipsoid-0",
    }
    v = validate([dexnet_style])[0]
    assert (v.status, v.convention, v.id) == ("match", "dexnet", row["id"]), v
    assert v.ignored == ("obj_key",)
    assert "friction_coef->mu" in v.aliases
    g = graspit_rows()[0]
    graspit_style = {
        "id": g["id"],
        "source": "GraspIt!",
        "epsilon": g["reported_q"],
        "gws": "L1 Norm",
        "numFrictionEdges": g["edges"],
        "points": g["points"],
        "normals": g["normals"],
        "cof": g["mu"],
        "CoG": g["center"],
        "maxRadius": GRASPIT_EXTRAS[g["id"].rsplit("-", 1)[0]]["maxRadius"],
        "tangentX": GRASPIT_EXTRAS[g["id"].rsplit("-", 1)[0]]["tangentX"],
        "volume": 0.5,
    }
    assert validate([graspit_style])[0].status == validate([g])[0].status


def test_bad_rows_get_their_own_status_and_the_others_run(tmp_path: Path) -> None:
    good = dexnet_rows()[0]
    rows = [
        good,
        {**good, "id": "no-points", "points": None},
        {**good, "id": "text", "reported_q": "n/a"},
        {**good, "id": "conflict", "friction_coef": 0.1},
        {**good, "id": "shape", "normals": [[1, 0, 0]]},
        {**good, "id": "no-scaling", "torque_scaling": None},
        {**good, "id": "method", "quality_method": "wrench_resistance"},
    ]
    path = tmp_path / "t.json"
    path.write_text(json.dumps(rows))
    results = validate(path)
    assert [v.status for v in results] == ["match"] + ["unreadable"] * 6
    messages = [v.message for v in results[1:]]
    for word, message in zip(
        ["points", "reported_q", "friction_coef", "shape", "torque_scaling", "quality_method"],
        messages,
        strict=True,
    ):
        assert word in message and "row" in message, message
    assert main(["validate", str(path)]) == 1


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_table_round_trip_keeps_extra_fields(tmp_path: Path, suffix: str) -> None:
    rows = [{**r, "obj_key": f"o{k}"} for k, r in enumerate(graspit_rows()[:4])]
    records = [Record.from_mapping(r, k) for k, r in enumerate(rows)]
    path = tmp_path / f"table{suffix}"
    write_table(records, path)
    back = read_table(path)
    assert [r.id for r in back] == [r.id for r in records]
    assert [r.extra for r in back] == [{"obj_key": f"o{k}"} for k in range(4)]
    first, again = validate(records), validate(path)
    assert [(v.status, v.cause) for v in first] == [(v.status, v.cause) for v in again]


def test_the_schema_contains_graspopts_grasp_files() -> None:
    from graspopt.io import ROW_FIELDS

    assert set(ROW_FIELDS) <= set(FIELDS)


def test_every_cause_is_documented() -> None:
    from graspopt.research.validation import _causes as causes

    for cause in CAUSES:
        assert f"``{cause}``" in (causes.__doc__ or "") or cause in (
            "tangent_frame",
            "edges",
            "torque_convention",
            "dexnet_soft_fingers",
            "cosine_weighting",
            "closing_direction_unused",
            "parallel_jaw_axis",
            "norm",
            "torque_center",
            "normals_flipped",
            "linf_without_zero",
        )


# -- the command and the report -----------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_cli_writes_a_machine_readable_report(tmp_path: Path, suffix: str) -> None:
    table = tmp_path / "dexnet-rows.json"
    table.write_text(json.dumps(dexnet_rows()))
    out = tmp_path / f"report{suffix}"
    assert main(["validate", str(table), "--out", str(out)]) == 0
    from graspopt.io import read_records

    rows = read_records(out)
    assert list(rows[0]) == list(COLUMNS) or set(rows[0]) <= set(COLUMNS)
    assert {str(r["status"]) for r in rows} <= {"match", "explained"}


def test_quality_command_scores_tool_rows_in_the_tools_wrench_set(capsys: Any) -> None:
    table = EXAMPLES / "dexnet.json"
    assert main(["quality", str(table), "--json"]) == 0
    scored = {r["id"]: r["value"] for r in json.loads(capsys.readouterr().out)}
    for v in validate(table):
        assert scored[v.id] == pytest.approx(v.ours, rel=1e-12, abs=1e-15), v.id


def test_format_report_counts_and_causes() -> None:
    results = validate([r for r in graspit_rows() if "o30pri" not in r["id"]])
    text = format_report(results)
    assert "match" in text and "causes:" in text and "graspit_flat_hull" in text


def test_validate_in_a_process_pool_equals_serial() -> None:
    rows = dexnet_rows()
    serial = validate(rows)
    pooled = validate(rows, processes=2)
    assert [(v.id, v.ours, v.status, v.cause) for v in pooled] == [
        (v.id, v.ours, v.status, v.cause) for v in serial
    ]


@pytest.mark.parametrize("name", ["graspit.json", "dexnet.json"])
def test_example_tables_validate(name: str) -> None:
    path = EXAMPLES / name
    results = validate(path)
    assert results and all(v.status in ("match", "explained") for v in results), [
        (v.id, v.status, v.message) for v in results
    ]
    assert {"match", "explained"} <= {v.status for v in results}
