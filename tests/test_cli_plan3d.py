"""Issue 22: ``graspopt plan MESH``, optimised grasps on a mesh (jaws or fingertips)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt.cli import main
from graspopt.cli._app import EXIT_FINDINGS, EXIT_OK, EXIT_USAGE

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("fcl")

from graspopt.mesh import load_object, read_table  # noqa: E402

POLYGON = str(Path(__file__).parents[1] / "examples" / "l-shape.geojson")


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory: pytest.TempPathFactory) -> str:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.03)
    mesh.apply_transform(np.diag([1.0, 0.7, 1.3, 1.0]))
    path = tmp_path_factory.mktemp("plan3d") / "egg.stl"
    mesh.export(path)
    return str(path)


def test_fingertips_table_holds_the_certified_quality_of_its_contacts(
    mesh_file: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "tips.csv"
    argv = ["plan", mesh_file, "--fingers", "3", "--seeds", "4", "--rounds", "8", "--out", str(out)]
    status = main(argv)
    printed = capsys.readouterr().out
    table, info = read_table(out)
    assert status == (EXIT_OK if table.q.max() > 0 else EXIT_FINDINGS)
    assert "3 hard fingertips" in printed and len(table) == 4 and info["norm"] == "l1"
    obj = load_object(mesh_file)
    for row in table.itertuples():
        points = np.array([[getattr(row, f"p{j}_{a}") for a in "xyz"] for j in (1, 2, 3)])
        normals = np.array([[getattr(row, f"n{j}_{a}") for a in "xyz"] for j in (1, 2, 3)])
        grasp = graspopt.Grasp(
            points - obj.center, normals, 0.5, edges=8, lam=obj.lam, center=np.zeros(3)
        )
        again = graspopt.quality(grasp, "l1", method="hull").value
        assert abs(again - row.q) <= 1e-9 * max(1.0, again), (again, row.q)
    assert np.all(table.q >= table.seed_q - 1e-12)


def test_jaws_are_the_default_for_a_mesh(
    mesh_file: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "jaws.csv"
    assert main(["plan", mesh_file, "--seeds", "3", "--rounds", "4", "--out", str(out)]) == EXIT_OK
    assert "parallel jaws" in capsys.readouterr().out
    table, info = read_table(out)
    assert {"cx", "ax", "angle", "q", "q_lower", "q_upper", "seed_q"} <= set(table.columns)
    assert np.all(table.q_lower <= table.q) and np.all(table.q <= table.q_upper)
    assert np.all(table.q >= table.seed_q - 1e-12) and info["planner"] == "parallel jaws"


def test_a_polygon_is_still_planned_in_2d(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", POLYGON, "--max-opening", "2.5"]) == EXIT_OK
    assert "best: Candidate(edge-edge" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["plan", POLYGON, "--fingers", "3"], "--fingers is for a mesh"),
        (["plan", POLYGON, "--seeds", "3"], "--seeds is for a mesh"),
        (["plan", POLYGON, "--gripper", "jaws"], "--gripper jaws is for a mesh"),
        (["plan", "MESH", "--gripper", "two-jaw"], "a polygon's"),
        (["plan", "MESH", "--gripper", "jaws", "--fingers", "3"], "not both"),
        (["plan", "MESH", "--search", "continuous"], "--search is for a polygon"),
        (["plan", "MESH", "--fingers", "6"], "--fingers"),
        (["plan", "MESH", "--seeds", "0"], "--seeds"),
        (["plan", "MESH", "--torsion", "-1"], "--torsion"),
        (["plan", "MESH", "--pool", "5"], "--pool 5 must be at least --seeds 20"),
        (["plan", "MESH", "--out", "x.txt"], "--out"),
    ],
)
def test_bad_usage_is_refused_before_any_work(
    argv: list[str],
    needle: str,
    mesh_file: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import graspopt.mesh._objects as objects

    def work(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the mesh was read before the arguments were checked")

    monkeypatch.setattr(objects, "load_object", work)
    assert main([mesh_file if a == "MESH" else a for a in argv]) == EXIT_USAGE
    assert needle in capsys.readouterr().err


def test_an_unreadable_mesh_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.obj"
    bad.write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert main(["plan", str(bad), "--fingers", "3"]) == EXIT_USAGE
    assert "graspopt: error" in capsys.readouterr().err
