"""Files and the mesh commands under hostile input, by hypothesis.

Every malformed file (random bytes, truncated JSON, CSV and Parquet, a wrong type in any field,
huge numbers, odd Unicode) given to a reader is read or refused with a
:class:`graspopt.GraspOptError` that names the file, or the field it is about; what graspopt
writes reads back exactly (data-frame tables with their dtypes and metadata, grasp files field by
field, JSON records); and ``sample``, ``label`` and ``quality``, run in-process with hostile
argument lists, exit with a documented status (0, 1 or 2) and never a traceback.

``make test`` runs a few examples of each property, ``make fuzz`` thousands (see ``conftest.py``);
the properties that run a mesh command take a tenth of the profile's examples.
"""

from __future__ import annotations

import contextlib
import csv
import io as text_io
import json
import math
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import graspopt
from graspopt import GraspOptError, examples
from graspopt import io as gio
from graspopt.cli import main
from graspopt.io._text import MAX_INT_DIGITS
from hostile import EXTREMES, grasp_arguments

pytestmark = pytest.mark.fuzz

SCRATCH = settings(database=None, suppress_health_check=[HealthCheck.data_too_large])
"""Properties that write files keep no example database (their paths are fresh each time)."""

COSTLY = settings(
    database=None,
    max_examples=max(8, settings.default.max_examples // 10),
    suppress_health_check=[HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)
"""A tenth of the profile's examples, for properties that run a mesh command per example."""

HAS_PYARROW = bool(__import__("importlib").util.find_spec("pyarrow"))
SUFFIXES = [".json", ".csv", ".parquet"] if HAS_PYARROW else [".json", ".csv"]
FRAME_SUFFIXES = [".csv", ".parquet"] if HAS_PYARROW else [".csv"]


@contextlib.contextmanager
def scratch() -> Iterator[Path]:
    with tempfile.TemporaryDirectory() as folder:
        yield Path(folder)


def read_or_refuse(call: Callable[[], Any], path: Path) -> Any:
    """``call()``, or ``None`` if it raised a graspopt error that names ``path``."""
    try:
        return call()
    except GraspOptError as exc:
        assert path.name in str(exc), exc
        return None


def readers(path: Path) -> list[Callable[[], Any]]:
    out: list[Callable[[], Any]] = [
        lambda: gio.read_records(path),
        lambda: gio.read_grasps(path),
    ]
    if path.suffix != ".json":
        out.append(lambda: gio.read_frame(path))
        out.append(lambda: _mesh_read_table(path))
    return out


def _mesh_read_table(path: Path) -> Any:
    from graspopt.mesh import read_table

    return read_table(path)


# -- malformed files ------------------------------------------------------------------------------

ODD_TEXT = st.text(
    alphabet=st.one_of(
        st.characters(codec="utf-8"),
        st.sampled_from(["\x00", "\r", "\n", '"', ",", "#", "\ufeff", "٣", "５", "_", "\u2028"]),
    ),
    max_size=40,
)

HUGE_NUMBERS = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30).map(str),
    st.sampled_from(["7" * (MAX_INT_DIGITS + 1), "1" * 400, "1e400", "-1e-400", "1" * 5000 + ".5"]),
    st.sampled_from([repr(x) for x in EXTREMES]),
)


@SCRATCH
@given(data=st.binary(max_size=200), suffix=st.sampled_from(SUFFIXES))
def test_random_bytes_are_read_or_refused_naming_the_file(data: bytes, suffix: str) -> None:
    with scratch() as folder:
        path = folder / f"table{suffix}"
        path.write_bytes(data)
        for read in readers(path):
            read_or_refuse(read, path)


def _valid_files() -> list[tuple[str, bytes]]:
    """(suffix, contents) of grasp files and data-frame tables graspopt writes, each format."""
    grasps = [examples.paper_triangle(), examples.sphere_tetrahedron()]
    frame = pd.DataFrame({"object": ["box", "can"], "cx": [0.5, math.nan], "n": [1, 2]})
    with scratch() as folder:
        paths = [gio.write_grasps(grasps, folder / f"g{s}", ids=["a", "b"]) for s in SUFFIXES]
        paths += [gio.write_frame(frame, folder / f"f{s}", {"scale": 0.5}) for s in FRAME_SUFFIXES]
        return [(p.suffix, p.read_bytes()) for p in paths]


VALID_FILES = _valid_files()


@SCRATCH
@given(which=st.sampled_from(range(len(VALID_FILES))), cut=st.floats(min_value=0.0, max_value=1.0))
def test_truncated_files_are_read_or_refused_naming_the_file(which: int, cut: float) -> None:
    suffix, data = VALID_FILES[which]
    with scratch() as folder:
        path = folder / f"truncated{suffix}"
        path.write_bytes(data[: int(cut * len(data))])
        for read in readers(path):
            read_or_refuse(read, path)


JSON_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**40), max_value=10**40),
        st.floats(allow_nan=True, allow_infinity=True),
        ODD_TEXT,
    ),
    lambda children: st.one_of(
        st.lists(children, max_size=3), st.dictionaries(ODD_TEXT, children, max_size=3)
    ),
    max_leaves=6,
)

GRASP_FIELDS = ["points", "normals", "mu", "contact", "cone", "edges", "lam", "center", "torsion"]


@SCRATCH
@given(field=st.sampled_from([*GRASP_FIELDS, "normals_point"]), value=JSON_VALUES)
def test_a_wrong_type_in_any_field_is_an_error_naming_the_field(field: str, value: Any) -> None:
    record = {**examples.sphere_tetrahedron().to_dict(), "id": "g", field: value}
    with scratch() as folder:
        path = folder / "grasps.json"
        path.write_text(json.dumps([record]))
        table = read_or_refuse(lambda: gio.read_grasps(path), path)
        if table is not None and table.errors:
            message = table.errors[0]
            assert str(path) in message, message
            named = {field} | ({"points", "normals", "contact"} if field in GRASP_FIELDS else set())
            assert any(name in message for name in named), (field, message)


@SCRATCH
@given(cell=st.one_of(ODD_TEXT, HUGE_NUMBERS), column=st.sampled_from(["mu", "edges", "points"]))
def test_odd_unicode_and_huge_numbers_in_csv_cells_are_read_or_refused(
    cell: str, column: str
) -> None:
    cells = {"points": "[[1, 0, 0], [-1, 0, 0]]", "normals": "[[-1, 0, 0], [1, 0, 0]]", "mu": "0.5"}
    cells[column] = cell
    with scratch() as folder:
        path = folder / "grasps.csv"
        with path.open("w", encoding="utf-8", newline="") as handle:
            writer = csv.writer(handle)  # (quotes a cell holding a line break of either kind)
            writer.writerows([list(cells), list(cells.values())])
        table = read_or_refuse(lambda: gio.read_grasps(path), path)
        if table is not None and table.errors:
            assert str(path) in table.errors[0] and column in table.errors[0], table.errors


# -- what graspopt writes reads back exactly ------------------------------------------------------

TEXT = st.text(
    alphabet=st.characters(codec="utf-8", exclude_characters="\x00"), min_size=1, max_size=12
)


@st.composite
def frames(draw: st.DrawFn) -> pd.DataFrame:
    rows = draw(st.integers(min_value=0, max_value=5))
    names = draw(st.lists(TEXT, min_size=1, max_size=5, unique=True))
    columns: dict[str, Any] = {}
    for name in names:
        kind = draw(st.sampled_from(["float", "float32", "int", "bool", "text", "Int64"]))
        if kind == "float":
            values = draw(hnp.arrays(np.float64, rows, elements=st.floats()))
        elif kind == "float32":
            values = draw(hnp.arrays(np.float32, rows, elements=st.floats(width=32)))
        elif kind == "int":
            values = draw(hnp.arrays(np.int64, rows))
        elif kind == "bool":
            values = draw(hnp.arrays(np.bool_, rows))
        elif kind == "text":
            values = pd.Series(draw(st.lists(TEXT, min_size=rows, max_size=rows)), dtype=object)
        else:
            ints = st.one_of(st.none(), st.integers(min_value=-(2**63), max_value=2**63 - 1))
            values = pd.array(draw(st.lists(ints, min_size=rows, max_size=rows)), dtype="Int64")
        columns[name] = values
    return pd.DataFrame(columns)


METADATA = st.dictionaries(
    TEXT,
    st.recursive(
        st.one_of(
            st.none(),
            st.booleans(),
            st.integers(min_value=-(10**300), max_value=10**300),
            st.floats(allow_nan=False, allow_infinity=False),
            TEXT,
        ),
        lambda children: st.one_of(
            st.lists(children, max_size=3), st.dictionaries(TEXT, children, max_size=3)
        ),
        max_leaves=8,
    ),
    max_size=4,
)


@SCRATCH
@given(frame=frames(), metadata=METADATA, suffix=st.sampled_from(FRAME_SUFFIXES))
def test_a_frame_and_its_metadata_round_trip_exactly(
    frame: pd.DataFrame, metadata: dict[str, Any], suffix: str
) -> None:
    with scratch() as folder:
        path = gio.write_frame(frame, folder / f"t{suffix}", metadata)
        back, meta = gio.read_frame(path)
    assert meta == metadata
    assert back.dtypes.tolist() == frame.dtypes.tolist()
    pd.testing.assert_frame_equal(back, frame, check_exact=True)


@pytest.mark.filterwarnings("ignore::graspopt.UnitsWarning")
@SCRATCH
@given(args=grasp_arguments(hostile=False), suffix=st.sampled_from(SUFFIXES))
def test_grasps_round_trip_field_by_field(args: dict[str, Any], suffix: str) -> None:
    try:
        grasp = graspopt.Grasp(**args)
    except GraspOptError:
        assume(False)
        return
    with scratch() as folder:
        path = gio.write_grasps([grasp], folder / f"g{suffix}", ids=["g"])
        table = gio.read_grasps(path)
    assert not table.errors and table.ids == ["g"], table.errors
    for field, value in grasp.arguments().items():
        other = getattr(table.grasps[0], field)
        assert (value is None and other is None) or np.array_equal(value, other), field


RECORDS = st.lists(
    st.dictionaries(
        TEXT,
        st.one_of(
            st.none(),
            st.booleans(),
            st.integers(min_value=-(10**300), max_value=10**300),
            st.floats(allow_nan=False, allow_infinity=False),
            TEXT,
            st.lists(st.floats(allow_nan=False, allow_infinity=False), max_size=3),
        ),
        max_size=4,
    ),
    min_size=1,
    max_size=4,
)


@SCRATCH
@given(records=RECORDS)
def test_json_records_round_trip_exactly(records: list[dict[str, Any]]) -> None:
    with scratch() as folder:
        path = gio.write_records(records, folder / "r.json")
        assert gio.read_records(path) == records


# -- the mesh commands and quality with hostile argument lists -----------------------------------

HOSTILE_ARGUMENTS = st.one_of(
    st.sampled_from(
        [
            "-1",
            "0",
            "nan",
            "inf",
            "1e308",
            "1e12",
            "2**63",
            "0_5",
            "１",
            "",
            "x",
            "/nonexistent/x.csv",
            "x.xyz",
            ".",
            "/proc/x.csv",
            "out.json",
            "MESH",
            "TABLE",
            "\ud800",
            "a\nb",
            "9" * 5000,
        ]
    ),
    st.sampled_from(["0.5", "3", "0.01", "0.2", "exact", "pyramid", "q1", "mu_star", "OUT.png"]),
    st.text(max_size=6).filter(lambda t: "\x00" not in t),
)
"""Option values: bad numbers, bad paths, the inputs in the wrong place, odd text, and some
valid ones (so that some runs get to the work)."""

SAMPLE_OPTIONS = ["--n", "--seed", "--approach-angles", "--scale", "--engine", "--out", "--mu"]
SAMPLE_OPTIONS += ["--max-opening", "--min-opening", "--finger-length", "--torsion"]
LABEL_OPTIONS = ["--samples", "--seed", "--top", "--scale", "--by", "--cone", "--plot", "--out"]
LABEL_OPTIONS += ["--mu", "--max-opening", "--palm-depth"]
QUALITY_OPTIONS = ["--norm", "--method", "--solver", "--tol", "--out", "--processes", "--mu"]
QUALITY_OPTIONS += ["--points", "--edges", "--id"]

EXPENSIVE = {"--n": 20, "--samples": 4, "--approach-angles": 16, "--top": 10**6}
"""Options whose large valid values are slow (or, for --top, harmless): a drawn value above the
bound is replaced by the bound, so each example stays fast."""


@pytest.fixture(scope="module")
def mesh_inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """A 4 x 6 x 5 cm box as STL, and a table of two grasps sampled on it."""
    trimesh = pytest.importorskip("trimesh")
    folder = tmp_path_factory.mktemp("mesh")
    mesh = folder / "box.stl"
    trimesh.creation.box(extents=[0.04, 0.06, 0.05]).export(mesh)
    table = folder / "grasps.csv"
    assert main(["sample", str(mesh), "--n", "2", "--out", str(table)]) == 0
    return {"MESH": str(mesh), "TABLE": str(table)}


def run(argv: list[str]) -> tuple[int, str]:
    err = text_io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(text_io.StringIO()):
        status = main(argv)
    return status, err.getvalue()


def bounded(flag: str, value: str) -> str:
    limit = EXPENSIVE.get(flag)
    try:
        return str(min(int(value), limit)) if limit is not None and int(value) > limit else value
    except ValueError:
        return value


@COSTLY
@given(data=st.data())
def test_mesh_commands_with_hostile_arguments_exit_as_documented(
    mesh_inputs: dict[str, str], data: st.DataObject
) -> None:
    command = data.draw(st.sampled_from(["sample", "label"]), label="command")
    options = SAMPLE_OPTIONS if command == "sample" else LABEL_OPTIONS
    flags = data.draw(st.lists(st.sampled_from(options), min_size=1, max_size=3), label="flags")
    with scratch() as folder:
        names = {
            **mesh_inputs,
            "out.json": str(folder / "out.json"),
            "OUT.png": str(folder / "f.png"),
        }
        base = ["sample", "MESH", "--n", "2"] if command == "sample" else ["label", "MESH", "TABLE"]
        argv = [names.get(a, a) for a in base] + ["--out", str(folder / "out.csv")]
        for flag in flags:
            value = bounded(flag, data.draw(HOSTILE_ARGUMENTS, label=flag))
            argv += [flag, names.get(value, value)]
        status, err = run(argv)
    event(f"{command} exit status {status}")
    assert status in (0, 1, 2), (argv, status, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    if status == 2:
        assert len(err.strip().splitlines()) == 1, err


@SCRATCH
@given(data=st.data())
def test_quality_with_hostile_arguments_exits_as_documented(data: st.DataObject) -> None:
    flags = data.draw(st.lists(st.sampled_from(QUALITY_OPTIONS), min_size=1, max_size=3))
    with scratch() as folder:
        grasps = gio.write_grasps([examples.antipodal_pair()], folder / "g.json")
        names = {"TABLE": str(grasps), "MESH": str(grasps), "out.json": str(folder / "o.json")}
        source = data.draw(st.sampled_from(["file", "inline"]), label="source")
        argv = ["quality", str(grasps)] if source == "file" else ["quality"]
        if source == "inline":
            argv += ["--points", "[[1, 0], [-1, 0]]", "--normals", "[[-1, 0], [1, 0]]"]
        for flag in flags:
            value = data.draw(HOSTILE_ARGUMENTS, label=flag)
            argv += [flag, names.get(value, value)]
        status, err = run(argv)
    event(f"quality exit status {status}")
    assert status in (0, 1, 2), (argv, status, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)


def test_the_expensive_options_are_bounded_by_the_parser() -> None:
    """(The bounds above only keep the fuzz fast: the parser has its own, larger ones.)"""
    from graspopt.cli._mesh_commands import MAX_APPROACH_ANGLES, MAX_ROBUST_SAMPLES, MAX_SAMPLED

    assert EXPENSIVE["--n"] <= MAX_SAMPLED and EXPENSIVE["--samples"] <= MAX_ROBUST_SAMPLES
    assert EXPENSIVE["--approach-angles"] <= MAX_APPROACH_ANGLES
