"""graspopt.mesh.write_table / read_table: a CSV grasp table keeps the gripper and the metadata a
Parquet one does (the CSV lost them, and `label` then closed the jaws of another gripper on a mesh
at another scale), and every bad table or path is a typed error naming it."""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from graspopt import InvalidGraspError
from graspopt.mesh import ParallelJawGripper, read_table, write_table

GRIPPER = ParallelJawGripper(max_opening=0.05, mu=0.3, torsion=0.001)
SUFFIXES = [".csv", ".parquet"]


def grasp_frame() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "object": ["box", "box"],
            "grasp_id": [0, 1],
            "cx": [0.0, 0.01],
            "cy": [0.0, 0.0],
            "cz": [0.0, 0.0],
            "ax": [1.0, 0.0],
            "ay": [0.0, 1.0],
            "az": [0.0, 0.0],
            "angle": [0.3, 1.1],
            "width": [0.04, math.nan],
            "force_closure": [True, False],
        }
    )


def needs(suffix: str) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_the_gripper_and_the_extra_metadata_read_back(tmp_path: Path, suffix: str) -> None:
    needs(suffix)
    table = grasp_frame()
    path = tmp_path / f"grasps{suffix}"
    write_table(table, path, gripper=GRIPPER, extra={"seed": np.int64(1), "scale": 0.05})
    back, info = read_table(path)
    assert info == {"gripper": GRIPPER, "seed": 1, "scale": 0.05}
    pd.testing.assert_frame_equal(back, table, check_exact=True)


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_a_table_without_a_gripper_says_so(tmp_path: Path, suffix: str) -> None:
    needs(suffix)
    write_table(grasp_frame(), tmp_path / f"g{suffix}")
    assert read_table(tmp_path / f"g{suffix}")[1] == {"gripper": None}


def test_a_csv_written_by_another_program_reads_without_metadata(tmp_path: Path) -> None:
    path = tmp_path / "g.csv"
    grasp_frame().to_csv(path, index=False)
    table, info = read_table(path)
    assert info == {"gripper": None}
    np.testing.assert_array_equal(table.angle.to_numpy(), grasp_frame().angle.to_numpy())


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"extra": {"gripper": {"mu": 9}}}, "may not hold the key 'gripper'"),
        ({"extra": {"seed": object()}}, r"metadata\['seed'\]"),
        ({"extra": {"scale": math.nan}}, r"metadata\['scale'\]: nan"),
        ({"extra": [("seed", 1)]}, "extra must be a mapping"),
        ({"gripper": asdict(GRIPPER)}, "gripper must be a ParallelJawGripper"),
    ],
)
@pytest.mark.parametrize("suffix", SUFFIXES)
def test_bad_metadata_is_refused_before_writing(
    tmp_path: Path, kwargs: dict[str, object], needle: str, suffix: str
) -> None:
    needs(suffix)
    path = tmp_path / f"g{suffix}"
    with pytest.raises(InvalidGraspError, match=needle):
        write_table(grasp_frame(), path, **kwargs)  # type: ignore[arg-type]
    assert not path.exists()


@pytest.mark.parametrize("target", ["missing/g.csv", "missing/g.parquet", "folder.csv", "g.json"])
def test_a_path_that_cannot_be_written_is_a_typed_error(tmp_path: Path, target: str) -> None:
    (tmp_path / "folder.csv").mkdir()
    with pytest.raises(InvalidGraspError, match=str(tmp_path / target)):
        write_table(grasp_frame(), tmp_path / target, gripper=GRIPPER)


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        (b"", "empty"),
        ("object,cx\ncaf\xe9,1\n".encode("latin-1"), "not UTF-8"),
        (b"\x00\x01\x02", "binary"),
        (b"cx,cx\n1,2\n", "appears twice"),
        (b'# graspopt: {"metadata": {"gripper": {"mu": "abc"}}}\ncx\n1\n', "'gripper' mu"),
        (b'# graspopt: {"metadata": {"gripper": {"fingers": 3}}}\ncx\n1\n', "unknown field"),
        (b'# graspopt: {"metadata": {"gripper": [1]}}\ncx\n1\n', "a JSON object"),
        (b'# graspopt: {"metadata": {"gripper": {"max_opening": -1}}}\ncx\n1\n', "max_opening"),
        (b"# graspopt: {oops\ncx\n1\n", "line 1 .metadata.: not valid JSON"),
    ],
)
def test_a_bad_csv_table_is_a_typed_error_naming_it(
    tmp_path: Path, data: bytes, needle: str
) -> None:
    path = tmp_path / "g.csv"
    path.write_bytes(data)
    with pytest.raises(InvalidGraspError, match=needle) as caught:
        read_table(path)
    assert str(path) in str(caught.value)


def test_a_broken_parquet_gripper_is_a_typed_error(tmp_path: Path) -> None:
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    table = pa.table({"cx": [0.0]}).replace_schema_metadata(
        {b"graspopt.mesh": b'{"gripper": {"mu": true}}'}
    )
    pq.write_table(table, tmp_path / "g.parquet")
    with pytest.raises(InvalidGraspError, match="'gripper' mu must be"):
        read_table(tmp_path / "g.parquet")
    with pytest.raises(InvalidGraspError, match="does not exist"):
        read_table(tmp_path / "missing.parquet")
