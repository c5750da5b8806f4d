"""Suites, studies, summaries, export, the compare and validate commands, and Dask scale-out."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.stats import gmean

import graspopt
from graspopt import MissingDependencyError, examples
from graspopt.cli import main
from graspopt.research import study
from tolerances import EXACT_VS_HULL, ORDERING

pd = pytest.importorskip("pandas")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "validation"
SOLVER_RTOL = {"clarabel": 1e-7, "osqp": 1e-6, "highs": 1e-9}
"""Relative agreement of the exact method run on each backend with the closed-form reference."""


# -- suites -------------------------------------------------------------------------------------


def test_random_suites_are_named_seeded_and_shaped() -> None:
    a = study.suite("spatial-4x8", count=3)
    b = study.suite("spatial-4x8", count=3)
    assert len(a) == 3 * len(study.MU_VALUES)
    assert all(g.n_contacts == 4 and g.edges == 8 and g.dim == 3 for g in a.grasps)
    assert sorted({float(g.mu[0]) for g in a.grasps}) == sorted(study.MU_VALUES)
    for ga, gb in zip(a.grasps, b.grasps, strict=True):
        np.testing.assert_array_equal(ga.points, gb.points)
    other = study.suite("spatial-4x8", count=3, seed=1)
    assert not np.array_equal(other.grasps[0].points, a.grasps[0].points)
    one_mu = study.suite("planar-5-mu0.25", count=2)
    assert [g.n_contacts for g in one_mu.grasps] == [5, 5]
    assert all(g.dim == 2 and np.all(g.mu == 0.25) for g in one_mu.grasps)
    assert len(set(study.suite("random").ids)) == len(study.suite("random"))


def test_planner_suite_holds_the_planner_candidates() -> None:
    s = study.suite("planner-two-jaw")
    expected = sum(
        len(graspopt.plan(coords, "two-jaw", method="hull").candidates)
        for coords in study.PLANNER_POLYGONS.values()
    )
    assert len(s) == expected > 0
    assert all(g.dim == 2 for g in s.grasps)


def test_file_suite_reads_the_validation_schema() -> None:
    s = study.suite(str(EXAMPLES / "graspit.json"))  # GraspIt! rows, built with its preset
    assert len(s) == 10 and s.ids[0] == "dev-o01box-g0-n4m8-l1"
    assert [g.edges for g in s.grasps][-1] == 6
    from graspopt.research.conventions import graspit_tangents

    g = s.grasps[0]
    np.testing.assert_allclose(g.tangent, graspit_tangents(g.normals), atol=1e-15)


def test_unknown_suite_lists_the_names() -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="spatial-NxM"):
        study.suite("cubes-7")


# -- studies ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small() -> study.Suite:
    return study.suite("default", count=1)


def test_study_table_is_tidy_and_errors_are_against_the_reference(small: study.Suite) -> None:
    df = study.run_study(small, methods="exact,sampled,hull", norms="l1", directions=40)
    assert list(df.columns) == list(study.COLUMNS)
    assert len(df) == 3 * len(small)
    np.testing.assert_allclose(df["error"], df["value"] - df["reference"])
    first = df.iloc[0]
    grasp = dict(small)[first["grasp"]]
    ref = graspopt.quality(grasp, "l1").value
    assert first["reference"] == ref
    hull = df[df.method == "hull"].set_index("grasp")
    exact = df[df.method == "exact"].set_index("grasp")
    for gid in exact.index:
        EXACT_VS_HULL.assert_close(exact.loc[gid, "value"], hull.loc[gid, "value"], gid)
    sampled = df[df.method == "sampled"]
    assert (sampled["value"] >= sampled["reference"] * (1 - ORDERING) - 1e-12).all()
    assert (df["seconds"] > 0).all()


@pytest.mark.parametrize("solver", sorted(SOLVER_RTOL))
def test_exact_on_each_backend_agrees_with_the_closed_forms(
    small: study.Suite, solver: str
) -> None:
    if solver not in graspopt.available_solvers():
        pytest.skip(f"{solver} not installed")
    df = study.run_study(small, methods="exact", solvers=[solver])
    assert set(df["solver"]) == {solver}
    assert (df["status"] != "error").all(), df["message"].tolist()
    assert (df["verdict"] != "disagrees").all()
    tol, judged = SOLVER_RTOL[solver], df["reference"] > 0  # (Q = 0 has no relative error)
    assert (df.loc[judged, "rel_error"] <= tol).all(), df[["grasp", "rel_error"]]
    assert (df.loc[~judged, "abs_error"] <= tol * df.loc[~judged, "scale"]).all()
    assert df.loc[~judged, "rel_error"].isna().all()


def test_hull_ignores_solvers_and_tolerances(small: study.Suite) -> None:
    runs = study.plan_runs(
        small, methods=["hull", "exact"], solvers=["highs", "clarabel"], tolerances=[1e-9, 1e-4]
    )
    per_grasp = len(runs) / len(small)
    assert per_grasp == 1 + 2 * 2


def test_failures_are_rows_not_crashes() -> None:
    cone = examples.sphere_tetrahedron().replace(cone="exact")
    df = study.run_study(study.Suite("cones", (cone,), ("cone",)), methods="hull,exact")
    assert df.loc[0, "status"] == "error"  # the hull needs polyhedral cones
    assert "InvalidGraspError" in df.loc[0, "message"] and "polyhedral" in df.loc[0, "message"]
    assert df.loc[1, "status"] != "error"
    summary = study.summarize(df)
    assert float(summary.xs("hull", level="method")["success_rate"].iloc[0]) == 0.0


def test_unknown_solver_and_method_fail_before_running(small: study.Suite) -> None:
    with pytest.raises(graspopt.SolverNotFoundError, match="installed"):
        study.run_study(small, solvers=["gurobi-9"])
    with pytest.raises(graspopt.InvalidGraspError, match="method"):
        study.run_study(small, methods="magic")


def test_process_pool_study_equals_serial(small: study.Suite) -> None:
    serial = study.run_study(small, methods="exact")
    pooled = study.run_study(small, methods="exact", processes=2)
    pd.testing.assert_series_equal(serial["value"], pooled["value"])
    pd.testing.assert_series_equal(serial["status"], pooled["status"])


# -- summary ------------------------------------------------------------------------------------


def _synthetic() -> Any:
    rows = []
    for solver, times, errors in [
        ("fast", [0.001, 0.002, 0.004], [0.0, 1e-9, 1e-3]),
        ("slow", [0.010, 0.020, 0.040], [0.0, 0.0, 0.0]),
    ]:
        for k, (t, e) in enumerate(zip(times, errors, strict=True)):
            rows.append(
                {
                    "grasp": f"g{k}",
                    "norm": "l1",
                    "method": "exact",
                    "solver": solver,
                    "tol": "-",
                    "seconds": t,
                    "status": "optimal",
                    "value": 1.0 + e,
                    "reference": 1.0,
                    "error": e,
                    "abs_error": e,
                    "rel_error": e,
                    "scale": 1e-3,  # (so that no error passes by the absolute tolerance)
                    "certified": True,
                    "verdict": "agrees",
                }
            )
    return pd.DataFrame(rows)


def test_summary_matches_hand_computation() -> None:
    df = _synthetic()
    summary = study.summarize(df, rtol=1e-6, shift=0.0).reset_index().set_index("solver")
    assert summary.loc["fast", "success_rate"] == pytest.approx(100 * 2 / 3)
    assert summary.loc["slow", "success_rate"] == 100.0
    slowest = 0.040
    charged = [0.001, 0.002, study.FAIL_TIME_FACTOR * slowest]
    assert summary.loc["fast", "time_sgm"] == pytest.approx(gmean(charged))
    assert summary.loc["slow", "time_sgm"] == pytest.approx(gmean([0.01, 0.02, 0.04]))
    best = min(summary["time_sgm"])
    assert summary["time_ratio"].min() == pytest.approx(1.0)
    assert summary.loc["fast", "time_ratio"] == pytest.approx(
        summary.loc["fast", "time_sgm"] / best
    )
    assert summary.loc["fast", "time_raw"] == pytest.approx(gmean([0.001, 0.002, 0.004]))
    assert summary.loc["fast", "error_p50"] == pytest.approx(1e-9)
    assert summary.loc["fast", "error_max"] == pytest.approx(1e-3)
    text = study.format_summary(study.summarize(df))
    assert "fast" in text and "success %" in text


def test_shifted_geometric_mean() -> None:
    values = [0.5, 2.0, 8.0]
    assert study.shifted_geometric_mean(values, 0.0) == pytest.approx(2.0)
    shift = 0.25
    expected = math.prod(v + shift for v in values) ** (1 / 3) - shift
    assert study.shifted_geometric_mean(values, shift) == pytest.approx(expected)
    assert math.isnan(study.shifted_geometric_mean([]))


# -- export -------------------------------------------------------------------------------------


def test_export_csv_and_parquet(tmp_path: Path) -> None:
    df = _synthetic()
    back = pd.read_csv(study.export(df, tmp_path / "r.csv"))
    assert list(back.columns) == list(df.columns) and len(back) == len(df)
    summary = study.summarize(df)
    back = pd.read_csv(study.export(summary, tmp_path / "s.csv"))
    assert {"norm", "solver", "success_rate"} <= set(back.columns)
    pytest.importorskip("pyarrow")
    back = pd.read_parquet(study.export(df, tmp_path / "r.parquet"))
    pd.testing.assert_frame_equal(back, df)
    with pytest.raises(graspopt.InvalidGraspError, match="parquet"):
        study.export(df, tmp_path / "r.xlsx")


def test_export_names_a_path_it_cannot_write(tmp_path: Path, monkeypatch: Any) -> None:
    df = _synthetic()
    with pytest.raises(graspopt.InvalidGraspError, match="does not exist"):
        study.export(df, tmp_path / "missing" / "r.csv")

    def full_disk(*args: Any, **kwargs: Any) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full_disk)
    with pytest.raises(graspopt.InvalidGraspError, match="could not be written"):
        study.export(df, tmp_path / "r.csv")


def test_parquet_without_pyarrow_names_the_install(tmp_path: Path, monkeypatch: Any) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(MissingDependencyError, match="pyarrow"):
        study.export(_synthetic(), tmp_path / "r.parquet")


# -- command line -------------------------------------------------------------------------------


def test_compare_command(tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "results.csv"
    code = main(
        [
            "compare",
            "--suite",
            "planar-3",
            "--count",
            "1",
            "--methods",
            "exact,hull",
            "--norms",
            "l1,linf",
            "--out",
            str(out),
            "--summary-out",
            str(tmp_path / "summary.csv"),
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "success %" in printed and "hull" in printed
    table = pd.read_csv(out)
    assert len(table) == 3 * 2 * 2
    assert (tmp_path / "summary.csv").exists()


def test_compare_default_suite_is_quick(capsys: Any) -> None:
    start = time.perf_counter()
    assert main(["compare", "--no-progress"]) == 0
    assert time.perf_counter() - start < 60
    assert "exact" in capsys.readouterr().out


def test_compare_bad_solver_is_a_message_not_a_traceback(capsys: Any) -> None:
    assert main(["compare", "--solvers", "nope"]) == 2
    err = capsys.readouterr().err
    assert "graspopt: error:" in err and "nope" in err and "Traceback" not in err
    assert main(["compare", "--out", "results.xlsx"]) == 2
    assert ".csv or .parquet" in capsys.readouterr().err


def test_validate_command(tmp_path: Path, capsys: Any) -> None:
    table = EXAMPLES / "graspit.json"
    assert main(["validate", str(table)]) == 0
    printed = capsys.readouterr().out
    assert "explained" in printed and "graspit_non_closure" in printed
    assert main(["validate", str(table), "--convention", "graspit", "--json"]) == 0
    assert '"status"' in capsys.readouterr().out
    out = tmp_path / "report.csv"
    assert main(["validate", str(EXAMPLES / "dexnet.json"), "--out", str(out)]) == 0
    assert len(pd.read_csv(out)) == 10


def test_validate_command_fails_on_unexplained(tmp_path: Path, capsys: Any) -> None:
    path = tmp_path / "t.json"
    path.write_text(
        '[{"points": [[1, 0], [-1, 0]], "normals": [[-1, 0], [1, 0]], "mu": 0.5,'
        ' "lam": 1, "reported_q": 0.9}]'
    )
    assert main(["validate", str(path)]) == 1
    assert "unexplained" in capsys.readouterr().out
    assert main(["validate", str(tmp_path / "missing.csv")]) == 2


# -- Dask ---------------------------------------------------------------------------------------


def test_dask_study_equals_local_run(small: study.Suite, dask_client: Any) -> None:
    local = study.run_study(small, methods="exact,hull", norms="l1")
    remote = study.run_study(small, methods="exact,hull", norms="l1", client=dask_client)
    for column in ("grasp", "method", "norm", "value", "lower", "upper", "status", "reference"):
        pd.testing.assert_series_equal(local[column], remote[column])


def test_quality_many_on_dask_equals_local(small: study.Suite, dask_client: Any) -> None:
    local = graspopt.quality_many(small.grasps, "l1")
    remote = graspopt.quality_many(small.grasps, "l1", client=dask_client)
    assert [r.value for r in remote] == [r.value for r in local]


def test_compare_on_a_scheduler_address(dask_client: Any, capsys: Any) -> None:
    address = dask_client.scheduler.address
    assert (
        main(
            [
                "compare",
                "--suite",
                "planar-3",
                "--count",
                "1",
                "--methods",
                "exact",
                "--scheduler",
                address,
            ]
        )
        == 0
    )
    assert "exact" in capsys.readouterr().out
