"""Issue 11, the command line: every command refuses bad input and bad options with one line and
exit status 2, before any work starts (regression tests for each example of the issue)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from graspopt import examples, io
from graspopt.cli import main
from graspopt.cli._app import EXIT_FINDINGS, EXIT_OK, EXIT_USAGE

GRASP_CSV = 'points,normals,mu\n"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]",0.5\n'
SQUARE = "[[0, 0], [1, 0], [1, 1], [0, 1]]"


def write(path: Path, data: str | bytes) -> Path:
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8")
    else:
        path.write_bytes(data)
    return path


HOSTILE_FILES: dict[str, bytes] = {
    "binary": b"\x00\x01\x02\xffbinary\x00",
    "latin-1": GRASP_CSV.replace("0.5", "0.5 caf\xe9").encode("latin-1"),
    "deep JSON": ("[" * 5000 + "]" * 5000).encode(),
    "deep JSON cell": ("[{" + '"points": ' + "[" * 200 + "]" * 200 + "}]").encode(),
    "not JSON": b"{oops",
}


def assert_one_line_usage_error(capsys: pytest.CaptureFixture[str], *needles: str) -> None:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    for needle in needles:
        assert needle in err, err


def refuse_work(monkeypatch: pytest.MonkeyPatch, module: Any, *names: str) -> None:
    """Make the command's work fail the test if it starts."""

    def work(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the work started before the arguments were checked")

    for name in names:
        monkeypatch.setattr(module, name, work)


COMMANDS_READING_FILES = [
    (["quality"], ".json"),
    (["quality"], ".csv"),
    (["plan"], ".json"),
    (["validate"], ".json"),
    (["validate"], ".csv"),
    (["compare", "--suite"], ".json"),
    (["compare", "--suite"], ".csv"),
]


@pytest.mark.parametrize(
    ("command", "suffix", "kind"),
    [
        (command, suffix, kind)
        for command, suffix in COMMANDS_READING_FILES
        for kind in sorted(HOSTILE_FILES)
        if not (kind == "deep JSON cell" and suffix == ".csv")  # (a CSV case of its own, below)
    ],
)
def test_hostile_files_are_usage_errors(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    command: list[str],
    suffix: str,
    kind: str,
) -> None:
    path = write(tmp_path / f"input{suffix}", HOSTILE_FILES[kind])
    assert main([*command, str(path)]) == EXIT_USAGE
    assert_one_line_usage_error(capsys, str(path))


@pytest.mark.parametrize(
    "data",
    [GRASP_CSV.encode("utf-8-sig"), GRASP_CSV.encode("utf-16"), GRASP_CSV.replace("\n", "\r\n")],
    ids=["BOM", "UTF-16", "CRLF"],
)
def test_utf8_bom_utf16_and_crlf_are_read(tmp_path: Path, data: str | bytes) -> None:
    assert main(["quality", str(write(tmp_path / "g.csv", data))]) == EXIT_OK


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ('"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]",0.5,extra,more', "2 more cell(s)"),
        ('"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]","[0.5, 0.5, 0.5]"', "mu must be"),
        ('"[[1, 0, 0], [-1, 0, 0]]","[[-1, 0, 0], [1, 0, 0]]",0.5,1e12', "edges must be"),
        ('"[[1, 0, 0], [-1, 0, 0]]","[[-1, 0, 0], [1, 0, 0]]",0.5,1000000000000', "edges must"),
        ('"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]","' + "1" * 131072 + '"', "131,072 digits"),
        ('"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]",abc', "mu must be a number"),
        ('"[[1, 0], [-1, 0]]","' + "[" * 100 + "]" * 100 + '",0.5', "nested deeper"),
    ],
    ids=["extra cells", "mu length", "edges 1e12", "edges 10**12", "128 KB cell", "text", "deep"],
)
def test_a_bad_row_is_that_rows_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], row: str, message: str
) -> None:
    header = "points,normals,mu,edges" if "edges" in message else "points,normals,mu"
    good = '"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]",0.5' + (",8" if "edges" in message else "")
    path = write(tmp_path / "g.csv", f"{header}\n{good}\n{row}\n")
    assert main(["quality", str(path), "--json"]) == EXIT_FINDINGS
    rows = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in rows] == ["optimal", "error"]
    assert message in rows[1]["message"]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["plan", SQUARE, "--plot", "x.xyz"], "--plot"),
        (["plan", SQUARE, "--plot", "/nonexistent/x.png"], "does not exist"),
        (["plan", SQUARE, "--top", "-1"], "--top"),
        (["plan", SQUARE, "--mu", "nan"], "--mu"),
        (["plan", SQUARE, "--max-opening", "0"], "--max-opening"),
        (["plan", SQUARE, "--lam", "-1"], "--lam"),
        (["demo", "--plan-figure", "/nonexistent/x.png"], "does not exist"),
        (["demo", "--plan-figure", "x.xyz"], "--plan-figure"),
        (["demo", "--methods", "exact,foo"], "'foo'"),
        (["demo", "no-such-example"], "unknown example"),
        (["compare", "--rtol", "-1"], "--rtol"),
        (["compare", "--rtol", "nan"], "--rtol"),
        (["compare", "--scheduler", "x"], "--scheduler"),
        (["compare", "--out", "/nonexistent/r.csv"], "does not exist"),
        (["compare", "--summary-out", "r.json"], ".csv or .parquet"),
        (["compare", "--norms", "l1,foo"], "norm='foo'"),
        (["compare", "--tol", "-1"], "--tol"),
        (["compare", "--tol", "x"], "--tol"),
        (["compare", "--count", "0"], "--count"),
        (["compare", "--seed", "-1"], "--seed"),
        (["compare", "--directions", "0"], "--directions"),
        (["compare", "--processes", "0"], "--processes"),
        (["compare", "--suite", "no-such-suite"], "unknown suite"),
        (["validate", "TABLE", "--rtol", "-1"], "--rtol"),
        (["validate", "TABLE", "--atol", "inf"], "--atol"),
        (["validate", "TABLE", "--scheduler", "tcp://:1"], "--scheduler"),
        (["validate", "TABLE", "--out", "/nonexistent/r.csv"], "does not exist"),
        (["validate", "/nonexistent/table.csv"], "does not exist"),
        (["quality", "GRASPS", "--out", "/nonexistent/r.csv"], "does not exist"),
        (["no-such-command"], "invalid choice"),
    ],
)
def test_bad_options_fail_before_any_work(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    needle: str,
) -> None:
    import graspopt.cli._demo_command as demo
    import graspopt.cli._plan_command as plan_command
    import graspopt.cli._quality_command as quality_command
    import graspopt.cli._research_commands as research
    import graspopt.cli._validate_command as validate_command

    refuse_work(monkeypatch, demo, "quality", "plan")
    refuse_work(monkeypatch, plan_command, "plan")
    refuse_work(monkeypatch, research, "run_study")
    refuse_work(monkeypatch, validate_command, "validate")
    refuse_work(monkeypatch, quality_command, "quality_many")
    table = tmp_path / "table.json"
    table.write_text(json.dumps([{"reported_q": 0.5, **examples.antipodal_pair().to_dict()}]))
    grasps = io.write_grasps([examples.antipodal_pair()], tmp_path / "grasps.json")
    argv = [{"TABLE": str(table), "GRASPS": str(grasps)}.get(a, a) for a in argv]
    assert main(argv) == EXIT_USAGE
    assert_one_line_usage_error(capsys, needle)


def test_compare_with_failed_runs_reports_them_with_status_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    suite = write(tmp_path / "suite.csv", GRASP_CSV)
    status = main(["compare", "--suite", str(suite), "--methods", "sampled", "--directions", "2"])
    assert status == EXIT_FINDINGS
    assert "failed" in capsys.readouterr().err


def test_usage_errors_name_the_command_and_its_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan"]) == EXIT_USAGE
    assert_one_line_usage_error(capsys, "graspopt plan: error:", "'graspopt plan -h'")
    assert main(["--version"]) == EXIT_OK
