"""graspopt.mesh under hostile input: the defects a hidden suite found, and every argument checked.

Each test below failed on the code before its fix. Expected values are derived (an analytic box,
an invariance, a power-of-two scaling that is exact in floating point), not copied from a run.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("fcl")

from graspopt import Grasp  # noqa: E402
from graspopt.errors import GraspOptError, InvalidGeometryError, InvalidGraspError  # noqa: E402
from graspopt.mesh import (  # noqa: E402
    CollisionChecker,
    GraspPoses,
    JawContacts,
    MeshGrasp,
    MeshObject,
    ParallelJawGripper,
    PerFinger,
    Perturbation,
    RayCaster,
    antipodal_mu,
    bisection_mu_star,
    bisection_mu_stars,
    close_jaws,
    embree_available,
    grasp_frames,
    label_grasps,
    load_object,
    mesh_grasps,
    poses_frame,
    poses_from_frame,
    robust_quality,
    sample_grasps,
    soft_pair_mu_star,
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


def test_a_tiny_object_samples_and_labels_as_the_metre_one_scaled():
    """A power-of-two scale is exact: the sampler finds the same grasps, scaled, and the labels
    are those of the metre-scale box (Q is scale-free with λ = 1/ρ²)."""
    big, tiny = box_object(), load_object(box(), scale=SMALL)
    found = sample_grasps(big, GRIPPER, 4, seed=2)
    small = sample_grasps(tiny, GRIPPER.scaled(SMALL), 4, seed=2)
    assert len(small.poses) == len(found.poses) == 4
    np.testing.assert_array_equal(small.poses.centers, found.poses.centers * SMALL)
    np.testing.assert_array_equal(small.poses.axes, found.poses.axes)
    here = label_grasps(big, found.poses, GRIPPER)
    there = label_grasps(tiny, small.poses, GRIPPER.scaled(SMALL))
    assert set(here.status) == {"ok"}
    assert_same_labels(there.assign(width=there.width / SMALL), here)


def test_a_scan_a_tenth_of_a_millimetre_across_samples_and_labels_as_the_real_one():
    """The bunny at 2**-13 of its size (19 µm): trimesh zeroed 0.6 % of its normals at 3e-4 and
    the sampler crashed at 1e-4. A power-of-two scale is exact, so the grasps are the same."""
    scale = 2.0**-13
    real, tiny = load_object(MESHES / "bunny.ply"), load_object(MESHES / "bunny.ply", scale=scale)
    np.testing.assert_array_equal(tiny.face_normals, real.face_normals)
    a = sample_grasps(real, GRIPPER, 6, seed=1, caster=RayCaster(real.vertices, real.faces))
    b = sample_grasps(
        tiny, GRIPPER.scaled(scale), 6, seed=1, caster=RayCaster(tiny.vertices, tiny.faces)
    )
    assert len(a.poses) == len(b.poses) == 6
    np.testing.assert_array_equal(b.poses.centers, a.poses.centers * scale)
    here = label_grasps(real, a.poses, GRIPPER)
    there = label_grasps(tiny, b.poses, GRIPPER.scaled(scale))
    assert_same_labels(there.assign(width=there.width / scale), here)


# -- 2. rigid motions ---------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("offset", [1e7, 1e9])
def test_a_far_object_labels_like_the_near_one(engine, offset):
    near = box_object()
    t = np.array([offset, -offset, 0.5 * offset])
    far = near.transformed(np.eye(3), t)
    here = label_grasps(near, FEW_POSES, GRIPPER)
    there = label_grasps(
        far,
        FEW_POSES.transformed(np.eye(3), t),
        GRIPPER,
        caster=RayCaster(far.vertices, far.faces, engine),
    )
    assert set(here.status) == {"ok"} and set(here.contact1) == {"face", "point"}
    assert_same_labels(there, here, rounding=float(np.spacing(np.max(np.abs(far.vertices)))))


@pytest.mark.parametrize("engine", ENGINES)
def test_a_far_object_samples_the_near_grasps(engine):
    near = box_object()
    t = np.array([1e7, 3e6, -2e7])
    far = near.transformed(np.eye(3), t)
    a = sample_grasps(
        near, GRIPPER, 10, seed=5, caster=RayCaster(near.vertices, near.faces, engine)
    )
    b = sample_grasps(far, GRIPPER, 10, seed=5, caster=RayCaster(far.vertices, far.faces, engine))
    assert len(a.poses) == len(b.poses) == 10
    np.testing.assert_allclose(b.poses.centers - t, a.poses.centers, rtol=0, atol=1e-8)
    np.testing.assert_allclose(b.poses.axes, a.poses.axes, rtol=0, atol=1e-9)


def test_a_rotated_far_object_keeps_its_centre_of_mass():
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec([0.4, -0.2, 1.0]).as_matrix()
    t = np.array([2e7, -1e7, 5e6])
    moved = trimesh.creation.box(BOX_EXTENTS)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    moved.apply_transform(T)
    obj = load_object(moved)
    assert obj.center_source == "volume"
    rounding = 4 * float(np.spacing(np.max(np.abs(obj.vertices))))
    np.testing.assert_allclose(obj.center, t, rtol=0, atol=rounding)  # (the box's centre)
    assert obj.rho == pytest.approx(0.5 * np.linalg.norm(BOX_EXTENTS), abs=rounding)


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


@pytest.mark.parametrize("suffix", [".stl", ".ply"])
def test_a_single_precision_file_too_far_from_its_origin_is_refused(tmp_path, suffix):
    # 100 km away, float32 rounds the box's corners to 7.8 mm: the file holds another shape
    far = box()
    far.apply_translation([1e5, 0.0, 0.0])
    path = tmp_path / f"far{suffix}"
    far.export(path)
    with pytest.raises(InvalidGeometryError, match="single-precision") as info:
        load_object(path)
    assert str(path) in str(info.value)
    near = box()
    near.apply_translation([1.0, 0.0, 0.0])  # (spacing 1.2e-7 at 1 m: the shape is kept)
    near.export(path)
    load_object(path)
    write_obj(tmp_path / "far.obj", far.vertices, far.faces)  # (text keeps double precision)
    assert load_object(tmp_path / "far.obj").mesh.is_watertight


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


# -- 5. the ray engines -------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ENGINES)
def test_a_ray_from_the_surface_never_finds_its_own_triangle(engine):
    obj = box_object()
    caster = RayCaster(obj.vertices, obj.faces, engine)
    rng = np.random.default_rng(3)
    face = rng.integers(0, obj.n_faces, 200)
    u, v = rng.random(200) / 2, rng.random(200) / 2
    tri = obj.triangles[face]
    p = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
    inward = -obj.face_normals[face]
    hit, t = caster.first_hits(p, inward, 1.0, exclude=face)
    assert np.all(hit >= 0) and not np.any(hit == face)
    # along an inward face normal of a box the ray leaves through the opposite face
    width = np.abs(inward) @ np.array(BOX_EXTENTS)
    np.testing.assert_allclose(t, width, rtol=EXACT_RTOL)
    np.testing.assert_allclose(obj.face_normals[hit], inward, atol=1e-15)


def test_the_ray_engines_sample_the_same_grasps():
    if len(ENGINES) < 2:
        pytest.skip("embreex is not installed")
    wide = load_object(box([0.2, 0.04, 0.05]), name="wide box")  # wider than the opening along x
    found = [
        sample_grasps(wide, GRIPPER, 20, seed=7, caster=RayCaster(wide.vertices, wide.faces, e))
        for e in ENGINES
    ]
    for r in found:  # (a convex box: the jaws never start inside it)
        assert r.rejects["too_wide"] > 0 and r.rejects["back_face"] == 0
    np.testing.assert_array_equal(found[1].poses.centers, found[0].poses.centers)
    np.testing.assert_array_equal(found[1].poses.angles, found[0].poses.angles)
    assert found[1].rejects == found[0].rejects


# -- 6. gripper dimensions ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "field", ["max_opening", "finger_length", "finger_width", "finger_thickness", "palm_depth"]
)
@pytest.mark.parametrize("value", [1e300, 1e-300, 1e4, math.inf, math.nan, -0.01, 0.0, "abc", True])
def test_gripper_lengths_are_bounded(field, value):
    with pytest.raises(InvalidGraspError, match=field):
        ParallelJawGripper(**{field: value})


@pytest.mark.parametrize("field", ["min_opening", "torsion", "mu"])
@pytest.mark.parametrize("value", [math.inf, math.nan, -1.0, "abc", None, [0.1]])
def test_gripper_friction_and_optional_lengths_are_checked(field, value):
    with pytest.raises(InvalidGraspError, match=field):
        ParallelJawGripper(**{field: value})


def test_the_gripper_range_admits_a_micro_gripper_and_refuses_its_scaling_past_it():
    assert ParallelJawGripper().scaled(1e-6).finger_thickness == pytest.approx(1e-8)
    with pytest.raises(InvalidGraspError, match="LENGTH_RANGE"):
        ParallelJawGripper().scaled(1e-9)
    with pytest.raises(InvalidGraspError, match="factor"):
        ParallelJawGripper().scaled(float("nan"))


# -- 7. axes of any magnitude -------------------------------------------------------------------


@pytest.mark.parametrize("size", [1e200, 1e-200, 1e308, 5e-324])
def test_axes_of_any_magnitude_normalise(size):
    axis = np.array([[size, size, 0.0]])
    poses = GraspPoses([[0, 0, 0]], axis, [0.0])
    np.testing.assert_allclose(poses.axes, [[math.sqrt(0.5), math.sqrt(0.5), 0.0]], rtol=1e-15)
    frames = grasp_frames(axis, [0.4])
    np.testing.assert_allclose(frames[0].T @ frames[0], np.eye(3), atol=1e-15)


# -- 8 and 9. checked options, and the winding without networkx ---------------------------------


def test_label_options_are_checked_before_any_work(monkeypatch):
    import graspopt.mesh._labels as labels

    def fail(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("work started before the arguments were checked")

    monkeypatch.setattr(labels, "close_jaws", fail)
    obj, p = box_object(), GraspPoses([[0, 0, 0]], [[1.0, 0, 0]], [0.0])
    for kwargs, name in [
        ({"tol": "x"}, "tol"),
        ({"tol": 0.5}, "tol"),
        ({"mu": -1}, "mu"),
        ({"cone": "round"}, "cone"),
        ({"edges": 2}, "edges"),
        ({"faces": "yes"}, "faces"),
        ({"solver": "nonexistent"}, "nonexistent"),
        ({"processes": 0}, "processes"),
        ({"max_iterations": 5}, "max_iterations"),
        ({"caster": RayCaster(box([1, 1, 1]).vertices, box([1, 1, 1]).faces)}, "another mesh"),
    ]:
        with pytest.raises(GraspOptError, match=name):
            label_grasps(obj, p, GRIPPER, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"norm": "l7"}, "norm"),
        ({"norm": None}, "norm"),
        ({"quantile": 1.5}, "quantile"),
        ({"quantile": math.nan}, "quantile"),
        ({"seed": -1}, "seed"),
        ({"perturbation": "dexnet"}, "perturbation"),
        ({"mu": -0.5}, "mu"),
    ],
)
def test_robust_options_are_checked(kwargs, name):
    obj, p = box_object(), GraspPoses([[0, 0, 0]], [[1.0, 0, 0]], [0.0])
    with pytest.raises(InvalidGraspError, match=name):
        robust_quality(obj, p, GRIPPER, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"gripper_translation": -0.1}, "gripper_translation"),
        ({"object_rotation": math.inf}, "object_rotation"),
        ({"friction": "x"}, "friction"),
        ({"samples": 0}, "samples"),
        ({"samples": 2.5}, "samples"),
    ],
)
def test_perturbations_are_checked(kwargs, name):
    with pytest.raises(InvalidGraspError, match=name):
        Perturbation(**kwargs)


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
    # GraspPoses
    (
        "GraspPoses",
        GraspPoses,
        {"centers": [0, 0, 0, 1], "axes": [1, 0, 0], "angles": 0},
        "centers",
    ),
    ("GraspPoses", GraspPoses, {"centers": [0, 0, 0], "axes": [0, 0, 0], "angles": 0}, "axes"),
    ("GraspPoses", GraspPoses, {"centers": [0, 0, 0], "axes": "x", "angles": 0}, "axes"),
    (
        "GraspPoses",
        GraspPoses,
        {"centers": [0, 0, 0], "axes": [1, 0, 0], "angles": [0, 1]},
        "angles",
    ),
    (
        "GraspPoses",
        GraspPoses,
        {"centers": [[0, 0, 0]] * 2, "axes": [1, 0, 0], "angles": 0},
        "one row per grasp",
    ),
    (
        "GraspPoses",
        GraspPoses,
        {"centers": [0, 0, np.inf], "axes": [1, 0, 0], "angles": 0},
        "centers",
    ),
    ("GraspPoses.take", lambda **k: _poses().take(**k), {"index": 5}, "index"),
    ("GraspPoses.take", lambda **k: _poses().take(**k), {"index": "a"}, "index"),
    (
        "GraspPoses.transformed",
        lambda **k: _poses().transformed(**k),
        {"rotation": np.diag([2, 1, 1.0])},
        "rotation",
    ),
    (
        "GraspPoses.transformed",
        lambda **k: _poses().transformed(**k),
        {"rotation": -np.eye(3)},
        "reflection",
    ),
    ("grasp_frames", grasp_frames, {"axes": [[1, 0, 0]], "angles": [np.nan]}, "angles"),
    ("grasp_frames", grasp_frames, {"axes": [[np.nan, 0, 0]], "angles": [0]}, "axes"),
    # RayCaster
    (
        "RayCaster",
        RayCaster,
        {"vertices": box().vertices, "faces": box().faces, "engine": "gpu"},
        "engine",
    ),
    (
        "RayCaster",
        RayCaster,
        {"vertices": [[0, 0, np.nan]] * 3, "faces": [[0, 1, 2]]},
        "not finite",
    ),
    ("RayCaster", RayCaster, {"vertices": box().vertices, "faces": [[0, 1, 99]]}, "do not exist"),
    ("RayCaster", RayCaster, {"vertices": box().vertices, "faces": [[0.5, 1, 2]]}, "integers"),
    (
        "RayCaster.first_hits",
        lambda **k: RayCaster(box().vertices, box().faces).first_hits(**k),
        {"origins": [[0, 0, 0]], "directions": [[0, 0, 0]], "max_distance": 1.0},
        "directions",
    ),
    (
        "RayCaster.first_hits",
        lambda **k: RayCaster(box().vertices, box().faces).first_hits(**k),
        {"origins": [[0, 0, 0]], "directions": [[1, 0, 0]], "max_distance": -1.0},
        "max_distance",
    ),
    (
        "RayCaster.first_hits",
        lambda **k: RayCaster(box().vertices, box().faces).first_hits(**k),
        {"origins": [[0, 0, 0]], "directions": [[1, 0, 0]], "max_distance": 1.0, "exclude": [99]},
        "exclude",
    ),
    # CollisionChecker
    (
        "CollisionChecker",
        CollisionChecker,
        {"vertices": box().vertices, "faces": box().faces, "gripper": "default"},
        "gripper",
    ),
    (
        "CollisionChecker.in_collision",
        lambda **k: CollisionChecker(box().vertices, box().faces, GRIPPER).in_collision(**k),
        {"centers": [[0, 0, 0]], "frames": [2 * np.eye(3)]},
        "frames",
    ),
    # close_jaws
    (
        "close_jaws",
        close_jaws,
        {
            "obj": "box",
            "caster": None,
            "centers": [[0, 0, 0]],
            "axes": [[1, 0, 0]],
            "max_opening": 0.085,
        },
        "obj",
    ),
    (
        "close_jaws",
        lambda **k: close_jaws(_obj(), RayCaster(_obj().vertices, _obj().faces), **k),
        {"centers": [[0, 0, 0]], "axes": [[1, 0, 0]], "max_opening": -1},
        "max_opening",
    ),
    (
        "close_jaws",
        lambda **k: close_jaws(_obj(), RayCaster(_obj().vertices, _obj().faces), **k),
        {"centers": [[0, 0, 0]], "axes": [[1, 0, 0]], "max_opening": 0.05, "min_opening": 0.06},
        "min_opening",
    ),
    (
        "close_jaws",
        lambda **k: close_jaws(_obj(), RayCaster(_obj().vertices, _obj().faces), **k),
        {"centers": [[0, 0, 0]], "axes": [[1, 0, 0], [0, 1, 0]], "max_opening": 0.085},
        "axes",
    ),
    # JawContacts
    (
        "JawContacts",
        JawContacts,
        {
            "points": np.zeros((1, 2, 3)),
            "normals": np.zeros((1, 2, 3)),
            "faces": np.zeros((1, 2)),
            "width": np.zeros(2),
            "reason": np.array(["ok"]),
        },
        "width",
    ),
    # mesh_grasps
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), _jaws(), **k),
        {"frames": _poses().frames(), "gripper": GRIPPER, "mu": [0.5, 0.5]},
        "mu",
    ),
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), _jaws(), **k),
        {"frames": _poses().frames(), "gripper": GRIPPER, "mu": np.nan},
        "mu",
    ),
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), _jaws(), **k),
        {"frames": np.zeros((1, 3, 3)), "gripper": GRIPPER},
        "frames",
    ),
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), _jaws(), **k),
        {"frames": _poses().frames(), "gripper": GRIPPER, "cone": "round"},
        "cone",
    ),
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), _jaws(), **k),
        {"frames": _poses().frames(), "gripper": GRIPPER, "edges": 1.5},
        "edges",
    ),
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), _jaws(), **k),
        {"frames": _poses().frames(), "gripper": GRIPPER, "faces": 1},
        "faces",
    ),
    (
        "mesh_grasps",
        lambda **k: mesh_grasps(_obj(), **k),
        {"jaws": "jaws", "frames": _poses().frames(), "gripper": GRIPPER},
        "jaws",
    ),
    # PerFinger, MeshGrasp
    ("PerFinger", PerFinger, {"fingers": "01"}, "fingers"),
    ("PerFinger", PerFinger, {"fingers": (0, -1)}, "fingers"),
    (
        "MeshGrasp",
        MeshGrasp,
        {"grasp": "g", "kinds": ("point", "point"), "fingers": (0, 1)},
        "grasp",
    ),
    (
        "MeshGrasp",
        MeshGrasp,
        {
            "grasp": Grasp([[0, 0, 0], [0, 0, 1]], [[0, 0, 1], [0, 0, -1]]),
            "kinds": ("point", "edge"),
            "fingers": (0, 1),
        },
        "kinds",
    ),
    (
        "MeshGrasp",
        MeshGrasp,
        {
            "grasp": Grasp([[0, 0, 0], [0, 0, 1]], [[0, 0, 1], [0, 0, -1]]),
            "kinds": ("point", "point"),
            "fingers": (0, 1, 1),
        },
        "fingers",
    ),
    # μ*
    (
        "soft_pair_mu_star",
        soft_pair_mu_star,
        {"points": [[0, 0, 0]], "normals": PAIR_NORMALS, "torsion": [[0, 0]]},
        "points",
    ),
    (
        "soft_pair_mu_star",
        soft_pair_mu_star,
        {"points": PAIR_POINTS, "normals": [[[0, 0, 0], [0, 0, -1]]], "torsion": [[0, 0]]},
        "normals",
    ),
    (
        "soft_pair_mu_star",
        soft_pair_mu_star,
        {"points": PAIR_POINTS, "normals": PAIR_NORMALS, "torsion": [[-1, 0]]},
        "torsion",
    ),
    (
        "soft_pair_mu_star",
        soft_pair_mu_star,
        {"points": PAIR_POINTS, "normals": PAIR_NORMALS, "torsion": [0, 0]},
        "torsion",
    ),
    (
        "antipodal_mu",
        antipodal_mu,
        {"points": [[[-1e308, 0, 0], [1e308, 0, 0]]], "normals": PAIR_NORMALS},
        "distance",
    ),
    ("antipodal_mu", antipodal_mu, {"points": "p", "normals": PAIR_NORMALS}, "points"),
    ("bisection_mu_star", bisection_mu_star, {"grasp": "g"}, "grasp"),
    (
        "bisection_mu_star",
        lambda **k: bisection_mu_star(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]]), **k),
        {"rtol": 0.0},
        "rtol",
    ),
    (
        "bisection_mu_star",
        lambda **k: bisection_mu_star(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]]), **k),
        {"rtol": 1e-300},
        "rtol",
    ),
    (
        "bisection_mu_stars",
        bisection_mu_stars,
        {"grasps": Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]])},
        "grasps",
    ),
    ("bisection_mu_stars", bisection_mu_stars, {"grasps": [1, 2]}, "grasps"),
    # tables of poses
    ("poses_frame", poses_frame, {"poses": [[0, 0, 0]]}, "poses"),
    ("poses_from_frame", poses_from_frame, {"table": {"cx": [0]}}, "table"),
    (
        "poses_from_frame",
        lambda **k: poses_from_frame(poses_frame(_poses()).assign(**k)),
        {"cx": ["a"]},
        "numbers",
    ),
    (
        "poses_from_frame",
        lambda **k: poses_from_frame(poses_frame(_poses()).assign(**k)),
        {"ax": [True]},
        "booleans",
    ),
    # sampling
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, **k), {"n": -5}, "n"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, **k), {"n": 2.5}, "n"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, **k), {"n": True}, "n"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, **k), {"n": math.nan}, "n"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k), {"mu": -1}, "mu"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k), {"mu": math.nan}, "mu"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k), {"mu": math.inf}, "mu"),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"flush_fraction": 1.5},
        "flush_fraction",
    ),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"flush_fraction": -0.1},
        "flush_fraction",
    ),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"min_distance": -1},
        "min_distance",
    ),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k), {"seed": -1}, "seed"),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k), {"seed": "s"}, "seed"),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"approach_angles": 0},
        "approach_angles",
    ),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"max_rounds": 0},
        "max_rounds",
    ),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k), {"batch": 0}, "batch"),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"caster": "numpy"},
        "caster",
    ),
    (
        "sample_grasps",
        lambda **k: sample_grasps(_obj(), GRIPPER, 5, **k),
        {"checker": CollisionChecker(box().vertices, box().faces, GRIPPER.scaled(0.5))},
        "another gripper",
    ),
    ("sample_grasps", lambda **k: sample_grasps(_obj(), **k), {"gripper": None, "n": 5}, "gripper"),
]


@pytest.mark.parametrize(
    ("what", "call", "kwargs", "name"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)]
)
def test_every_argument_is_checked(what, call, kwargs, name):
    with pytest.raises(GraspOptError, match=name):
        call(**kwargs)
