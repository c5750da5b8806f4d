"""Issue 11, the boundary: every public entry point refuses a bad argument with a typed error that
names it (regression tests for each example of the issue), and the grasp-size bound holds before
anything is allocated."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt import (
    Contact,
    Grasp,
    GraspOptError,
    InvalidGraspError,
    Polyhedral,
    ProblemTooLargeError,
    Weighted,
    edge_contact,
    face_contact,
    force_closure,
    quality_many,
    resist,
    torque_weight,
    wrench_from,
)
from graspopt.core._arrays import numeric_array, real_number, whole_number
from graspopt.core._forcesets import as_force_set
from graspopt.core._grasp import MAX_EDGES, MAX_GENERATORS, characteristic_length

TETRAHEDRON = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
PAIR = ([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]])

BOUNDARY_SECONDS = 2.0
"""A refusal happens before any work: far below the seconds `edges=10**9` took to allocate."""


def tetrahedron(**options: Any) -> Grasp:
    return Grasp(TETRAHEDRON, -TETRAHEDRON, **options)


ISSUE_EXAMPLES: list[tuple[str, Any, type[GraspOptError], str]] = [
    ("mu='abc'", lambda: tetrahedron(mu="abc"), InvalidGraspError, "mu must be a number"),
    ("lam=None", lambda: tetrahedron(lam=None), InvalidGraspError, "lam must be"),
    ("lam=[1.0]", lambda: tetrahedron(lam=[1.0]), InvalidGraspError, "lam must be"),
    ("center='abc'", lambda: tetrahedron(center="abc"), InvalidGraspError, "center must be"),
    (
        "torsion='abc'",
        lambda: tetrahedron(contact="soft", torsion="abc"),
        InvalidGraspError,
        "torsion must be",
    ),
    ("edges=10**12", lambda: tetrahedron(edges=10**12), InvalidGraspError, "edges must be"),
    ("edges=2**63", lambda: tetrahedron(edges=2**63), InvalidGraspError, "edges must be"),
    ("edges=10**9", lambda: tetrahedron(edges=10**9), InvalidGraspError, "edges must be"),
    ("edges=True", lambda: tetrahedron(edges=True), InvalidGraspError, "edges must be"),
    ("edges=8.5", lambda: tetrahedron(edges=8.5), InvalidGraspError, "edges must be"),
    ("mu=True", lambda: tetrahedron(mu=True), InvalidGraspError, "mu must be"),
    (
        "from_contacts(5)",
        lambda: Grasp.from_contacts(5),  # type: ignore[arg-type]
        InvalidGraspError,
        "contacts must be",
    ),
    (
        "from_contacts([1])",
        lambda: Grasp.from_contacts([1]),  # type: ignore[list-item]
        InvalidGraspError,
        r"contacts\[0\]",
    ),
    ("Contact('abc')", lambda: Contact("abc", (0, 1)), InvalidGraspError, "point must be"),
    ("Contact mu=-1", lambda: Contact((0, 0), (0, 1), mu=-1), InvalidGraspError, "mu must be"),
    (
        "edge_contact('abc')",
        lambda: edge_contact("abc", [1, 0], [0, 1]),
        InvalidGraspError,
        "start must be",
    ),
    (
        "face_contact('abc')",
        lambda: face_contact("abc", [0, 0, 1]),
        InvalidGraspError,
        "vertices must be",
    ),
    (
        "torque_weight(1e-200)",
        lambda: torque_weight(1e-200),
        InvalidGraspError,
        "not representable",
    ),
    (
        "torque_weight(1e200)",
        lambda: torque_weight(1e200),
        InvalidGraspError,
        "not representable",
    ),
    (
        "torque_weight('abc')",
        lambda: torque_weight("abc"),  # type: ignore[arg-type]
        InvalidGraspError,
        "characteristic length must be",
    ),
    (
        "characteristic_length('abc')",
        lambda: characteristic_length("abc"),
        InvalidGraspError,
        "points must be",
    ),
    (
        "characteristic_length at 1e308",
        lambda: characteristic_length([[1e308, 0.0], [0.0, 1.0]], center=[-1e308, 0.0]),
        InvalidGraspError,
        "overflows",
    ),
    (
        "lam='auto' at 1e-160",
        lambda: Grasp(TETRAHEDRON * 1e-160, -TETRAHEDRON, lam="auto"),
        InvalidGraspError,
        "not representable",
    ),
    ("Weighted('abc')", lambda: Weighted("abc"), InvalidGraspError, "limits must be"),
    ("Polyhedral('abc')", lambda: Polyhedral("abc", [1]), InvalidGraspError, "A must be"),
    ("Polyhedral(b='x')", lambda: Polyhedral([[1]], "x"), InvalidGraspError, "b must be"),
    ("as_force_set(5)", lambda: as_force_set(5), InvalidGraspError, "norm=5"),  # type: ignore[arg-type]
    ("wrench_from('abc')", lambda: wrench_from("abc"), InvalidGraspError, "force must be"),
    (
        "wrench_from(lam='x')",
        lambda: wrench_from([1, 0], 0.0, lam="x"),  # type: ignore[arg-type]
        InvalidGraspError,
        "lam must be",
    ),
    (
        "wrench_from(lam=-1)",
        lambda: wrench_from([1, 0], 1.0, lam=-1),
        InvalidGraspError,
        "lam must be",
    ),
    ("force_closure(None)", lambda: force_closure(None), InvalidGraspError, "expected a graspopt"),  # type: ignore[arg-type]
    (
        "resist(None, ...)",
        lambda: resist(None, [0.0] * 6),  # type: ignore[arg-type]
        InvalidGraspError,
        "expected a graspopt",
    ),
    (
        "resist(g, 'abc')",
        lambda: resist(tetrahedron(), "abc"),
        InvalidGraspError,
        "wrench must be",
    ),
    (
        "quality_many(g)",
        lambda: quality_many(tetrahedron()),  # type: ignore[arg-type]
        InvalidGraspError,
        "use quality",
    ),
    (
        "quality_many(ids=5)",
        lambda: quality_many([tetrahedron()], ids=5),  # type: ignore[arg-type]
        InvalidGraspError,
        "ids must be",
    ),
    (
        "replace(colour=1)",
        lambda: tetrahedron().replace(colour=1),
        InvalidGraspError,
        "unknown grasp field",
    ),
    (
        "transformed(2 I)",
        lambda: tetrahedron().transformed(2 * np.eye(3)),
        InvalidGraspError,
        "orthogonal",
    ),
    (
        "from_dict([1])",
        lambda: Grasp.from_dict([1]),  # type: ignore[arg-type]
        InvalidGraspError,
        "mapping",
    ),
]


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [pytest.param(call, error, message, id=name) for name, call, error, message in ISSUE_EXAMPLES],
)
def test_issue_examples_raise_typed_errors_that_name_the_argument(
    call: Any, error: type[GraspOptError], message: str
) -> None:
    start = time.perf_counter()
    with pytest.raises(error, match=message):
        call()
    assert time.perf_counter() - start < BOUNDARY_SECONDS


def test_too_many_generators_are_refused_before_any_array_is_made() -> None:
    n = MAX_GENERATORS // MAX_EDGES + 1
    points = np.tile(TETRAHEDRON, (n // 4 + 1, 1))[:n]
    with pytest.raises(ProblemTooLargeError, match="MAX_GENERATORS"):
        Grasp(points, -points, edges=MAX_EDGES)
    with pytest.raises(ProblemTooLargeError, match="MAX_GENERATORS"):
        Grasp(points, -points, edges=MAX_EDGES // 2 + 1, contact="soft", torsion=0.1)


def test_the_largest_allowed_edges_still_build_a_grasp() -> None:
    g = Grasp(TETRAHEDRON[:2], -TETRAHEDRON[:2], edges=MAX_EDGES)
    assert g.n_generators == MAX_EDGES


def test_an_integral_float_is_a_whole_number_of_edges() -> None:
    assert tetrahedron(edges=8.0).edges == 8
    assert isinstance(tetrahedron(edges=np.int32(6)).edges, int)


def test_resist_scales_a_huge_or_tiny_wrench_instead_of_failing() -> None:
    g = tetrahedron()
    for norm in ("l1", "linf", "l2"):
        base = resist(g, [1.0] * 6, norm)
        for scale in (1e300, 1e-300):
            r = resist(g, [scale] * 6, norm)
            assert r.feasible, (norm, scale)
            assert np.isclose(r.magnitude / scale, base.magnitude, rtol=1e-6), (norm, scale)
            assert np.allclose(r.forces / scale, base.forces, rtol=1e-4, atol=1e-6)


@pytest.mark.filterwarnings("error")  # (the typed error only, no numpy overflow warning)
def test_resist_refuses_forces_that_overflow() -> None:
    with pytest.raises(InvalidGraspError, match="overflow"):
        resist(tetrahedron(mu=1e-3), [1.7e308] * 6, "l1")


def test_the_checks_accept_numpy_scalars_and_refuse_text() -> None:
    assert real_number(np.float32(0.5), "x") == 0.5
    assert real_number(np.array(2.0), "x") == 2.0
    assert whole_number(np.int64(3), "n", minimum=1, maximum=5) == 3
    assert numeric_array(np.array([1, 2], dtype=object), "x").dtype == float
    for bad in ("1.5", b"1", None, True, [1, "a"], [[1, 2], [3]], 1 + 2j, [None], 10**400):
        with pytest.raises(InvalidGraspError):
            numeric_array(bad, "x")


@pytest.mark.parametrize(
    "value",
    [[True, 0, 0], [[1, 0], [False, 1]], [0.5, True], (np.True_, 1), [[np.bool_(False), 2.5]]],
)
def test_a_boolean_inside_a_list_is_not_a_number(value: Any) -> None:
    # (numpy would make it a 1 or a 0: np.asarray([True, 0, 0]) has an integer dtype)
    with pytest.raises(InvalidGraspError, match="must be a number"):
        numeric_array(value, "x")
    with pytest.raises(InvalidGraspError, match="points must be"):
        graspopt.Grasp([value, value], [[1, 0, 0], [-1, 0, 0]])


def test_every_top_level_error_is_a_graspopt_error() -> None:
    for name in graspopt.__all__:
        value = getattr(graspopt, name)
        if isinstance(value, type) and issubclass(value, Exception):
            assert issubclass(value, GraspOptError) or issubclass(value, Warning), name


def _deep(depth: int) -> object:
    value: object = 1.0
    for _ in range(depth):
        value = [value]
    return value


FUZZ_FINDINGS: list[tuple[str, Any, str]] = [
    ("from_contacts(0-d array)", lambda: Grasp.from_contacts(np.array(np.nan)), "contacts must"),
    ("quality_many(0-d array)", lambda: quality_many(np.array(np.nan)), "list of grasps"),
    (
        "tangent_basis(text array)",
        lambda: graspopt.core.tangent_basis(np.zeros((1, 3), dtype="U3")),
        "normals must be",
    ),
    ("contact_wrench_basis(None)", lambda: graspopt.core.contact_wrench_basis(None), "expected a"),
    ("support(g, 'abc')", lambda: graspopt.core.support(tetrahedron(), "abc"), "directions"),
    ("support(g, NaN)", lambda: graspopt.core.support(tetrahedron(), [np.nan] * 6), "finite"),
    (
        "plan(gripper=array)",
        lambda: graspopt.plan(PAIR[0] + [[0.0, 1.0]], np.array([])),
        "gripper=",
    ),
    (
        "TwoJawGripper(10**400)",
        lambda: graspopt.TwoJawGripper(max_opening=10**400),
        "max_opening must be",
    ),
    (
        "ThreeJawGripper(deep)",
        lambda: graspopt.ThreeJawGripper(jaw_directions=_deep(3000)),
        "jaw_directions must be",
    ),
    ("as_force_set(deep)", lambda: as_force_set(_deep(3000)), "norm="),
    ("example(array)", lambda: graspopt.examples.example(np.array([])), "unknown example"),
    ("resist(solver=[])", lambda: resist(tetrahedron(), [0.1] * 6, "l2", []), "a solver is"),
    ("force_closure(solver=[1])", lambda: force_closure(tetrahedron(), [1]), "a solver is"),
    ("read_records(5)", lambda: graspopt.io.read_records(5), "a file path is"),
    ("read_records(NUL)", lambda: graspopt.io.read_records("a\x00.csv"), "not a usable"),
    (
        "grasp_from_record(5)",
        lambda: graspopt.io.grasp_from_record(5),
        "a record is a mapping",
    ),
    (
        "grasp_from_record(normals_point=deep)",
        lambda: graspopt.io.grasp_from_record(
            {**tetrahedron().to_dict(), "normals_point": _deep(3000)}, where=_deep(3000)
        ),
        "normals_point",
    ),
    (
        "torques overflow",
        lambda: Grasp([[1.79e308, 1.79e308]], [[1.0, 0.0]]),
        "torques of this grasp overflow",
    ),
    (
        "torques overflow (mu)",
        lambda: Grasp([[1e300, 0.0]], [[1.0, 0.0]], mu=1e10, lam=0.0),
        "torques of this grasp overflow",
    ),
]


@pytest.mark.parametrize(
    ("call", "message"),
    [pytest.param(call, message, id=name) for name, call, message in FUZZ_FINDINGS],
)
def test_what_the_fuzz_sweep_found_raises_typed_errors(call: Any, message: str) -> None:
    with pytest.raises(GraspOptError, match=message):
        call()


def test_records_that_are_not_json_are_refused(tmp_path: Any) -> None:
    with pytest.raises(InvalidGraspError, match="cannot be written as JSON"):
        graspopt.io.write_records([{"a": object()}], tmp_path / "r.json")
    with pytest.raises(InvalidGraspError, match="list of mappings"):
        graspopt.io.write_records(5, tmp_path / "r.csv")  # type: ignore[arg-type]
    out = graspopt.io.write_records([{"a": np.arange(2)}], tmp_path / "r.csv")
    assert graspopt.io.read_records(out) == [{"a": "[0, 1]"}]


def test_a_csv_without_a_header_is_refused(tmp_path: Any) -> None:
    (tmp_path / "t.csv").write_bytes(b"\n\x01")
    with pytest.raises(InvalidGraspError, match="no header"):
        graspopt.io.read_records(tmp_path / "t.csv")
