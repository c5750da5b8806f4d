"""graspopt.io: grasp files round-trip in every format; bad files are refused clearly."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import graspopt
from graspopt import InvalidGraspError, examples, io
from graspopt.io._text import MAX_JSON_DEPTH

FORMATS = ["json", "csv", "parquet"]


def sample_grasps() -> list[graspopt.Grasp]:
    soft = examples.sphere_tetrahedron().replace(
        contact="soft", torsion=[0.1, 0.2, 0.1, 0.3], cone="exact", tangent=np.eye(3)[[1, 0, 0, 1]]
    )
    return [
        examples.paper_triangle(),
        examples.sphere_tetrahedron(),
        soft,
        examples.antipodal_pair().replace(contact="frictionless", lam=0.25, center=[0.1, -0.2]),
    ]


@pytest.mark.parametrize("suffix", FORMATS)
def test_grasps_round_trip_field_by_field(tmp_path: Path, suffix: str) -> None:
    if suffix == "parquet":
        pytest.importorskip("pyarrow")
    grasps = sample_grasps()
    path = io.write_grasps(grasps, tmp_path / f"g.{suffix}", ids=["a", "b", "c", "d"])
    table = io.read_grasps(path)
    assert table.ids == ["a", "b", "c", "d"] and not table.errors
    for before, after in zip(grasps, table.grasps, strict=True):
        for field, value in before.arguments().items():
            other = getattr(after, field)
            assert (value is None and other is None) or np.array_equal(value, other), field


def test_to_dict_is_json_and_from_dict_inverts_it() -> None:
    for g in sample_grasps():
        data = json.loads(json.dumps(g.to_dict()))
        again = graspopt.Grasp.from_dict(data)
        assert graspopt.quality(again, "l1").value == graspopt.quality(g, "l1").value


def test_from_dict_names_unknown_and_missing_fields() -> None:
    with pytest.raises(InvalidGraspError, match="'colour'"):
        graspopt.Grasp.from_dict({"points": [[1, 0]], "normals": [[-1, 0]], "colour": 1})
    with pytest.raises(InvalidGraspError, match="normals"):
        graspopt.Grasp.from_dict({"points": [[1, 0]]})


def test_a_bad_record_is_reported_and_the_others_are_read(tmp_path: Path) -> None:
    path = tmp_path / "mixed.json"
    good = examples.antipodal_pair().to_dict()
    path.write_text(json.dumps([good, {"points": [[1, 0]], "normals": [[1, 0], [0, 1]]}, good]))
    table = io.read_grasps(path)
    assert len(table.grasps) == 2 and table.rows == [0, 2]
    assert "record 1" in table.errors[1] and "normals" in table.errors[1]


def test_outward_normals_are_flipped(tmp_path: Path) -> None:
    path = tmp_path / "out.json"
    path.write_text(json.dumps([{"points": [[1, 0]], "normals": [[1, 0]], "normals_point": "out"}]))
    assert io.read_grasps(path).grasps[0].normals.tolist() == [[-1.0, 0.0]]


def test_unknown_fields_are_kept_and_listed(tmp_path: Path) -> None:
    path = tmp_path / "extra.json"
    path.write_text(json.dumps([{**examples.antipodal_pair().to_dict(), "obj_key": "mug"}]))
    table = io.read_grasps(path)
    assert table.ignored == ("obj_key",) and table.extra[0] == {"obj_key": "mug"}


@pytest.mark.parametrize(
    "content, message",
    [
        (b"\x00\x01\x02binary", "binary"),
        ("points;é".encode("latin-1"), "not UTF-8"),
        (b"[" * (MAX_JSON_DEPTH + 10) + b"]" * (MAX_JSON_DEPTH + 10), "nested"),
        (b"{not json", "not valid JSON"),
        (b'{"grasps": 5}', "list of objects"),
        (b"[]", "no records"),
    ],
)
def test_bad_json_files_are_refused_with_the_reason(
    tmp_path: Path, content: bytes, message: str
) -> None:
    path = tmp_path / "bad.json"
    path.write_bytes(content)
    with pytest.raises(InvalidGraspError, match=message):
        io.read_grasps(path)


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "utf-16"])
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_csv_in_utf8_with_or_without_bom_utf16_and_crlf(
    tmp_path: Path, encoding: str, newline: str
) -> None:
    text = newline.join(
        ["id,points,normals,mu", 'é,"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]",0.5', ""]
    )
    path = tmp_path / "g.csv"
    path.write_bytes(text.encode(encoding))
    table = io.read_grasps(path)
    assert table.ids == ["é"] and table.grasps[0].mu.tolist() == [0.5, 0.5]


def test_a_long_csv_cell_is_read(tmp_path: Path) -> None:
    n = 3000  # a 3000-contact grasp: one cell of about 150 KB (Python's csv default is 128 KiB)
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    points = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    g = graspopt.Grasp(points, -points, mu=0.3)
    path = io.write_grasps([g], tmp_path / "big.csv")
    assert io.read_grasps(path).grasps[0].n_contacts == n


def test_output_paths_are_checked_before_any_work(tmp_path: Path) -> None:
    with pytest.raises(InvalidGraspError, match="does not exist"):
        io.check_output_path(tmp_path / "missing" / "r.csv")
    with pytest.raises(InvalidGraspError, match=r"\.xyz"):
        io.check_output_path(tmp_path / "r.xyz")
    with pytest.raises(InvalidGraspError, match="folder"):
        io.check_output_path(tmp_path / "dir.csv") if (
            tmp_path / "dir.csv"
        ).mkdir() is None else None
