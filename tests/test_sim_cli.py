"""graspopt simulate: a grasp table of graspopt sample, simulated, joined to its labels; bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

MISSING = "graspopt.sim needs mujoco (pip install 'graspopt[sim]')"
pytest.importorskip("mujoco", reason=MISSING)
trimesh = pytest.importorskip("trimesh", reason="graspopt simulate needs trimesh (graspopt[mesh])")
pytest.importorskip("fcl", reason="graspopt sample needs python-fcl (graspopt[mesh])")
pytest.importorskip("pyarrow", reason="the tables are Parquet (graspopt[parquet])")

from graspopt.cli import main  # noqa: E402
from graspopt.cli._app import EXIT_OK, EXIT_USAGE  # noqa: E402
from graspopt.mesh import read_table, write_table  # noqa: E402


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A box mesh, six grasps sampled on it and their labels (written by the commands)."""
    root = tmp_path_factory.mktemp("simulate")
    trimesh.creation.box([0.04, 0.05, 0.06]).export(root / "box.stl")
    mesh, grasps = str(root / "box.stl"), str(root / "grasps.parquet")
    assert main(["sample", mesh, "--n", "6", "--out", grasps, "--approach-angles", "2"]) == 0
    assert main(["label", mesh, grasps, "--out", str(root / "labels.parquet")]) == 0
    return root


def run(folder: Path, *options: str, out: str = "results.parquet") -> tuple[int, Path]:
    path = folder / out
    argv = ["simulate", str(folder / "box.stl"), str(folder / "grasps.parquet")]
    return main([*argv, "--out", str(path), "--no-progress", *options]), path


def test_simulate_writes_results_that_join_the_labels(folder, capsys):
    status, path = run(folder, "--processes", "2", "--chunk", "2")
    assert status == EXIT_OK
    out = capsys.readouterr().out
    assert "simulated 6 grasps" in out and "grasps/s per core" in out
    results, info = read_table(path)
    labels, _ = read_table(folder / "labels.parquet")
    joined = labels.merge(results, on=["object", "grasp_id"], validate="one_to_one")
    assert len(joined) == len(labels) == 6
    assert results.held.dtype == bool and np.all(np.isfinite(results.t_cpu))
    assert info["physics"]["cone"] == "elliptic" and info["mu"] == info["gripper"].mu
    # the same outcomes in one process, in other chunks: each trial is seeded by its grasp id
    status, again = run(folder, "--chunk", "4", out="again.parquet")
    assert status == EXIT_OK
    serial, _ = read_table(again)
    columns = ["grasp_id", "held", "slip", "slip_angle", "width_sim"]
    assert results[columns].equals(serial[columns])


def test_a_longer_timestep_raises_the_contacts_time_constant_with_it(folder):
    status, path = run(folder, "--timestep", "0.005", "--tugs", "0", out="coarse.parquet")
    assert status == EXIT_OK
    physics = read_table(path)[1]["physics"]
    assert physics["timestep"] == 0.005 and physics["contact_timeconst"] == 0.01


def test_the_timestep_check_reports_the_fraction_changed(folder, capsys):
    status, _ = run(folder, "--check-timestep", "--tugs", "0")
    assert status in (0, 1)
    assert "timestep check" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--grip-force", "0"], "--grip-force"),
        (["--grip-force", "nan"], "--grip-force"),
        (["--density", "-1"], "--density"),
        (["--timestep", "1"], "--timestep"),
        (["--tugs", "-1"], "--tugs"),
        (["--tugs", "1.5"], "--tugs"),
        (["--chunk", "0"], "--chunk"),
        (["--processes", "0"], "--processes"),
        (["--seed", "-3"], "--seed"),
        (["--mu", "-1"], "--mu"),
        (["--max-opening", "0"], "--max-opening"),
        (["--scale", "2"], "--scale 2 differs"),
        (["--scheduler", "no address"], "--scheduler"),
        (["--max-parts", "0"], "--max-parts"),
    ],
)
def test_bad_options_are_one_line_usage_errors(folder, capsys, options, message):
    status, _ = run(folder, *options, out="bad.parquet")
    assert status == EXIT_USAGE
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_bad_table_is_refused_before_the_mesh_is_loaded(folder, tmp_path, capsys, monkeypatch):
    import graspopt.sim._dataset as dataset

    def work(*args, **kwargs):
        raise AssertionError("the work started before the table was checked")

    monkeypatch.setattr(dataset, "load_object", work)
    grasps, info = read_table(folder / "grasps.parquet")
    grasps["grasp_id"] = grasps["grasp_id"].astype(float) + 0.5
    write_table(grasps, tmp_path / "halves.parquet", gripper=info["gripper"])
    argv = [str(folder / "box.stl"), str(tmp_path / "halves.parquet")]
    assert main(["simulate", *argv, "--out", str(tmp_path / "r.parquet")]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert "grasp_id" in err and "Traceback" not in err


def test_bad_inputs_are_one_line_errors_before_any_trial(folder, tmp_path, capsys):
    grasps, info = read_table(folder / "grasps.parquet")
    twice = grasps.copy()
    twice.loc[1, "grasp_id"] = twice.loc[0, "grasp_id"]
    write_table(twice, tmp_path / "twice.parquet", gripper=info["gripper"])
    empty = grasps.iloc[:0]
    write_table(empty, tmp_path / "empty.parquet", gripper=info["gripper"])
    cases = [
        ([str(tmp_path / "missing.stl"), str(folder / "grasps.parquet")], "no mesh file"),
        ([str(folder / "box.stl"), str(tmp_path / "twice.parquet")], "grasp_id 0 twice"),
        ([str(folder / "box.stl"), str(tmp_path / "empty.parquet")], "no rows"),
        ([str(folder / "box.stl"), str(folder / "box.stl")], "box.stl"),
    ]
    for paths, message in cases:
        status = main(["simulate", *paths, "--out", str(tmp_path / "r.parquet")])
        err = capsys.readouterr().err
        assert status == EXIT_USAGE, (paths, err)
        assert message in err and "Traceback" not in err
    good = [str(folder / "box.stl"), str(folder / "grasps.parquet")]
    status = main(["simulate", *good, "--out", str(tmp_path / "r.txt")])
    assert status == EXIT_USAGE
