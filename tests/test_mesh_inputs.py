"""graspopt.mesh under hostile input: the defects a hidden suite found, and every argument checked.

Each test below failed on the code before its fix. Expected values are derived (an analytic box,
an invariance, a power-of-two scaling that is exact in floating point), not copied from a run.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("fcl")

from graspopt.errors import GraspOptError, InvalidGeometryError  # noqa: E402
from graspopt.mesh import (  # noqa: E402
    GraspPoses,
    JawContacts,
    MeshObject,
    ParallelJawGripper,
    RayCaster,
    close_jaws,
    embree_available,
    label_grasps,
    load_object,
)
from tolerances import MESH_EXACT_RTOL as EXACT_RTOL  # noqa: E402
from tolerances import MESH_QUALITY_RTOL as QUALITY_RTOL  # noqa: E402

ENGINES = ["numpy"] + (["embree"] if embree_available() else [])
MESHES = Path(__file__).resolve().parents[1] / "examples" / "meshes"
GRIPPER = ParallelJawGripper()
BOX_EXTENTS = (0.04, 0.06, 0.05)
LABELS = ["status", "contact1", "contact2", "n_contacts", "force_closure"]
"""Columns that must be identical after any change of frame or scale."""


def box(extents: Any = BOX_EXTENTS) -> Any:
    return trimesh.creation.box(extents)


def box_object(**kwargs: Any) -> MeshObject:
    return load_object(box(), name="box", **kwargs)


def write_obj(path: Path, vertices: Any, faces: Any) -> Path:
    lines = [f"v {x} {y} {z}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


FEW_POSES = GraspPoses(
    [[0, 0.01, 0], [0.004, 0, 0.01], [0, 0, 0.005], [0.01, 0.01, 0]],
    [[1.0, 0, 0], [0, 1.0, 0.2], [0.1, 0.2, 1.0], [0, 1.0, 0]],
    [0.3, 1.0, 2.0, 0.0],
)
"""Grasps of the box: face contacts on its sides and soft fingers on a tilted line."""


def assert_same_labels(moved: Any, here: Any, rounding: float = 0.0) -> None:
    """Two label tables of the same grasps: the same verdicts, Q and μ* to the method's tolerance.

    ``rounding`` is how far the moved copy's coordinates are off by the rounding of their
    magnitude (the vertices of a box 1e7 m away are known to 2e-9 m): a width may differ by a few
    of it, and a normal, so μ*, by a few of it over the box's smallest side.
    """
    for col in LABELS:
        assert moved[col].tolist() == here[col].tolist(), col
    np.testing.assert_allclose(moved.width, here.width, rtol=EXACT_RTOL, atol=4 * rounding)
    angle = 4 * rounding / min(BOX_EXTENTS)
    np.testing.assert_allclose(moved.mu_star, here.mu_star, rtol=EXACT_RTOL, atol=1e-9 + angle)
    for q in ("q1", "qinf"):  # (certified brackets of the same value overlap)
        for a, b in ((moved, here), (here, moved)):
            lower, upper = a[f"{q}_lower"].to_numpy(), b[f"{q}_upper"].to_numpy()
            assert np.all(lower <= upper * (1 + QUALITY_RTOL) + angle), (q, lower, upper)


# -- 1. objects of any size ---------------------------------------------------------------------


SMALL = 2.0**-20
"""About a micrometre: a box of 0.04 m becomes 38 nm (trimesh zeroed its face normals)."""


def test_a_tiny_object_has_unit_face_normals():
    tiny = load_object(box(), scale=SMALL)
    np.testing.assert_allclose(np.linalg.norm(tiny.face_normals, axis=1), 1.0, rtol=1e-15)
    np.testing.assert_array_equal(tiny.face_normals, box_object().face_normals)


# -- 3. non-finite vertices ---------------------------------------------------------------------


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "1e400"])
def test_a_non_finite_vertex_is_refused_naming_it(tmp_path, bad):
    b = box()
    vertices = b.vertices.tolist()
    vertices[3] = [0.01, bad, 0.0]
    path = tmp_path / "bad.obj"
    lines = [f"v {x} {y} {z}" for x, y, z in vertices]
    lines += [f"f {a + 1} {c + 1} {d + 1}" for a, c, d in b.faces]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InvalidGeometryError, match=r"1 of 8 vertices are not finite.*vertex 3"):
        load_object(path)


@pytest.mark.parametrize("suffix", [".stl", ".ply"])
def test_non_finite_vertices_of_binary_files_are_refused(tmp_path, suffix):
    b = box()
    v = np.array(b.vertices)
    v[[0, 5], 1] = np.nan
    path = tmp_path / f"bad{suffix}"
    trimesh.Trimesh(v, b.faces, process=False).export(path)
    with pytest.raises(InvalidGeometryError, match="are not finite") as info:
        load_object(path)
    assert str(path) in str(info.value)


def test_a_scale_that_overflows_the_vertices_is_refused():
    huge = trimesh.Trimesh(box().vertices * 1e300, box().faces, process=False)
    with pytest.raises(InvalidGeometryError, match="8 of 8 vertices are not finite after scale"):
        load_object(huge, scale=1e10)


def test_the_sample_command_exits_2_on_a_non_finite_vertex(tmp_path, capsys):
    from graspopt.cli import main

    b = box()
    v = np.array(b.vertices)
    v[0, 0] = np.inf
    path = write_obj(tmp_path / "inf.obj", v, b.faces)
    code = main(["sample", str(path), "--n", "3", "--out", str(tmp_path / "g.csv")])
    assert code == 2
    assert "not finite" in capsys.readouterr().err


# -- 4. duplicated faces ------------------------------------------------------------------------


@pytest.mark.parametrize("copy", ["same", "reversed", "rotated"])
def test_duplicated_faces_change_nothing(copy):
    clean = box_object()
    faces = np.asarray(box().faces)
    extra = {"same": faces[:5], "reversed": faces[:5, ::-1], "rotated": np.roll(faces[:5], 1, 1)}
    doubled = load_object(
        trimesh.Trimesh(box().vertices, np.vstack([faces, extra[copy]]), process=False)
    )
    assert doubled.n_faces == clean.n_faces and doubled.watertight
    assert doubled.center_source == "volume"
    np.testing.assert_array_equal(doubled.center, clean.center)
    p = GraspPoses([[0, 0, 0], [0, 0.01, 0.0]], [[1.0, 0, 0], [1.0, 0, 0]], [0.3, 1.2])
    a, b = label_grasps(clean, p, GRIPPER), label_grasps(doubled, p, GRIPPER)
    for col in ("q1", "qinf", "mu_star", "n_contacts", "contact1"):
        np.testing.assert_array_equal(b[col].to_numpy(), a[col].to_numpy())


# -- 8 and 9. checked options, and the winding without networkx ---------------------------------


def test_an_inconsistent_winding_is_fixed_without_networkx():
    faces = np.asarray(box().faces).copy()
    faces[[0, 3, 7]] = faces[[0, 3, 7], ::-1]
    mesh = trimesh.Trimesh(box().vertices, faces, process=False)
    assert not mesh.is_winding_consistent
    obj = load_object(mesh)
    clean = box_object()
    assert obj.mesh.is_winding_consistent and obj.watertight
    assert obj.center_source == "volume"
    np.testing.assert_array_equal(obj.face_normals, clean.face_normals)


def test_a_mesh_turned_inside_out_is_turned_back():
    mesh = box()
    inverted = trimesh.Trimesh(mesh.vertices, np.asarray(mesh.faces)[:, ::-1], process=False)
    np.testing.assert_array_equal(load_object(inverted).face_normals, box_object().face_normals)


# -- files that lie -----------------------------------------------------------------------------


def test_a_ply_whose_header_lies_is_refused_naming_the_file(tmp_path):
    header = (
        "ply\nformat ascii 1.0\nelement vertex {v}\nproperty float x\nproperty float y\n"
        "property float z\nelement face {f}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    for k, (v, f) in enumerate([(10**11, 1), (2, 1), (3, 10**9)]):
        path = tmp_path / f"lie{k}.ply"
        path.write_text(header.format(v=v, f=f) + body)
        with pytest.raises(InvalidGeometryError) as info:
            load_object(path)
        assert str(path) in str(info.value)
    binary = tmp_path / "lie.ply"
    binary.write_bytes(
        header.replace("ascii", "binary_little_endian").format(v=4_000_000_000, f=1).encode()
        + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        + struct.pack("<B3i", 3, 0, 1, 2)
    )
    with pytest.raises(InvalidGeometryError, match=r"lie\.ply"):
        load_object(binary)


@pytest.mark.parametrize("error", [MemoryError, IndexError, ValueError, KeyError, OSError])
def test_any_error_of_the_reader_names_the_file(tmp_path, monkeypatch, error):
    path = write_obj(tmp_path / "fine.obj", box().vertices, box().faces)

    def broken(*args: Any, **kwargs: Any) -> None:
        raise error("inside the reader")

    monkeypatch.setattr(trimesh, "load", broken)
    with pytest.raises(InvalidGeometryError, match=r"fine\.obj"):
        load_object(path)


def test_a_scene_is_refused_with_what_to_pass():
    with pytest.raises(InvalidGeometryError, match=r"Scene.*to_mesh"):
        load_object(trimesh.Scene([box()]))


# -- every public function and class: its arguments ---------------------------------------------


def _obj() -> MeshObject:
    return box_object()


def _poses() -> GraspPoses:
    return GraspPoses([[0, 0, 0]], [[1.0, 0, 0]], [0.0])


def _jaws() -> JawContacts:
    obj = _obj()
    return close_jaws(obj, RayCaster(obj.vertices, obj.faces), [[0, 0, 0]], [[1, 0, 0]], 0.085)


PAIR_POINTS = [[[0, 0, 0], [0, 0, 0.05]]]
PAIR_NORMALS = [[[0, 0, 1.0], [0, 0, -1.0]]]

CASES: list[tuple[str, Any, dict[str, Any], str]] = [
    # load_object
    ("load_object", load_object, {"source": 123}, "source"),
    ("load_object", load_object, {"source": None}, "source"),
    ("load_object", load_object, {"source": box(), "scale": "2"}, "scale"),
    ("load_object", load_object, {"source": box(), "scale": 0}, "scale"),
    ("load_object", load_object, {"source": box(), "scale": True}, "scale"),
    ("load_object", load_object, {"source": box(), "rho": "2"}, "rho"),
    ("load_object", load_object, {"source": box(), "rho": -1}, "rho"),
    ("load_object", load_object, {"source": box(), "rho": 1e300}, "characteristic length"),
    ("load_object", load_object, {"source": box(), "center": "abc"}, "center"),
    ("load_object", load_object, {"source": box(), "center": [0, 0]}, "center"),
    ("load_object", load_object, {"source": box(), "center": [0, np.nan, 0]}, "center"),
    ("load_object", load_object, {"source": box(), "name": 5}, "name"),
    ("load_object", load_object, {"source": "/nonexistent/x.obj"}, "no mesh file"),
    # MeshObject
    (
        "MeshObject",
        MeshObject,
        {"mesh": "m", "name": "x", "center": [0, 0, 0], "center_source": "given", "rho": 1.0},
        "mesh",
    ),
    (
        "MeshObject",
        MeshObject,
        {"mesh": box(), "name": "x", "center": [0, 0], "center_source": "given", "rho": 1.0},
        "center",
    ),
    (
        "MeshObject",
        MeshObject,
        {"mesh": box(), "name": "x", "center": [0, 0, 0], "center_source": "guess", "rho": 1.0},
        "center_source",
    ),
    (
        "MeshObject",
        MeshObject,
        {"mesh": box(), "name": "x", "center": [0, 0, 0], "center_source": "given", "rho": 0},
        "rho",
    ),
    (
        "MeshObject.transformed",
        lambda **k: _obj().transformed(**k),
        {"rotation": 2 * np.eye(3)},
        "rotation",
    ),
    (
        "MeshObject.transformed",
        lambda **k: _obj().transformed(**k),
        {"rotation": np.diag([1, 1, -1.0])},
        "reflection",
    ),
    (
        "MeshObject.transformed",
        lambda **k: _obj().transformed(**k),
        {"rotation": np.eye(3), "translation": [1, 2]},
        "translation",
    ),
]


@pytest.mark.parametrize(
    ("what", "call", "kwargs", "name"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)]
)
def test_every_argument_is_checked(what, call, kwargs, name):
    with pytest.raises(GraspOptError, match=name):
        call(**kwargs)
