"""The command line: graspopt quality, exit statuses, one-line errors, broken pipes."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import graspopt
from graspopt import examples, io
from graspopt.cli import main
from graspopt.cli._app import EXIT_BROKEN_PIPE, EXIT_FINDINGS, EXIT_OK, EXIT_USAGE


def test_quality_of_a_file_written_by_graspopt_io(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    grasps = [examples.sphere_tetrahedron(), examples.paper_triangle()]
    path = io.write_grasps(grasps, tmp_path / "grasps.json", ids=["sphere", "triangle"])
    assert main(["quality", str(path), "--norm", "linf", "--json"]) == EXIT_OK
    rows = json.loads(capsys.readouterr().out)
    assert [r["id"] for r in rows] == ["sphere", "triangle"]
    for row, g in zip(rows, grasps, strict=True):
        assert row["value"] == graspopt.quality(g, "linf").value
        assert row["norm"] == "linf" and row["status"] == "optimal"


def test_quality_inline_prints_a_table_for_each_norm(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["quality", "--points", "[[1, 0], [-1, 0]]", "--normals", "[[-1, 0], [1, 0]]"]
    assert main([*argv, "--mu", "0.5", "--norm", "l1,linf"]) == EXIT_OK
    out = capsys.readouterr().out.splitlines()
    g = graspopt.Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
    assert out[2].split()[:3] == ["grasp", "l1", f"{graspopt.quality(g, 'l1').value:.6g}"]
    assert out[3].split()[1] == "linf"


@pytest.mark.parametrize("suffix", ["csv", "json", "parquet"])
def test_quality_writes_its_results(tmp_path: Path, suffix: str) -> None:
    if suffix == "parquet":
        pytest.importorskip("pyarrow")
    path = io.write_grasps([examples.antipodal_pair()], tmp_path / "g.json")
    out = tmp_path / f"r.{suffix}"
    assert main(["quality", str(path), "--out", str(out)]) == EXIT_OK
    assert io.read_records(out)[0]["status"] == "optimal"


def test_a_bad_row_is_reported_and_the_rest_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "g.json"
    good = examples.antipodal_pair().to_dict()
    path.write_text(json.dumps([good, {"points": [[1, 0]], "normals": [[0, 0]]}]))
    assert main(["quality", str(path), "--json"]) == EXIT_FINDINGS
    rows = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in rows] == ["optimal", "error"]
    assert "zero length" in rows[1]["message"] and rows[1]["value"] is None


@pytest.mark.parametrize(
    "argv",
    [
        ["quality"],
        ["quality", "missing.json"],
        ["quality", "--points", "[[1, 0]]", "--normals", "[[1, 0]]", "--out", "/nonexistent/r.csv"],
        [
            "quality",
            "--points",
            "[[1, 0]]",
            "--normals",
            "[[1, 0]]",
            "--method",
            "hull",
            "--tol",
            "1",
        ],
    ],
)
def test_usage_errors_are_one_line_and_exit_2(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.match(r"graspopt( quality)?: error:", err[0])


def test_debug_shows_the_traceback() -> None:
    with pytest.raises(graspopt.GraspOptError):
        main(["--debug", "quality", "missing.json"])


def test_a_closed_pipe_is_silent(tmp_path: Path) -> None:
    # (more output than a pipe buffers, so the writer meets the closed pipe)
    path = io.write_grasps([examples.antipodal_pair()] * 3000, tmp_path / "many.json")
    command = [sys.executable, "-m", "graspopt", "quality", str(path), "--json"]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait() == EXIT_BROKEN_PIPE and "Traceback" not in err and err == ""
