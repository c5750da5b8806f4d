"""Issue 11: a hypothesis sweep of every public entry point and CLI command with hostile input.

The property everywhere: a call returns, or raises a :class:`graspopt.GraspOptError`; nothing else
escapes (no numpy, qhull, solver or Python error), and a command exits 0, 1 or 2 with no
traceback. Inputs are drawn as arrays (:mod:`hostile`), so a failure shrinks to a small grasp or
polygon.

``make test`` runs a few examples of each property (and every entry point against a fixed list of
hostile values); ``make fuzz`` runs them for minutes (``HYPOTHESIS_PROFILE=fuzz``, see
``conftest.py``). The properties that plan polygons or run commands take a fraction of the
profile's examples (:data:`COSTLY`), so the whole sweep fits the fuzz run's budget.
"""

from __future__ import annotations

import contextlib
import io as text_io
import math
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import graspopt
from graspopt import (
    Contact,
    Grasp,
    GraspOptError,
    Polyhedral,
    ThreeJawGripper,
    TwoJawGripper,
    Weighted,
    edge_contact,
    face_contact,
    force_closure,
    plan,
    quality,
    quality_many,
    resist,
    torque_weight,
    wrench_from,
)
from graspopt import io as gio
from graspopt.cli import main
from graspopt.core import (
    as_force_set,
    characteristic_length,
    contact_wrench_basis,
    grasp_matrix,
    primitive_wrenches,
    support,
    tangent_basis,
)
from graspopt.examples import example
from graspopt.planning import as_planar_object, sweep_orientations
from hostile import (
    convex_polygons,
    grasp_arguments,
    hostile_values,
    nested,
    polygons,
    scalar_junk,
)

pytestmark = pytest.mark.fuzz

SCRATCH = settings(database=None, suppress_health_check=[HealthCheck.data_too_large])
"""Properties that change the working directory keep no example database (it is found by path)."""

COSTLY = settings(
    max_examples=max(10, settings.default.max_examples // 10),
    suppress_health_check=[HealthCheck.data_too_large],
)
"""A tenth of the profile's examples, for properties that plan or run a command per example."""

PAIR_POINTS = [[1.0, 0.0], [-1.0, 0.0]]
PAIR_NORMALS = [[-1.0, 0.0], [1.0, 0.0]]
TETRAHEDRON = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]


@contextlib.contextmanager
def in_scratch_folder() -> Iterator[Path]:
    """Run with the working directory in a fresh temporary folder (hostile paths stay there)."""
    here = Path.cwd()
    with tempfile.TemporaryDirectory() as folder:
        os.chdir(folder)
        try:
            yield Path(folder)
        finally:
            os.chdir(here)


def returns_or_raises_a_graspopt_error(call: Callable[[], Any]) -> Any:
    try:
        return call()
    except GraspOptError:
        return None


# -- every public function, one argument at a time --------------------------------------------

PAIR = Grasp(PAIR_POINTS, PAIR_NORMALS)
SPATIAL = Grasp(TETRAHEDRON, -TETRAHEDRON)

ENTRY_POINTS: dict[str, tuple[Callable[..., Any], dict[str, Any]]] = {
    "Grasp": (
        Grasp,
        {
            "points": TETRAHEDRON,
            "normals": -TETRAHEDRON,
            "mu": 0.5,
            "contact": "hard",
            "cone": "pyramid",
            "edges": 8,
            "lam": 1.0,
            "center": None,
            "torsion": None,
            "tangent": None,
        },
    ),
    "Grasp(soft)": (
        Grasp,
        {
            "points": TETRAHEDRON,
            "normals": -TETRAHEDRON,
            "contact": "soft",
            "torsion": 0.1,
            "cone": "exact",
            "tangent": np.roll(TETRAHEDRON, 1, axis=1),
        },
    ),
    "Grasp.from_contacts": (
        Grasp.from_contacts,
        {"contacts": [Contact((1.0, 0.0), (-1.0, 0.0)), Contact((-1.0, 0.0), (1.0, 0.0))]},
    ),
    "Grasp.from_dict": (Grasp.from_dict, {"data": PAIR.to_dict()}),
    "Grasp.replace": (PAIR.replace, {"mu": 0.3, "lam": 2.0, "edges": 4}),
    "Grasp.transformed": (SPATIAL.transformed, {"rotation": np.eye(3), "translation": [0, 0, 1]}),
    "Contact": (Contact, {"point": (0.0, 1.0), "normal": (0.0, -1.0), "mu": 0.3, "torsion": None}),
    "edge_contact": (
        edge_contact,
        {"start": [0.0, 0.0], "end": [1.0, 0.0], "normal": [0.0, 1.0], "mu": 0.3},
    ),
    "face_contact": (
        face_contact,
        {"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normal": [0, 0, 1], "mu": 0.3},
    ),
    "torque_weight": (torque_weight, {"rho": 0.5}),
    "characteristic_length": (characteristic_length, {"points": TETRAHEDRON, "center": None}),
    "wrench_from": (wrench_from, {"force": [0.0, -1.0, 0.0], "torque": [0, 0, 1], "lam": 1.0}),
    "Weighted": (Weighted, {"limits": [1.0, 2.0]}),
    "Polyhedral": (Polyhedral, {"A": [[1.0, 1.0]], "b": [1.5]}),
    "as_force_set": (as_force_set, {"norm": "l1"}),
    "tangent_basis": (tangent_basis, {"normals": [[0.0, 0.0, 1.0]]}),
    "contact_wrench_basis": (contact_wrench_basis, {"grasp": PAIR}),
    "grasp_matrix": (grasp_matrix, {"grasp": PAIR}),
    "primitive_wrenches": (primitive_wrenches, {"grasp": PAIR}),
    "support": (support, {"grasp": PAIR, "directions": [[0.0, 0.0, 1.0]], "norm": "l1"}),
    "force_closure": (force_closure, {"grasp": PAIR, "solver": None}),
    "resist": (resist, {"grasp": SPATIAL, "wrench": [0.0] * 5 + [0.1], "norm": "l1"}),
    "resist(l2)": (resist, {"grasp": SPATIAL, "wrench": [0.1] * 6, "norm": "l2", "solver": None}),
    "quality": (quality, {"grasp": PAIR, "norm": "l1", "method": "exact"}),
    "quality(hull)": (quality, {"grasp": SPATIAL, "norm": "linf", "method": "hull"}),
    "quality_many": (
        quality_many,
        {"grasps": [PAIR], "norm": "l1", "ids": ["a"], "errors": "raise", "chunksize": None},
    ),
    "example": (example, {"name": "antipodal-pair"}),
    "TwoJawGripper": (TwoJawGripper, {"max_opening": 2.0, "jaw_width": 1.0, "mu": 0.5}),
    "ThreeJawGripper": (
        ThreeJawGripper,
        {"jaw_directions": (0.0, 120.0, 240.0), "finger_length": 1.0, "mu": 0.5},
    ),
    "plan": (
        plan,
        {
            "polygon": SQUARE,
            "gripper": "two-jaw",
            "norm": "l1",
            "search": "candidates",
            "method": "hull",
            "lam": None,
            "mu": None,
        },
    ),
    "as_planar_object": (as_planar_object, {"shape": SQUARE, "lam": None}),
    "sweep_orientations": (
        sweep_orientations,
        {"polygon": SQUARE, "gripper": "three-jaw", "orientations": 3, "method": "hull"},
    ),
    "io.read_records": (gio.read_records, {"path": "table.json"}),
    "io.read_grasps": (gio.read_grasps, {"path": "table.json"}),
    "io.write_grasps": (gio.write_grasps, {"grasps": [PAIR], "path": "out.json", "ids": ["a"]}),
    "io.write_records": (gio.write_records, {"records": [{"a": 1}], "path": "out.csv"}),
    "io.cell_value": (gio.cell_value, {"value": "[1, 2]", "where": "cell"}),
    "io.grasp_from_record": (gio.grasp_from_record, {"record": PAIR.to_dict(), "where": "row"}),
    "io.check_output_path": (gio.check_output_path, {"path": "out.csv"}),
    "io.table_format": (gio.table_format, {"path": "out.csv"}),
}


FIXED_HOSTILE_VALUES: list[Any] = [
    None,
    True,
    "abc",
    b"\x00",
    math.nan,
    -math.inf,
    1e300,
    -1.0,
    10**400,
    1 + 2j,
    [],
    [[1.0, 2.0], [3.0]],
    np.array([]),
    np.array(np.nan),
    np.zeros((2, 2, 2)),
    np.array(["x", "y"]),
    {"a": 1},
    nested(3000),
    object(),
    np.array([[1, 0], [255, 0]], dtype=np.uint8),
    np.array([[0, 0, 1], [0, 1, 0], [1, 0, 0]], dtype=np.uint8),
    np.array([-128, 127], dtype=np.int8),
    np.array([[1e4, 0.5]], dtype=np.float16),
]
"""The hostile values every argument of every entry point meets in ``make test`` (small integer
and half-precision arrays among them: arithmetic in their own type wraps or overflows)."""


def _call_with(name: str, key: str, value: Any) -> None:
    call, arguments = ENTRY_POINTS[name]
    kwargs = {**arguments, key: value}
    with in_scratch_folder() as folder:
        gio.write_grasps([PAIR], folder / "table.json")
        returns_or_raises_a_graspopt_error(lambda: call(**kwargs))


@pytest.mark.parametrize(
    ("name", "key"),
    [(name, key) for name, (_, arguments) in sorted(ENTRY_POINTS.items()) for key in arguments],
)
def test_every_argument_of_every_entry_point_refuses_hostile_values(name: str, key: str) -> None:
    for value in FIXED_HOSTILE_VALUES:
        _call_with(name, key, value)


@SCRATCH
@given(name=st.sampled_from(sorted(ENTRY_POINTS)), data=st.data(), value=hostile_values)
def test_entry_points_refuse_drawn_hostile_arguments(
    name: str, data: st.DataObject, value: Any
) -> None:
    key = data.draw(st.sampled_from(sorted(ENTRY_POINTS[name][1])), label="argument")
    _call_with(name, key, value)


def test_the_sweep_covers_the_top_level_functions() -> None:
    covered = {name.split("(")[0].split(".")[0] for name in ENTRY_POINTS}
    skipped = {"available_solvers", "L1", "LInf", "ForceSet"}  # (no arguments)
    skipped |= {"Plan", "QualityBatch", "QualityResult", "ResistResult"}  # (results, not inputs)
    for name in graspopt.__all__:
        value = getattr(graspopt, name)
        if callable(value) and not (isinstance(value, type) and issubclass(value, Exception)):
            assert name in covered | skipped, f"{name} is not in the hostile-input sweep"


# -- grasps drawn as arrays --------------------------------------------------------------------


METHOD_SCALE = 1e100
"""Grasps with larger wrench entries are checked at the boundary only (their squared lengths
overflow: the methods normalise them, which is tested with the methods)."""


@pytest.mark.filterwarnings("ignore::graspopt.errors.UnitsWarning")  # (hostile scales warn)
@given(args=grasp_arguments(), norm=st.sampled_from(["l1", "linf"]))
def test_grasps_from_hostile_arrays_build_or_refuse(args: dict[str, Any], norm: str) -> None:
    grasp = returns_or_raises_a_graspopt_error(lambda: Grasp(**args))
    if grasp is None:
        return
    assert np.all(np.isfinite(grasp.points)) and np.all(np.isfinite(grasp.normals))
    assert np.allclose(np.linalg.norm(grasp.normals, axis=1), 1.0)
    assert math.isfinite(grasp.lam) and grasp.lam >= 0
    wrenches = primitive_wrenches(grasp)
    assert np.all(np.isfinite(wrenches))  # (the torques are representable)
    if np.max(np.abs(wrenches)) > METHOD_SCALE:
        return  # (the methods' scale-free numerics are tested in test_fuzz.py)
    result = returns_or_raises_a_graspopt_error(lambda: quality(grasp, norm, "hull"))
    if result is not None:
        assert result.value >= 0 or math.isnan(result.value)


@given(
    option=st.sampled_from(["tol", "max_iterations", "solver", "directions", "limit"]),
    value=scalar_junk,
    method=st.sampled_from(["exact", "sampled", "hull"]),
)
def test_method_options_refuse_hostile_values(option: str, value: Any, method: str) -> None:
    returns_or_raises_a_graspopt_error(lambda: quality(SPATIAL, "l1", method, **{option: value}))


# -- polygons drawn as arrays -------------------------------------------------------------------


@given(
    polygon=polygons(),
    offset=st.sampled_from([0.0, 1e8, -1e15, 1e17, 1e300]),
    scale=st.sampled_from([1.0, 2.0**-200, 1e-12, 1e12, 1e200]),
    gripper=st.sampled_from(["two-jaw", "three-jaw"]),
)
def test_polygons_plan_or_refuse(
    polygon: np.ndarray, offset: float, scale: float, gripper: str
) -> None:
    returns_or_raises_a_graspopt_error(
        lambda: plan(polygon * scale + offset, gripper, method="hull")
    )


@COSTLY
@given(
    polygon=convex_polygons(),
    offset=hnp.arrays(np.float64, (2,), elements=st.sampled_from([0.0, 1e6, -1e12, 1e15, 1e17])),
    gripper=st.sampled_from(["two-jaw", "three-jaw"]),
)
def test_far_polygons_plan_like_at_the_origin(
    polygon: np.ndarray, offset: np.ndarray, gripper: str
) -> None:
    reference = returns_or_raises_a_graspopt_error(lambda: plan(polygon, gripper, method="hull"))
    if reference is None:
        return
    moved = plan(polygon + offset, gripper, method="hull")  # (the same shape: see the strategy)
    assert len(moved.candidates) == len(reference.candidates)
    for a, b in zip(moved.candidates, reference.candidates, strict=True):
        assert math.isclose(a.value, b.value, rel_tol=1e-9, abs_tol=1e-12), (a, b)
    assert moved.notes == reference.notes


# -- files and the command line -----------------------------------------------------------------

TEXT_SHAPES = st.one_of(
    st.binary(max_size=64),
    st.text(max_size=64).map(lambda t: t.encode("utf-8")),
    st.text(max_size=32).map(lambda t: t.encode("utf-16")),
    st.sampled_from(
        [
            b'points,normals,mu\n"[[1,0],[-1,0]]","[[-1,0],[1,0]]",0.5,extra\n',
            b'[{"points": [[1, 0]], "normals": [[0, 1]], "mu": "abc"}]',
            b'{"type": "FeatureCollection", "features": 5}',
            b'{"grasps": 5}',
            b"[[0, 0], [1, 0], [0, 1]]",
            b"POLYGON ((0 0, 1 0, 0 1, 0 0))",
            b"[" * 3000 + b"]" * 3000,
            b"\xef\xbb\xbfpoints,normals\n",
            "caf\xe9".encode("latin-1"),
        ]
    ),
)


def _run_cli(argv: list[str]) -> tuple[int, str]:
    err = text_io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(text_io.StringIO()):
        status = main(argv)
    return status, err.getvalue()


@SCRATCH
@given(data=TEXT_SHAPES, suffix=st.sampled_from([".json", ".csv", ".geojson", ".wkt", ".txt"]))
def test_hostile_files_are_read_or_refused(data: bytes, suffix: str) -> None:
    with in_scratch_folder() as folder:
        path = folder / f"input{suffix}"
        path.write_bytes(data)
        returns_or_raises_a_graspopt_error(lambda: gio.read_records(path))
        returns_or_raises_a_graspopt_error(lambda: gio.read_grasps(path))
        returns_or_raises_a_graspopt_error(lambda: as_planar_object(path))
        for command in (["quality"], ["plan"], ["validate"]):
            status, err = _run_cli([*command, str(path)])
            assert status in (0, 1, 2) and "Traceback" not in err, (command, status, err)


CLI_VALUES = st.one_of(
    st.sampled_from(["-1", "0", "nan", "inf", "1e308", "1e-320", "x", "", "2**63", "1e12"]),
    st.sampled_from(["/nonexistent/r.csv", "r.xyz", "r", ".", "tcp://:1", "l1,foo", "[[1]]"]),
    st.text(max_size=6).filter(lambda t: "\x00" not in t),
)
"""Values for options: bad numbers, bad paths and addresses, text."""

CLI_OPTIONS = {
    "plan": (
        ["plan", "[[0, 0], [1, 0], [1, 1], [0, 1]]", "--method", "hull"],
        ["--mu", "--lam", "--max-opening", "--jaw-width", "--finger-length", "--top", "--plot"],
    ),
    "quality": (
        ["quality", "--points", "[[1, 0], [-1, 0]]", "--normals", "[[-1, 0], [1, 0]]"],
        ["--mu", "--edges", "--lam", "--center", "--torsion", "--contact", "--cone", "--norm"],
    ),
    "compare": (
        ["compare", "--suite", "planar-2", "--count", "1", "--methods", "exact"],
        ["--rtol", "--tol", "--count", "--seed", "--norms", "--out", "--scheduler"],
    ),
    "validate": (
        ["validate", "TABLE"],
        ["--rtol", "--atol", "--second-opinion", "--out", "--processes", "--scheduler"],
    ),
}


@SCRATCH
@given(command=st.sampled_from(sorted(CLI_OPTIONS)), data=st.data(), value=CLI_VALUES)
def test_hostile_options_are_usage_errors(command: str, data: st.DataObject, value: str) -> None:
    base, options = CLI_OPTIONS[command]
    flag = data.draw(st.sampled_from(options), label="option")
    with in_scratch_folder() as folder:
        table = folder / "table.csv"
        table.write_text(
            'points,normals,mu,reported_q\n"[[1,0],[-1,0]]","[[-1,0],[1,0]]",0.5,0.3\n'
        )
        argv = [str(table) if a == "TABLE" else a for a in base]
        status, err = _run_cli([*argv, flag, value])
    assert status in (0, 1, 2), (flag, value, status, err)
    assert "Traceback" not in err and "internal error" not in err, err
    if status == 2:
        assert len(err.strip().split("\n")) == 1, err
