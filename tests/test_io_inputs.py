"""graspopt.io under hostile input: numbers are plain ASCII, booleans are not numbers, a field named
twice is refused, every read or write failure is a typed error naming the file and the cell, and a
data-frame table (the mesh grasp tables) reads back with its dtypes and metadata."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

import graspopt
from graspopt import InvalidGraspError, examples, io
from graspopt.io._text import MAX_INT_DIGITS

PAIR = '"[[1, 0], [-1, 0]]","[[-1, 0], [1, 0]]"'
PAIR_JSON = {"points": [[1, 0], [-1, 0]], "normals": [[-1, 0], [1, 0]]}
UNWRITABLE = Path("/proc/graspopt-test.csv")
"""A path in an existing folder that the operating system refuses to create (Linux's /proc)."""
FULL = Path("/dev/full")
"""A device every write to which fails with 'No space left on device' (Linux)."""

needs_proc = pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux's /proc")
needs_full = pytest.mark.skipif(not FULL.exists(), reason="needs /dev/full")


def write(path: Path, text: str | bytes) -> Path:
    if isinstance(text, str):
        path.write_text(text, encoding="utf-8")
    else:
        path.write_bytes(text)
    return path


def full_disk(tmp_path: Path, name: str) -> Path:
    """A path (with the suffix of ``name``) whose writes fail as on a full disk."""
    link = tmp_path / name
    link.symlink_to(FULL)
    return link


# -- numbers are plain ASCII notation -----------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["0_5", "1_000", "５", "٣", "0x10", "1e5_0", "\u0661.5", "½", "true", "True"],
)
def test_only_plain_ascii_notation_is_a_number(text: str) -> None:
    assert io.number_value(text, "x") is None
    assert io.cell_value(text, "x") == text.strip()


@pytest.mark.parametrize("text", ["0.5", "-3", "+7", ".5", "5.", "1e-9", "-2.5E+3", "nan", "-inf"])
def test_plain_numbers_parse_as_python_writes_them(text: str) -> None:
    value = io.number_value(text, "x")
    expected = float(text) if any(c in text.lower() for c in ".en") else int(text)
    assert type(value) is type(expected)
    assert value == expected or (math.isnan(value) and math.isnan(expected))


@pytest.mark.parametrize("mu", ["0_5", "５", "٠.٥"])
def test_a_grasp_file_with_non_ascii_or_separated_digits_is_refused(
    tmp_path: Path, mu: str
) -> None:
    path = write(tmp_path / "g.csv", f"points,normals,mu\n{PAIR},{mu}\n")
    table = io.read_grasps(path)
    assert not table.grasps and "mu must be a number" in table.errors[0], table.errors


@pytest.mark.parametrize(
    ("field", "value"),
    [("points", [[True, 0], [-1, 0]]), ("mu", [True, 0.5]), ("mu", True), ("center", [0, False])],
)
def test_booleans_are_not_numbers(tmp_path: Path, field: str, value: Any) -> None:
    path = write(tmp_path / "g.json", json.dumps([{**PAIR_JSON, "mu": 0.5, field: value}]))
    table = io.read_grasps(path)
    assert not table.grasps and f"{field} must be" in table.errors[0], table.errors
    with pytest.raises(InvalidGraspError, match=field):
        graspopt.Grasp.from_dict({**PAIR_JSON, "mu": 0.5, field: value})


def test_a_numpy_boolean_array_is_not_numbers_either() -> None:
    with pytest.raises(InvalidGraspError, match="points"):
        graspopt.Grasp([[np.True_, 0], [-1, 0]], [[-1, 0], [1, 0]])


def test_a_csv_header_that_names_a_column_twice_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path / "g.csv", f"points,normals,mu,mu\n{PAIR},0.5,5\n")
    with pytest.raises(InvalidGraspError, match="'mu' appears twice"):
        io.read_grasps(path)


def test_a_json_object_that_names_a_key_twice_is_refused(tmp_path: Path) -> None:
    body = json.dumps(PAIR_JSON)[:-1] + ', "mu": 0.5, "mu": 5}'
    path = write(tmp_path / "g.json", f"[{body}]")
    with pytest.raises(InvalidGraspError, match="'mu' appears twice"):
        io.read_grasps(path)


@pytest.mark.parametrize("suffix", [".json", ".csv"])
def test_an_integer_of_thousands_of_digits_is_an_error_naming_where(
    tmp_path: Path, suffix: str
) -> None:
    digits = "7" * (MAX_INT_DIGITS + 1)
    if suffix == ".json":
        path = write(tmp_path / "g.json", json.dumps([PAIR_JSON])[:-2] + f', "edges": {digits}}}]')
        with pytest.raises(InvalidGraspError, match=f"{MAX_INT_DIGITS + 1:,} digits"):
            io.read_grasps(path)
    else:
        path = write(tmp_path / "g.csv", f"points,normals,edges\n{PAIR},{digits}\n")
        error = io.read_grasps(path).errors[0]
        assert "edges" in error and f"{MAX_INT_DIGITS + 1:,} digits" in error


# -- reading: every failure typed, naming the file ----------------------------------------------


BAD_TABLES = {
    "empty": b"",
    "latin-1": "cx,cy\ncaf\xe9,1\n".encode("latin-1"),
    "binary": b"\x00\x01\x02\xff",
    "blank lines": b"\n\n\n",
}


@pytest.mark.parametrize("kind", sorted(BAD_TABLES))
def test_a_bad_csv_table_is_an_error_naming_the_file(tmp_path: Path, kind: str) -> None:
    path = write(tmp_path / "t.csv", BAD_TABLES[kind])
    for read in (io.read_frame, io.read_records, io.read_grasps):
        with pytest.raises(InvalidGraspError, match=r"t.csv"):
            read(path)


def test_broken_parquet_metadata_is_an_error_naming_the_key(tmp_path: Path) -> None:
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    table = pa.table({"cx": [0.0]}).replace_schema_metadata({b"graspopt.mesh": b"{oops"})
    pq.write_table(table, tmp_path / "t.parquet")
    with pytest.raises(InvalidGraspError, match=r"graspopt.mesh.*not valid JSON"):
        io.read_frame(tmp_path / "t.parquet")


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("cx,cy\n1,2,3\n", "row 0: 3 cells for the header's 2 columns"),
        ("cx,cy\n1\n", "row 0: 1 cells"),
        ('# graspopt: {"dtypes": {"n": "int64"}}\nn\n1.5\n', "column 'n' row 0: '1.5' is not"),
        ('# graspopt: {"dtypes": {"b": "bool"}}\nb\nyes\n', "column 'b' row 0"),
        ('# graspopt: {"dtypes": {"n": "int64"}}\nn\n\n7\n\n', ""),  # (blank lines are skipped)
        ('# graspopt: {"dtypes": {"n": "no-such-type"}}\nn\n1\n', "pandas does not know"),
        ("# graspopt: [1, 2]\nn\n1\n", "a JSON object"),
        ('# graspopt: {"metadata": 5}\nn\n1\n', "JSON objects"),
    ],
)
def test_a_cell_that_does_not_fit_is_an_error_naming_row_and_column(
    tmp_path: Path, text: str, needle: str
) -> None:
    path = write(tmp_path / "t.csv", text)
    if not needle:
        frame, _ = io.read_frame(path)
        assert frame["n"].tolist() == [7]
        return
    with pytest.raises(InvalidGraspError, match=needle.replace("(", r"\(").replace("'", "'")):
        io.read_frame(path)


def test_numeric_columns_name_the_first_bad_cell(tmp_path: Path) -> None:
    path = write(tmp_path / "t.csv", "cx,cy,angle\n1,2,0\n3,x,0\n4,5,\n")
    frame, _ = io.read_frame(path)
    with pytest.raises(InvalidGraspError, match="column 'cy' row 1: 'x' is not a number"):
        io.numeric_columns(frame, ["cx", "cy"], str(path))
    with pytest.raises(InvalidGraspError, match="column 'angle' row 2: an empty cell"):
        io.numeric_columns(frame, ["cx", "angle"], str(path))
    with pytest.raises(InvalidGraspError, match=r"lacks the column.*az"):
        io.numeric_columns(frame, ["cx", "az"], str(path))
    bools = pd.DataFrame({"cx": [True, False]})
    with pytest.raises(InvalidGraspError, match="True is not a number"):
        io.numeric_columns(bools, ["cx"], "t")
    infinite = pd.DataFrame({"cx": [1.0, math.inf]})
    with pytest.raises(InvalidGraspError, match="row 1: inf, not a finite number"):
        io.numeric_columns(infinite, ["cx"], "t")
    assert io.numeric_columns(frame.iloc[:1], ["cx", "cy"], "t").tolist() == [[1.0, 2.0]]


# -- writing: every failure typed, naming the file and the cell ---------------------------------


def mesh_like_frame() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "object": ["box", "can, tall", 'say "hi"', "line\nbreak", "#hash", "café ☃"],
            "grasp_id": np.arange(6, dtype=np.int64),
            "cx": [0.1, -2.5e-300, 5e-324, 1e300, math.nan, math.inf],
            "angle": np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], dtype=np.float32),
            "force_closure": [True, False, True, True, False, True],
            "n": pd.array([1, None, 3, 4, 5, 6], dtype="Int64"),
            "ok": pd.array([True, None, False, True, True, True], dtype="boolean"),
            "status": pd.Series(["ok", None, "no_contact", "ok", "ok", "ok"], dtype=object),
        }
    )


METADATA = {
    "gripper": {"max_opening": 0.085, "mu": np.float64(0.5)},
    "seed": np.int64(1),
    "scale": np.float32(0.25),
    "flags": [np.bool_(True), None, "x"],
    "centre": np.array([0.0, 1.5]),
}
PLAIN_METADATA = {
    "gripper": {"max_opening": 0.085, "mu": 0.5},
    "seed": 1,
    "scale": 0.25,
    "flags": [True, None, "x"],
    "centre": [0.0, 1.5],
}


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_frame_and_its_metadata_read_back_exactly(tmp_path: Path, suffix: str) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    frame = mesh_like_frame()
    path = io.write_frame(frame, tmp_path / f"t{suffix}", METADATA)
    back, metadata = io.read_frame(path)
    assert metadata == PLAIN_METADATA
    assert list(back.columns) == list(frame.columns)
    assert back.dtypes.tolist() == frame.dtypes.tolist()
    pd.testing.assert_frame_equal(back, frame, check_exact=True)


def test_a_csv_without_metadata_is_read_with_inferred_types(tmp_path: Path) -> None:
    path = write(tmp_path / "t.csv", "object,grasp_id,cx,note\nbox,0,0.5,\ncan,1,,x\n")
    frame, metadata = io.read_frame(path)
    assert metadata == {}
    assert frame.grasp_id.dtype == np.int64 and frame.cx.dtype == np.float64
    assert frame.cx.iloc[0] == 0.5 and math.isnan(frame.cx.iloc[1])
    assert frame.object.tolist() == ["box", "can"] and frame.note.isna().tolist() == [True, False]


def test_a_frame_table_is_skipped_by_the_records_reader_metadata_line(tmp_path: Path) -> None:
    frame = pd.DataFrame({"points": ["[[1, 0], [-1, 0]]"], "normals": ["[[-1, 0], [1, 0]]"]})
    path = io.write_frame(frame, tmp_path / "g.csv", {"scale": 1.0})
    assert io.read_grasps(path).ids == ["0"]


@pytest.mark.parametrize(
    ("frame", "metadata", "needle"),
    [
        (pd.DataFrame({"id": pd.Series(["a\ud800"], dtype=object)}), {}, "row 0: text that cannot"),
        (pd.DataFrame({"a": [[1, 2]]}), {}, "column 'a' row 0: a text column holds text"),
        (pd.DataFrame({"a": [1 + 2j]}), {}, "complex128 column cannot be written"),
        (pd.DataFrame([[1, 2]], columns=["a", "a"]), {}, "'a' appears twice"),
        (pd.DataFrame({1: [1]}), {}, "a column name is text"),
        (pd.DataFrame({"a": [1]}), {"x": object()}, r"metadata\['x'\]: a value of type object"),
        (pd.DataFrame({"a": [1]}), {"x": math.nan}, r"metadata\['x'\]: nan"),
        (pd.DataFrame({"a": [1]}), {"x": 10 ** (MAX_INT_DIGITS + 5)}, "more than 4,300 digits"),
        (pd.DataFrame({"a": [1]}), {7: 1}, "a key is text"),
        (pd.DataFrame({"a": [1]}), 5, "metadata is a mapping"),
        ([{"a": 1}], {}, "a pandas DataFrame"),
    ],
)
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_what_cannot_be_written_is_refused_before_writing(
    tmp_path: Path, frame: Any, metadata: Any, needle: str, suffix: str
) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    path = tmp_path / f"t{suffix}"
    with pytest.raises(InvalidGraspError, match=needle):
        io.write_frame(frame, path, metadata)
    assert not path.exists()


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_attrs_are_not_written(tmp_path: Path, suffix: str) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    frame = pd.DataFrame({"cx": [0.0]})
    frame.attrs = {"seconds": np.float64(1.5), "odd": object()}  # (pyarrow warned, then dropped)
    back, _ = io.read_frame(io.write_frame(frame, tmp_path / f"t{suffix}"))
    assert back.attrs == {} and frame.attrs["seconds"] == 1.5


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_numpy_scalars_are_metadata(tmp_path: Path, suffix: str) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    path = io.write_frame(
        pd.DataFrame({"cx": [0.0]}), tmp_path / f"t{suffix}", {"seed": np.int64(1)}
    )
    assert io.read_frame(path)[1] == {"seed": 1}


@pytest.mark.parametrize(
    "target",
    ["missing/t.csv", "folder.parquet", "t.txt", "t.json", "unwritable"],
)
def test_a_path_that_cannot_be_written_is_refused(tmp_path: Path, target: str) -> None:
    (tmp_path / "folder.parquet").mkdir()
    if target == "unwritable":
        if not Path("/proc").is_dir():
            pytest.skip("needs Linux's /proc")
        path = UNWRITABLE
    else:
        path = tmp_path / target
    with pytest.raises(InvalidGraspError, match=str(path)):
        io.write_frame(pd.DataFrame({"cx": [0.0]}), path)
    if target not in ("t.txt", "t.json"):
        with pytest.raises(InvalidGraspError, match=str(path)):
            io.write_records([{"a": 1}], path)


@needs_proc
def test_check_writable_creates_nothing_and_keeps_what_exists(tmp_path: Path) -> None:
    new, old = tmp_path / "new.csv", write(tmp_path / "old.csv", "keep me")
    assert io.check_writable(new) == new and not new.exists()
    assert io.check_writable(old) == old and old.read_text() == "keep me"
    with pytest.raises(InvalidGraspError, match="cannot be written"):
        io.check_writable(UNWRITABLE)


@needs_full
@pytest.mark.parametrize("suffix", [".csv", ".json", ".parquet"])
def test_a_full_disk_is_an_error_naming_the_file(tmp_path: Path, suffix: str) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    path = full_disk(tmp_path, f"t{suffix}")
    with pytest.raises(InvalidGraspError, match=f"t{suffix}: cannot be written"):
        io.write_records([{"a": 1.5, "id": "x"}], path)
    if suffix != ".json":
        with pytest.raises(InvalidGraspError, match=f"t{suffix}: cannot be written"):
            io.write_frame(pd.DataFrame({"a": [1.5]}), path)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_lone_surrogate_id_is_an_error_naming_the_record(tmp_path: Path, suffix: str) -> None:
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    with pytest.raises(InvalidGraspError, match=r"record 1 field 'id'.*surrogates"):
        io.write_grasps(
            [examples.antipodal_pair()] * 2, tmp_path / f"g{suffix}", ids=["a", "b\ud800"]
        )


def test_a_lone_surrogate_id_is_escaped_in_json_and_reads_back(tmp_path: Path) -> None:
    path = io.write_grasps([examples.antipodal_pair()], tmp_path / "g.json", ids=["b\ud800"])
    assert path.read_bytes().isascii()
    assert io.read_grasps(path).ids == ["b\ud800"]


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_huge_integers_are_refused_naming_the_field(tmp_path: Path, suffix: str) -> None:
    with pytest.raises(InvalidGraspError, match=r"x.*more than 4,300 digits"):
        io.write_records([{"x": 10**5000}], tmp_path / f"r{suffix}")


def test_records_of_numpy_scalars_and_nan_write_standard_json(tmp_path: Path) -> None:
    rows = [{"n": np.int64(3), "q": math.nan, "u": math.inf, "ok": np.bool_(True)}]
    path = io.write_records(rows, tmp_path / "r.json")

    def refuse(name: str) -> None:
        raise AssertionError(f"{name} is not JSON")

    assert json.loads(path.read_text(), parse_constant=refuse) == [
        {"n": 3, "q": None, "u": None, "ok": True}
    ]


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_records_of_unknown_types_are_refused(tmp_path: Path, suffix: str) -> None:
    with pytest.raises(InvalidGraspError, match=r"r\.\w+.*'a'.*a value of type object"):
        io.write_records([{"a": object()}], tmp_path / f"r{suffix}")
    assert not (tmp_path / f"r{suffix}").exists()
