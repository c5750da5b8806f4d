"""The command line under hostile input: every output path and every number is checked while the
command line is read (exit status 2, before any work), a grasp table `label` cannot use is a
usage error naming the file and the cell, a CSV grasp table labels like a Parquet one, `--json` is
standard JSON, output is safe on any standard output (escaped, one line per row, a full device a
one-line error), and each command exits with the statuses its help documents."""

from __future__ import annotations

import argparse
import errno
import json
import os
import stat
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from graspopt import examples, io, quality
from graspopt.cli import build_parser, main
from graspopt.cli._app import (
    COMMON_STATUSES,
    EXIT_FINDINGS,
    EXIT_OK,
    EXIT_USAGE,
)
from graspopt.cli._arguments import Number, Numbers

MESHES = Path(__file__).resolve().parents[1] / "examples" / "meshes"
BLOCK = str(MESHES / "angle_block.STL")
SCALE = "0.05"
"""angle_block.STL is in unknown units: at 0.05 it is a 7 cm part (examples/meshes/README.md)."""

HAS_PROC = Path("/proc").is_dir()
HAS_FULL = Path("/dev/full").exists() and stat.S_ISCHR(os.stat("/dev/full").st_mode)


def one_line_error(capsys: pytest.CaptureFixture[str], *needles: str) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    for needle in needles:
        assert needle in err, err
    return err


def refuse_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make every command's work fail the test if it starts (the checks must come first)."""
    import graspopt.cli._demo_command as demo
    import graspopt.cli._mesh_commands as mesh
    import graspopt.cli._plan_command as plan
    import graspopt.cli._quality_command as quality
    import graspopt.cli._research_commands as research
    import graspopt.cli._validate_command as validate

    def work(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the work started before the arguments were checked")

    for module, names in [
        (demo, ["example", "quality", "plan"]),
        (mesh, ["load_object", "sample_grasps"]),
        (plan, ["plan"]),
        (quality, ["read_grasps", "read_table", "quality_many"]),
        (research, ["suite", "run_study", "read_records"]),
        (validate, ["read_table", "validate"]),
    ]:
        for name in names:
            monkeypatch.setattr(module, name, work)


@pytest.fixture(scope="module")
def sampled(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The same six grasps of the angle block at scale 0.05 (opening 7 cm), as CSV and Parquet."""
    pytest.importorskip("trimesh")
    folder = tmp_path_factory.mktemp("sampled")
    paths = {}
    for suffix in (".csv", ".parquet"):
        if suffix == ".parquet" and not _installed("pyarrow"):
            continue
        out = folder / f"grasps{suffix}"
        argv = ["sample", BLOCK, "--scale", SCALE, "--n", "6", "--max-opening", "0.07"]
        assert main([*argv, "--out", str(out)]) == EXIT_OK
        paths[suffix] = out
    return paths


def _installed(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


# -- 1. a CSV grasp table keeps what label needs ------------------------------------------------


def test_a_csv_grasp_table_labels_like_a_parquet_one(
    sampled: dict[str, Path], tmp_path: Path
) -> None:
    from graspopt.mesh import read_table

    labels = {}
    for suffix, grasps in sampled.items():
        out = tmp_path / f"labels-{suffix[1:]}.csv"
        assert main(["label", BLOCK, str(grasps), "--out", str(out)]) == EXIT_OK
        labels[suffix] = read_table(out)
    table, info = labels[".csv"]
    assert (table.status == "ok").all(), table.status.tolist()  # (not back_face: scale 0.05)
    assert info["scale"] == float(SCALE) and info["gripper"].max_opening == 0.07
    if ".parquet" in labels:
        other, other_info = labels[".parquet"]
        assert other_info == info
        for column in ("q1", "qinf", "mu_star", "force_closure", "width"):
            assert table[column].tolist() == other[column].tolist(), column


def test_label_refuses_a_scale_other_than_the_tables(
    sampled: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    grasps = str(sampled[".csv"])
    out = str(tmp_path / "l.csv")
    assert main(["label", BLOCK, grasps, "--scale", "1", "--out", out]) == EXIT_USAGE
    one_line_error(capsys, "--scale 1 differs from the scale 0.05", grasps)
    assert main(["label", BLOCK, grasps, "--scale", SCALE, "--out", out]) == EXIT_OK


def test_label_refuses_a_table_of_another_object(
    sampled: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    other = tmp_path / "other_block.STL"  # the same mesh under another name: another object
    shutil.copy(BLOCK, other)
    grasps = str(sampled[".csv"])
    out = str(tmp_path / "l.csv")
    assert main(["label", str(other), grasps, "--out", out]) == EXIT_USAGE
    one_line_error(capsys, "not of 'other_block'", grasps)


def test_a_gripper_option_given_to_label_wins_over_the_tables(
    sampled: dict[str, Path], tmp_path: Path
) -> None:
    from graspopt.mesh import read_table

    out = tmp_path / "l.csv"
    assert main(["label", BLOCK, str(sampled[".csv"]), "--mu", "0.2", "--out", str(out)]) == 0
    table, info = read_table(out)
    assert info["gripper"].mu == 0.2 and info["gripper"].max_opening == 0.07
    assert (table.mu == 0.2).all()


def test_a_csv_without_metadata_is_labelled_with_a_note(
    sampled: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from graspopt.mesh import read_table

    table, _ = read_table(sampled[".csv"])
    plain = tmp_path / "plain.csv"
    table.to_csv(plain, index=False)
    argv = ["label", BLOCK, str(plain), "--scale", SCALE, "--max-opening", "0.07"]
    assert main([*argv, "--out", str(tmp_path / "l.csv")]) == EXIT_OK
    assert "has no metadata" in capsys.readouterr().err


# -- 4. every output path is checked while the command line is read ------------------------------

OUTPUTS = [
    (["sample", BLOCK, "--out"], ".csv"),
    (["label", BLOCK, "GRASPS", "--out"], ".parquet"),
    (["label", BLOCK, "GRASPS", "--out", "OK.csv", "--plot"], ".png"),
    (["quality", "GRASPS", "--out"], ".json"),
    (["validate", "TABLE", "--out"], ".csv"),
    (["compare", "--out"], ".csv"),
    (["compare", "--summary-out"], ".parquet"),
    (["plan", "[[0, 0], [1, 0], [1, 1], [0, 1]]", "--plot"], ".png"),
    (["demo", "--plan-figure"], ".png"),
]
TARGETS = ["missing-folder", "a-folder", "bad-suffix", "unwritable"]


@pytest.mark.parametrize(
    ("argv", "suffix"), OUTPUTS, ids=lambda v: str(v[0]) if isinstance(v, list) else v
)
@pytest.mark.parametrize("target", TARGETS)
def test_every_output_path_is_checked_before_any_work(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    suffix: str,
    target: str,
) -> None:
    if target == "unwritable" and not HAS_PROC:
        pytest.skip("needs Linux's /proc")
    if suffix == ".parquet" and not _installed("pyarrow"):
        pytest.skip("needs pyarrow")
    (tmp_path / f"x{suffix}").mkdir()
    path = {
        "missing-folder": tmp_path / "missing" / f"x{suffix}",
        "a-folder": tmp_path / f"x{suffix}",
        "bad-suffix": tmp_path / "x.xyz",
        "unwritable": Path("/proc") / f"graspopt-x{suffix}",
    }[target]
    grasps = io.write_grasps([examples.antipodal_pair()], tmp_path / "grasps.json")
    table = tmp_path / "table.json"
    table.write_text(json.dumps([{"reported_q": 0.5, **examples.antipodal_pair().to_dict()}]))
    names = {"GRASPS": str(grasps), "TABLE": str(table), "OK.csv": str(tmp_path / "ok.csv")}
    refuse_work(monkeypatch)
    assert main([*(names.get(a, a) for a in argv), str(path)]) == EXIT_USAGE
    one_line_error(capsys, str(path))
    assert not (tmp_path / "ok.csv").exists()


# -- 5. every numeric option has a checked type with a stated range -----------------------------

NUMERIC = {
    "sample": ["--n", "--seed", "--approach-angles", "--scale", "--max-opening", "--mu"],
    "label": ["--samples", "--seed", "--top", "--scale", "--min-opening", "--torsion"],
    "quality": ["--tol", "--processes"],
    "validate": ["--rtol", "--atol", "--second-opinion", "--processes"],
    "compare": ["--count", "--seed", "--tol", "--directions", "--rtol", "--processes"],
    "plan": [
        "--mu",
        "--lam",
        "--max-opening",
        "--jaw-width",
        "--finger-length",
        "--top",
        "--fingers",
        "--torsion",
        "--seeds",
        "--seed",
        "--rounds",
        "--scale",
    ],
}


def commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_numeric_option_has_a_checked_type_whose_range_the_help_states() -> None:
    for name, command in commands().items():
        listed = set(NUMERIC.get(name, ()))
        for action in command._actions:
            flag = action.option_strings[-1] if action.option_strings else action.dest
            numeric_default = isinstance(action.default, (int, float)) and not isinstance(
                action.default, bool
            )
            if numeric_default or flag in listed:
                assert isinstance(action.type, (Number, Numbers)), (name, flag)
            if isinstance(action.type, (Number, Numbers)):
                symbol = action.metavar or action.dest.upper()
                help_text = command.format_help()
                assert action.type.range_text(symbol) in " ".join(help_text.split()), (name, flag)
        assert listed <= {a.option_strings[-1] for a in command._actions if a.option_strings}


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["sample", BLOCK, "--out", "OUT", "--seed", "-1"], "--seed"),
        (["sample", BLOCK, "--out", "OUT", "--n", "1e12"], "--n"),
        (["sample", BLOCK, "--out", "OUT", "--n", "1000000000000"], "--n"),
        (["sample", BLOCK, "--out", "OUT", "--n", "0_5"], "--n"),
        (["sample", BLOCK, "--out", "OUT", "--n", "１０"], "--n"),
        (["sample", BLOCK, "--out", "OUT", "--approach-angles", "0"], "--approach-angles"),
        (["sample", BLOCK, "--out", "OUT", "--approach-angles", "1000000"], "--approach-angles"),
        (["sample", BLOCK, "--out", "OUT", "--max-opening", "1e300"], "--max-opening"),
        (["sample", BLOCK, "--out", "OUT", "--mu", "nan"], "--mu"),
        (["sample", BLOCK, "--out", "OUT", "--scale", "0"], "--scale"),
        (["sample", BLOCK, "--out", "OUT", "--min-opening", "0.1"], "min_opening"),
        (["label", BLOCK, "GRASPS", "--out", "OUT", "--samples", "0"], "--samples"),
        (["label", BLOCK, "GRASPS", "--out", "OUT", "--samples", "10**9"], "--samples"),
        (["label", BLOCK, "GRASPS", "--out", "OUT", "--top", "0"], "--top"),
        (["quality", "GRASPS", "--solver", "nope"], "unknown solver 'nope'"),
        (["quality", "GRASPS", "--solver", "cvxpy:NOPE"], "--solver"),
        (["quality", "GRASPS", "--norm", "l1,l7"], "norm='l7'"),
        (["quality", "GRASPS", "--tol", "1"], "--tol"),
        (["quality", "GRASPS", "--processes", "100000"], "--processes"),
        (["quality", "--points", "[[1, 0]]", "--mu", "7" * 5000], "5,000 digits"),
        (["quality", "--points", '[{"a": 1, "a": 2}]'], "appears twice"),
        (["validate", "TABLE", "--method", "nope"], "--method"),
        (["validate", "TABLE", "--second-opinion", "1000000000"], "--second-opinion"),
        (["compare", "--count", "1000000000"], "--count"),
        (["compare", "--directions", "1000000000"], "--directions"),
        (["compare", "--tol", "1e-9,2"], "--tol"),
        (["plan", "[[0, 0], [1, 0], [1, 1]]", "--mu", "1e200"], "--mu"),
        (["plan", "[[0, 0], [1, 0], [1, 1]]", "--method", "nope"], "--method"),
    ],
)
def test_numbers_out_of_range_are_usage_errors_before_any_work(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    needle: str,
) -> None:
    grasps = io.write_grasps([examples.antipodal_pair()], tmp_path / "grasps.json")
    table = tmp_path / "table.json"
    table.write_text(json.dumps([{"reported_q": 0.5, **examples.antipodal_pair().to_dict()}]))
    names = {"GRASPS": str(grasps), "TABLE": str(table), "OUT": str(tmp_path / "out.csv")}
    refuse_work(monkeypatch)
    assert main([names.get(a, a) for a in argv]) == EXIT_USAGE
    err = one_line_error(capsys, needle)
    assert len(err) < 2000, "the message repeats a huge argument"


# -- 6. a grasp table label cannot use ----------------------------------------------------------

POSES = "cx,cy,cz,ax,ay,az,angle"
BAD_GRASP_TABLES = {
    "empty": (b"", "empty"),
    "binary": (b"\x00\x01\x02\xffgarbage", "binary"),
    "latin-1": (f"{POSES}\ncaf\xe9,0,0,1,0,0,0\n".encode("latin-1"), "not UTF-8"),
    "header only": (f"{POSES}\n".encode(), "no rows"),
    "text pose": (f"{POSES}\nx,0,0,1,0,0,0\n".encode(), "column 'cx' row 0: 'x' is not a number"),
    "empty cell": (f"{POSES}\n0,,0,1,0,0,0\n".encode(), "column 'cy' row 0: an empty cell"),
    "inf": (f"{POSES}\n0,0,0,1,0,0,inf\n".encode(), "column 'angle' row 0: inf"),
    "separator digits": (f"{POSES}\n0,0,0,1_0,0,0,0\n".encode(), "column 'ax' row 0: '1_0'"),
    "missing column": (b"cx,cy\n0,0\n", "lacks the column(s) cz, ax, ay, az, angle"),
    "twice": (f"{POSES},cx\n0,0,0,1,0,0,0,1\n".encode(), "'cx' appears twice"),
    "extra cells": (f"{POSES}\n0,0,0,1,0,0,0,9\n".encode(), "row 0: 8 cells"),
    "zero axis": (f"{POSES}\n0,0,0,0,0,0,0\n".encode(), "zero length"),
    "bad metadata": (
        b'# graspopt: {"metadata": {"scale": "big"}}\n' + f"{POSES}\n0,0,0,1,0,0,0\n".encode(),
        "scale",
    ),
    "bad gripper": (
        b'# graspopt: {"metadata": {"gripper": {"mu": -1}}}\n'
        + f"{POSES}\n0,0,0,1,0,0,0\n".encode(),
        "'gripper' mu",
    ),
}


@pytest.mark.parametrize("kind", sorted(BAD_GRASP_TABLES))
def test_a_grasp_table_label_cannot_use_is_a_usage_error_naming_it(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    kind: str,
) -> None:
    import graspopt.cli._mesh_commands as mesh

    data, needle = BAD_GRASP_TABLES[kind]
    path = tmp_path / "grasps.csv"
    path.write_bytes(data)

    def work(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the mesh was loaded before the table was checked")

    monkeypatch.setattr(mesh, "load_object", work)
    assert main(["label", BLOCK, str(path), "--out", str(tmp_path / "l.csv")]) == EXIT_USAGE
    one_line_error(capsys, str(path), needle)


def test_a_garbage_parquet_grasp_table_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "grasps.parquet"
    path.write_bytes(os.urandom(300))
    assert main(["label", BLOCK, str(path), "--out", str(tmp_path / "l.csv")]) == EXIT_USAGE
    one_line_error(capsys, str(path))


# -- 7. --json is standard JSON -----------------------------------------------------------------


def strict_json(text: str) -> Any:
    def refuse(name: str) -> None:
        raise AssertionError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_quality_json_of_error_rows_is_standard_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = examples.antipodal_pair().to_dict()
    path = tmp_path / "g.json"
    path.write_text(json.dumps([good, {"points": [[1, 0]], "normals": [[0, 0]]}]))
    assert main(["quality", str(path), "--json"]) == EXIT_FINDINGS
    rows = strict_json(capsys.readouterr().out)
    assert rows[0]["status"] == "optimal" and rows[0]["force_closure"] is True
    bad = rows[1]
    assert bad["status"] == "error" and "zero length" in bad["message"]
    assert bad["value"] is None and bad["lower"] is None and bad["force_closure"] is None
    out = tmp_path / "r.json"
    assert main(["quality", str(path), "--out", str(out)]) == EXIT_FINDINGS
    written = strict_json(out.read_text())
    assert written[1]["value"] is None and written[1]["force_closure"] is None


def test_validate_and_plan_json_are_standard_json(capsys: pytest.CaptureFixture[str]) -> None:
    examples_folder = Path(__file__).resolve().parents[1] / "examples"
    main(["validate", str(examples_folder / "validation" / "graspit.json"), "--json"])
    strict_json(capsys.readouterr().out)
    main(["plan", str(examples_folder / "l-shape.geojson"), "--json", "--max-opening", "0.1"])
    strict_json(capsys.readouterr().out)


# -- 8, 9. output is safe on any standard output ------------------------------------------------

IDS = ["café ☃", "a\nb", "tab\there", "lone\ud800"]


def grasps_with_ids(tmp_path: Path) -> Path:
    return io.write_grasps([examples.antipodal_pair()] * len(IDS), tmp_path / "g.json", ids=IDS)


def run_command(argv: list[str], **env: str) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run(
        [sys.executable, "-m", "graspopt", *argv],
        capture_output=True,
        env={**os.environ, **env},
        check=False,
    )


def test_an_ascii_standard_output_gets_escaped_ids(tmp_path: Path) -> None:
    done = run_command(["quality", str(grasps_with_ids(tmp_path))], PYTHONIOENCODING="ascii")
    out, err = done.stdout.decode("ascii"), done.stderr.decode()
    assert done.returncode == EXIT_OK and err == "", err
    assert "caf\\xe9 \\u2603" in out and "lone\\ud800" in out


def test_a_c_locale_standard_output_gets_escaped_ids(tmp_path: Path) -> None:
    done = run_command(["quality", str(grasps_with_ids(tmp_path))], LC_ALL="C", LANG="C")
    assert done.returncode == EXIT_OK and done.stderr == b"", done.stderr
    assert b"lone\\ud800" in done.stdout


def test_control_characters_in_ids_keep_one_line_per_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["quality", str(grasps_with_ids(tmp_path))]) == EXIT_OK
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 + len(IDS), lines
    assert lines[3].startswith("a\\nb ") and lines[4].startswith("tab\\there ")
    widths = {len(line.split("  l1")[0]) for line in lines[2:]}
    assert len(widths) == 1, lines  # (the columns line up)


@pytest.mark.skipif(not HAS_FULL, reason="needs the /dev/full device")
@pytest.mark.parametrize("extra", [[], ["--json"], ["-h"]])
def test_a_full_standard_output_is_a_one_line_error(tmp_path: Path, extra: list[str]) -> None:
    with open("/dev/full", "wb") as full:
        done = subprocess.run(
            [sys.executable, "-m", "graspopt", "quality", str(grasps_with_ids(tmp_path)), *extra],
            stdout=full,
            stderr=subprocess.PIPE,
            check=False,
        )
    err = done.stderr.decode()
    assert done.returncode == EXIT_USAGE, err
    assert err.strip() == "graspopt: error: cannot write standard output: No space left on device"


class FullStream:
    """A standard output whose every write fails as a full disk does."""

    encoding = "utf-8"

    def write(self, text: str) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def flush(self) -> None:
        pass


def test_a_failing_standard_output_in_process(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    path = grasps_with_ids(tmp_path)
    monkeypatch.setattr(sys, "stdout", FullStream())
    assert main(["quality", str(path)]) == EXIT_USAGE
    assert "cannot write standard output" in capsys.readouterr().err
    assert isinstance(sys.stdout, FullStream)  # (main puts the stream back)


# -- 10. each command exits with the statuses its help documents --------------------------------


def epilog(name: str) -> str:
    return " ".join((commands()[name].epilog or "").split())


@pytest.mark.parametrize("name", sorted(commands()))
def test_every_command_documents_the_shared_statuses(name: str) -> None:
    assert " ".join(COMMON_STATUSES.split()) in epilog(name)
    assert epilog(name).startswith("exit status: 0 ")


def statuses_case(tmp_path: Path, case: str) -> tuple[str, list[str], int, str]:
    """(command, argv, status, the epilog's words for it) of one class of failure."""
    good = io.write_grasps([examples.antipodal_pair()], tmp_path / "good.json")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([examples.antipodal_pair().to_dict(), {"points": [[1, 0]]}]))
    table = tmp_path / "table.json"
    ours = quality(examples.antipodal_pair(), "l1").value  # (a value the tool reports exactly)
    table.write_text(json.dumps([{"reported_q": ours, **examples.antipodal_pair().to_dict()}]))
    unexplained = tmp_path / "unexplained.json"
    unexplained.write_text(json.dumps([{"reported_q": 9.0, **examples.antipodal_pair().to_dict()}]))
    garbage = tmp_path / "garbage.csv"
    garbage.write_bytes(b"\x00\xff")
    line = "[[0, 0], [1, 0], [1, 1], [0, 1]]"
    cases = {
        "quality ok": ("quality", [str(good)], EXIT_OK, "0 when every grasp was evaluated"),
        "quality rows": ("quality", [str(bad)], EXIT_FINDINGS, "1 when some rows could not be"),
        "quality file": ("quality", [str(garbage)], EXIT_USAGE, "unreadable file"),
        "quality solver": ("quality", [str(good), "--solver", "x"], EXIT_USAGE, "--solver"),
        "validate ok": ("validate", [str(table)], EXIT_OK, "0 when every row matches"),
        "validate odd": ("validate", [str(unexplained)], EXIT_FINDINGS, "1 when a row stays"),
        "validate file": ("validate", [str(garbage)], EXIT_USAGE, "a table that cannot be read"),
        "plan ok": ("plan", [line, "--max-opening", "2"], EXIT_OK, "0 when a grasp is feasible"),
        "plan none": ("plan", [line, "--max-opening", "0.1"], EXIT_FINDINGS, "1 when none is"),
        "plan usage": ("plan", [line, "--top", "0"], EXIT_USAGE, "2 for bad usage"),
        "label table": (
            "label",
            [BLOCK, str(garbage), "--out", "OUT"],
            EXIT_USAGE,
            "cannot be read",
        ),
        "sample usage": (
            "sample",
            [BLOCK, "--n", "0", "--out", "OUT"],
            EXIT_USAGE,
            "2 for bad usage",
        ),
        "demo usage": ("demo", ["no-such-example"], EXIT_USAGE, "2 for bad usage"),
        "compare usage": ("compare", ["--suite", "nope"], EXIT_USAGE, "2 for bad usage"),
    }
    command, argv, status, words = cases[case]
    return command, [a.replace("OUT", str(tmp_path / "out.csv")) for a in argv], status, words


@pytest.mark.parametrize(
    "case",
    [
        "quality ok",
        "quality rows",
        "quality file",
        "quality solver",
        "validate ok",
        "validate odd",
        "validate file",
        "plan ok",
        "plan none",
        "plan usage",
        "label table",
        "sample usage",
        "demo usage",
        "compare usage",
    ],
)
def test_each_status_is_the_one_the_command_documents(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    command, argv, status, words = statuses_case(tmp_path, case)
    assert words in epilog(command), (command, words)
    assert main([command, *argv]) == status, capsys.readouterr().err
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err


def test_the_validate_report_keeps_one_line_per_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    row = {"reported_q": 0.5, **examples.antipodal_pair().to_dict()}
    table = tmp_path / "table.json"
    table.write_text(json.dumps([{**row, "id": "a\nb"}, {**row, "id": "c"}]))
    main(["validate", str(table)])
    lines = capsys.readouterr().out.splitlines()
    assert lines[2].startswith("a\\nb ") and lines[3].startswith("c "), lines


def test_an_undecided_verdict_is_printed_as_such(capsys: pytest.CaptureFixture[str]) -> None:
    from graspopt.cli._quality_command import _print_rows

    row = {"id": "g", "norm": "l1", "value": 0.1, "lower": 0.0, "upper": 0.2, "message": ""}
    rows = [
        {**row, "force_closure": None, "status": "time_limit", "seconds": 1.0},
        {**row, "force_closure": False, "status": "optimal", "seconds": 1.0},
    ]
    _print_rows(rows)
    lines = capsys.readouterr().out.splitlines()
    assert "undecided" in lines[2] and "  no  " in lines[3], lines
