"""Fuzz properties of graspopt.mesh: invariances of the labels, table round trips, hostile input.

* A rigid motion of the object with its grasps changes no verdict and no μ*, and Q only by the
  method's tolerance. So does a uniform scaling of the object and the gripper together: the mesh
  labels use the scale-free torque weight :math:`\\lambda = 1/\\rho^2` (docs/guide/concepts.md,
  "Units and the torque weight": a grasp scaled by s with λ/s² has the same wrenches and the same
  Q), so Q1 and Q∞ are invariant, and μ* is a ratio of forces, invariant too.
* A label table written and read back (Parquet, CSV) relabels to the same numbers, bit for bit.
* Every public function and class of ``graspopt.mesh`` given a hostile value for any argument
  returns or raises a :class:`graspopt.GraspOptError`, nothing else.

Each example builds a box or a coarse sphere and samples two or three grasps, so that ``make
test`` runs a few of each in seconds and ``make fuzz`` many (the profile's examples, a fifth of
them for the properties that label twice).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("fcl")

import graspopt  # noqa: E402
from graspopt import Grasp  # noqa: E402
from graspopt.mesh import (  # noqa: E402
    CollisionChecker,
    FingertipAscent,
    GraspPoses,
    JawAscent,
    JawContacts,
    JawDerivatives,
    MeshGrasp,
    MeshObject,
    ParallelJawGripper,
    PerFinger,
    Perturbation,
    RayCaster,
    SampleResult,
    acronym_poses,
    acronym_transforms,
    antipodal_mu,
    ascend_fingertips,
    ascend_jaws,
    bisection_mu_star,
    bisection_mu_stars,
    close_jaws,
    dexnet_configurations,
    dexnet_poses,
    grasp_frames,
    graspnet_array,
    graspnet_poses,
    gripper_preset,
    isaac_frames,
    isaac_poses,
    jaw_derivatives,
    label_grasps,
    load_object,
    mesh_grasps,
    poses_frame,
    poses_from_frame,
    poses_from_frames,
    read_dataset_poses,
    read_table,
    robust_quality,
    sample_grasps,
    signed_distance_grid,
    soft_pair_mu_star,
    top_jaw_seeds,
    write_table,
)
from hostile import hostile_values  # noqa: E402
from test_fuzz_inputs import (  # noqa: E402
    FIXED_HOSTILE_VALUES,
    SCRATCH,
    in_scratch_folder,
    returns_or_raises_a_graspopt_error,
)
from tolerances import MESH_EXACT_RTOL  # noqa: E402

pytestmark = pytest.mark.fuzz

LABELLING = settings(
    max_examples=max(5, settings.default.max_examples // 5),
    suppress_health_check=[HealthCheck.data_too_large, HealthCheck.too_slow],
)
"""A fifth of the profile's examples, for the properties that sample and label twice."""

VERDICTS = ["status", "contact1", "contact2", "n_contacts", "force_closure"]


@st.composite
def shapes(draw: st.DrawFn) -> Any:
    """A small closed mesh a parallel jaw of 85 mm can hold: a box or a coarse sphere (metres)."""
    if draw(st.booleans()):
        extents = draw(hnp.arrays(float, 3, elements=st.floats(0.01, 0.07)))
        return trimesh.creation.box(extents)
    return trimesh.creation.icosphere(subdivisions=1, radius=draw(st.floats(0.01, 0.035)))


rotations = hnp.arrays(float, 3, elements=st.floats(-math.pi, math.pi)).map(
    lambda v: Rotation.from_rotvec(v).as_matrix()
)
offsets = st.sampled_from([0.0, 1.0, 1e3, 1e6, 1e8])
scales = st.sampled_from([2.0**-20, 1e-4, 0.37, 1.0, 6.0, 2.0**8])


def sampled(obj: MeshObject, gripper: ParallelJawGripper, seed: int, n: int = 3) -> GraspPoses:
    found = sample_grasps(obj, gripper, n, seed=seed, approach_angles=2, max_rounds=4)
    assume(len(found.poses) > 0)
    return found.poses


def assert_same_labels(moved: Any, here: Any, rounding: float) -> None:
    """Verdicts equal; μ* and widths to the rounding of the moved coordinates; Q brackets overlap.

    The moved vertices are known to ``rounding`` (a few ulps of their magnitude), which moves a
    contact by as much and a normal by ``rounding / size``. Q is certified to a bracket (the
    labels widen it tenfold for a grasp that reaches the iteration cap): the brackets of the same
    value must overlap.
    """
    for col in VERDICTS:
        assert moved[col].tolist() == here[col].tolist(), col
    size = float(np.nanmin(here.width)) if np.isfinite(here.width).any() else 1.0
    slack = 64 * rounding / size
    np.testing.assert_allclose(moved.width, here.width, rtol=MESH_EXACT_RTOL, atol=8 * rounding)
    np.testing.assert_allclose(moved.mu_star, here.mu_star, rtol=1e-6, atol=1e-9 + slack)
    for q in ("q1", "qinf"):
        ok = np.isfinite(here[q].to_numpy())
        assert np.array_equal(ok, np.isfinite(moved[q].to_numpy())), q
        for a, b in ((moved, here), (here, moved)):
            lower, upper = a[f"{q}_lower"].to_numpy()[ok], b[f"{q}_upper"].to_numpy()[ok]
            assert np.all(lower <= upper * (1 + 1e-9) + slack), (q, lower, upper)


@LABELLING
@given(
    shape=shapes(),
    motion=st.one_of(
        st.tuples(rotations, st.sampled_from([0.0, 0.01, 1.0])),
        st.tuples(st.just(np.eye(3)), st.sampled_from([1e3, 1e6, 1e8])),
    ),
    seed=st.integers(0, 2**16),
)
def test_a_rigid_motion_changes_no_label(shape: Any, motion: Any, seed: int):
    """Rotations come with small translations, far translations without a rotation: rotated far
    away, a box's opposite faces are tilted by the rounding of its vertices (1e-8 rad at 1e6 m),
    where the closed form of two soft fingers' μ* is unstable (``soft_pair_mu_star`` gave inf for
    0.46; reported, its owner rewrites it)."""
    rotation, offset = motion
    gripper = ParallelJawGripper()
    obj = load_object(shape)
    poses = sampled(obj, gripper, seed)
    t = offset * np.array([1.0, -0.6, 0.3])
    moved = obj.transformed(rotation, t)
    here = label_grasps(obj, poses, gripper)
    there = label_grasps(moved, poses.transformed(rotation, t), gripper)
    rounding = float(np.spacing(np.max(np.abs(moved.vertices))))
    assert_same_labels(there, here, rounding)


@LABELLING
@given(shape=shapes(), scale=scales, seed=st.integers(0, 2**16))
def test_a_uniform_scaling_changes_no_label(shape: Any, scale: float, seed: int):
    gripper = ParallelJawGripper()
    obj = load_object(shape)
    small = load_object(shape, scale=scale)
    assert small.lam * scale**2 == pytest.approx(obj.lam, rel=1e-12)  # (λ = 1/ρ², scale-free)
    poses = sampled(obj, gripper, seed)
    here = label_grasps(obj, poses, gripper)
    there = label_grasps(
        small, GraspPoses(poses.centers * scale, poses.axes, poses.angles), gripper.scaled(scale)
    )
    assert_same_labels(there.assign(width=there.width / scale), here, rounding=0.0)


@LABELLING
@given(shape=shapes(), seed=st.integers(0, 2**16), suffix=st.sampled_from([".parquet", ".csv"]))
def test_a_table_read_back_relabels_to_the_same_numbers(shape: Any, seed: int, suffix: str):
    gripper = ParallelJawGripper(torsion=0.003)
    obj = load_object(shape)
    table = label_grasps(obj, sampled(obj, gripper, seed, n=2), gripper)
    with in_scratch_folder() as folder:
        write_table(table, folder / f"labels{suffix}", gripper=gripper)
        back, info = read_table(folder / f"labels{suffix}")
    again = label_grasps(obj, poses_from_frame(back), info["gripper"] or gripper)
    for col in ("width", "q1", "qinf", "q1_lower", "q1_upper", "mu_star", "force_closure"):
        np.testing.assert_array_equal(again[col].to_numpy(), table[col].to_numpy(), err_msg=col)


# -- hostile arguments --------------------------------------------------------------------------

BOX = trimesh.creation.box([0.04, 0.06, 0.05])
OBJ = load_object(BOX, name="box")
GRIPPER = ParallelJawGripper()
CASTER = RayCaster(OBJ.vertices, OBJ.faces, "numpy")
POSES = GraspPoses([[0.0, 0.004, 0.0]], [[1.0, 0.3, 0.1]], [0.2])
JAWS = close_jaws(OBJ, CASTER, POSES.centers, POSES.axes, 0.085)
PLANAR = Grasp([[1, 0], [-1, 0]], [[-0.8, 0.6], [1, 0]])
SOFT_PAIR = Grasp(
    [[0, 0, 0], [0, 0, 0.05]], [[0, 0, 1.0], [0, 0, -1.0]], contact="soft", torsion=0.01, lam="auto"
)
DERIVATIVES = jaw_derivatives(OBJ, JAWS, POSES.centers, POSES.axes)
PAIR_POINTS = np.array([[[0, 0, 0], [0, 0, 0.05]]])
PAIR_NORMALS = np.array([[[0.1, 0, 1.0], [0, 0.1, -1.0]]])

ENTRY_POINTS: dict[str, tuple[Any, dict[str, Any]]] = {
    "load_object": (
        load_object,
        {"source": BOX, "scale": 1.0, "center": None, "rho": None, "name": "box"},
    ),
    "MeshObject": (
        MeshObject,
        {
            "mesh": BOX,
            "name": "box",
            "center": [0.0, 0.0, 0.0],
            "center_source": "given",
            "rho": 0.05,
            "scale": 1.0,
            "source": None,
        },
    ),
    "MeshObject.transformed": (OBJ.transformed, {"rotation": np.eye(3), "translation": [1, 2, 3]}),
    "ParallelJawGripper": (
        ParallelJawGripper,
        {
            "max_opening": 0.085,
            "min_opening": 0.0,
            "finger_length": 0.04,
            "finger_width": 0.02,
            "finger_thickness": 0.01,
            "palm_depth": 0.03,
            "mu": 0.5,
            "torsion": 0.002,
        },
    ),
    "ParallelJawGripper.scaled": (GRIPPER.scaled, {"factor": 0.5}),
    "ParallelJawGripper.boxes": (GRIPPER.boxes, {"opening": 0.05}),
    "ParallelJawGripper.mesh": (GRIPPER.mesh, {"opening": 0.05}),
    "GraspPoses": (GraspPoses, {"centers": [[0, 0, 0]], "axes": [[1, 0, 0]], "angles": [0.0]}),
    "GraspPoses.take": (POSES.take, {"index": [0]}),
    "GraspPoses.transformed": (POSES.transformed, {"rotation": np.eye(3), "translation": None}),
    "grasp_frames": (grasp_frames, {"axes": [[0, 1, 0]], "angles": [0.3]}),
    "RayCaster": (RayCaster, {"vertices": OBJ.vertices, "faces": OBJ.faces, "engine": "numpy"}),
    "RayCaster.first_hits": (
        CASTER.first_hits,
        {
            "origins": [[-0.1, 0.0, 0.0]],
            "directions": [[1.0, 0.0, 0.0]],
            "max_distance": 0.2,
            "exclude": None,
            "relative_to": None,
        },
    ),
    "CollisionChecker": (
        CollisionChecker,
        {"vertices": OBJ.vertices, "faces": OBJ.faces, "gripper": GRIPPER},
    ),
    "CollisionChecker.in_collision": (
        CollisionChecker(OBJ.vertices, OBJ.faces, GRIPPER).in_collision,
        {"centers": POSES.centers, "frames": POSES.frames(), "relative_to": None},
    ),
    "close_jaws": (
        close_jaws,
        {
            "obj": OBJ,
            "caster": CASTER,
            "centers": POSES.centers,
            "axes": POSES.axes,
            "max_opening": 0.085,
            "min_opening": 0.0,
        },
    ),
    "JawContacts": (
        JawContacts,
        {
            "points": JAWS.points,
            "normals": JAWS.normals,
            "faces": JAWS.faces,
            "width": JAWS.width,
            "reason": JAWS.reason,
            "offsets": None,
        },
    ),
    "mesh_grasps": (
        mesh_grasps,
        {
            "obj": OBJ,
            "jaws": JAWS,
            "frames": POSES.frames(),
            "gripper": GRIPPER,
            "mu": 0.5,
            "cone": "exact",
            "edges": 8,
            "faces": True,
        },
    ),
    "PerFinger": (PerFinger, {"fingers": (0, 0, 1)}),
    "MeshGrasp": (MeshGrasp, {"grasp": SOFT_PAIR, "kinds": ("point", "point"), "fingers": (0, 1)}),
    "soft_pair_mu_star": (
        soft_pair_mu_star,
        {"points": PAIR_POINTS, "normals": PAIR_NORMALS, "torsion": [[0.01, 0.01]]},
    ),
    "antipodal_mu": (antipodal_mu, {"points": PAIR_POINTS, "normals": PAIR_NORMALS}),
    "bisection_mu_star": (bisection_mu_star, {"grasp": PLANAR, "rtol": 1e-6}),
    "bisection_mu_stars": (bisection_mu_stars, {"grasps": [PLANAR], "rtol": 1e-6}),
    "poses_frame": (poses_frame, {"poses": POSES}),
    "poses_from_frame": (poses_from_frame, {"table": poses_frame(POSES)}),
    "sample_grasps": (
        sample_grasps,
        {
            "obj": OBJ,
            "gripper": GRIPPER,
            "n": 2,
            "seed": 0,
            "mu": 0.5,
            "approach_angles": 2,
            "flush_fraction": 0.2,
            "min_distance": 0.004,
            "max_rounds": 2,
            "batch": 32,
            "caster": CASTER,
            "checker": None,
        },
    ),
    "label_grasps": (
        label_grasps,
        {
            "obj": OBJ,
            "poses": POSES,
            "gripper": GRIPPER,
            "mu": 0.5,
            "cone": "exact",
            "edges": 8,
            "faces": True,
            "tol": 1e-6,
            "caster": CASTER,
        },
    ),
    "SampleResult": (
        SampleResult,
        {"poses": POSES, "width": np.zeros(1), "rejects": None, "candidates": 1, "seconds": 0.0},
    ),
    "Perturbation": (
        Perturbation,
        {
            "gripper_translation": 0.005,
            "gripper_rotation": 0.001,
            "object_translation": 0.01,
            "object_rotation": 0.01,
            "friction": 0.1,
            "samples": 2,
        },
    ),
    "robust_quality": (
        robust_quality,
        {
            "obj": OBJ,
            "poses": POSES,
            "gripper": GRIPPER,
            "perturbation": Perturbation(samples=2),
            "norm": "l1",
            "quantile": 0.1,
            "seed": 0,
            "mu": 0.5,
            "cone": "exact",
            "edges": 8,
            "tol": 1e-6,
            "caster": CASTER,
        },
    ),
    "jaw_derivatives": (
        jaw_derivatives,
        {"obj": OBJ, "jaws": JAWS, "centers": POSES.centers, "axes": POSES.axes, "smooth": False},
    ),
    "JawDerivatives": (
        JawDerivatives,
        {
            "points_center": DERIVATIVES.points_center,
            "points_axis": DERIVATIVES.points_axis,
            "points_angle": DERIVATIVES.points_angle,
            "normals_center": DERIVATIVES.normals_center,
            "normals_axis": DERIVATIVES.normals_axis,
            "edge_margin": DERIVATIVES.edge_margin,
            "one_sided": DERIVATIVES.one_sided,
        },
    ),
    "JawDerivatives.pose_gradient": (
        DERIVATIVES.pose_gradient,
        {"d_points": np.zeros((1, 2, 3)), "d_normals": np.zeros((1, 2, 3))},
    ),
    "ascend_jaws": (
        ascend_jaws,
        {
            "obj": OBJ,
            "gripper": GRIPPER,
            "seeds": POSES,
            "norm": "l1",
            "rounds": 1,
            "mu": 0.5,
            "edges": 4,
            "caster": CASTER,
            "checker": None,
            "progress": False,
        },
    ),
    "ascend_fingertips": (
        ascend_fingertips,
        {
            "obj": OBJ,
            "fingers": 3,
            "count": 1,
            "seed": 0,
            "norm": "l1",
            "contact": "soft",
            "mu": 0.5,
            "torsion": 0.001,
            "edges": 4,
            "rounds": 1,
            "pool": 2,
            "objective": "quality",
            "progress": False,
        },
    ),
    "FingertipAscent": (
        FingertipAscent,
        {
            "faces": np.zeros((1, 2), dtype=np.int64),
            "barycentric": np.full((1, 2, 3), 1 / 3),
            "points": np.zeros((1, 2, 3)),
            "normals": np.zeros((1, 2, 3)),
            "grasps": [SOFT_PAIR],
            "quality": graspopt.quality_many([SOFT_PAIR]),
            "seed_quality": graspopt.quality_many([SOFT_PAIR]),
            "steps": np.zeros(1, dtype=np.int64),
            "objective": "quality",
            "iterations": 0,
            "seconds": 0.0,
        },
    ),
    "top_jaw_seeds": (
        top_jaw_seeds,
        {
            "obj": OBJ,
            "gripper": GRIPPER,
            "count": 1,
            "pool": 2,
            "seed": 0,
            "norm": "l1",
            "mu": 0.5,
            "edges": 4,
            "caster": CASTER,
        },
    ),
    "JawAscent": (
        JawAscent,
        {
            "poses": POSES,
            "quality": graspopt.quality_many([SOFT_PAIR]),
            "seed_quality": graspopt.quality_many([SOFT_PAIR]),
            "steps": np.zeros(1, dtype=np.int64),
            "iterations": 0,
            "seconds": 0.0,
        },
    ),
}
"""Each public function and class of graspopt.mesh with valid, quick arguments. The datasets'
functions (``label_objects``, ``run_job``, ``LabelJob``, ``read_table``, ``write_table``) are
the io engineer's, with their own sweep; the labels' scale-out options (``processes``,
``client``) start pools or connect to clusters and are checked in ``test_mesh_inputs.py``."""

DATASET_FILE = Path(tempfile.mkdtemp()) / "grasps.npy"
np.save(DATASET_FILE, graspnet_array(POSES, 0.05, 0.02))
TRANSFORMS = acronym_transforms(POSES)
ENTRY_POINTS.update(
    {
        "signed_distance_grid": (
            signed_distance_grid,
            {"obj": OBJ, "dims": 8, "padding": 1, "band": 2, "caster": CASTER},
        ),
        "gripper_preset": (gripper_preset, {"name": "graspnet"}),
        "poses_from_frames": (
            poses_from_frames,
            {"centers": [[0, 0, 0]], "approach": [[0, 0, 1]], "axes": [[1, 0, 0]]},
        ),
        "graspnet_poses": (graspnet_poses, {"array": graspnet_array(POSES, 0.05, 0.02)}),
        "graspnet_array": (
            graspnet_array,
            {
                "poses": POSES,
                "widths": 0.05,
                "depths": 0.02,
                "heights": 0.02,
                "scores": 0.0,
                "object_ids": 0,
            },
        ),
        "acronym_poses": (acronym_poses, {"transforms": TRANSFORMS, "tcp_depth": 0.1034}),
        "acronym_transforms": (acronym_transforms, {"poses": POSES, "tcp_depth": 0.1034}),
        "dexnet_poses": (dexnet_poses, {"configurations": dexnet_configurations(POSES, 0.05)}),
        "dexnet_configurations": (
            dexnet_configurations,
            {"poses": POSES, "widths": 0.05, "jaw_width": 0.0, "min_width": 0.0},
        ),
        "isaac_poses": (
            isaac_poses,
            {
                "positions": isaac_frames(POSES)[0],
                "quaternions": isaac_frames(POSES)[1],
                "tcp_depth": 0.1034,
            },
        ),
        "isaac_frames": (isaac_frames, {"poses": POSES, "tcp_depth": 0.1034}),
        "read_dataset_poses": (read_dataset_poses, {"fmt": "graspnet", "path": DATASET_FILE}),
    }
)


ARGUMENTS = [(name, key) for name, (_, kwargs) in sorted(ENTRY_POINTS.items()) for key in kwargs]


def _call_with(name: str, key: str, value: Any) -> None:
    call, arguments = ENTRY_POINTS[name]
    with in_scratch_folder():
        returns_or_raises_a_graspopt_error(lambda: call(**{**arguments, key: value}))


@pytest.mark.parametrize(("name", "key"), ARGUMENTS)
def test_every_argument_of_the_mesh_api_refuses_hostile_values(name: str, key: str) -> None:
    for value in FIXED_HOSTILE_VALUES:
        _call_with(name, key, value)


@SCRATCH
@given(data=st.data(), value=hostile_values)
def test_the_mesh_api_refuses_drawn_hostile_arguments(data: st.DataObject, value: Any) -> None:
    name, key = data.draw(st.sampled_from(ARGUMENTS), label="argument")
    _call_with(name, key, value)


def test_the_sweep_covers_the_mesh_api() -> None:
    import graspopt.mesh as mesh

    covered = {name.split(".")[0] for name in ENTRY_POINTS}
    datasets = {"label_objects", "run_job", "LabelJob", "read_table", "write_table"}
    skipped = datasets | {"DEXNET", "embree_available", "FRANKA_TCP_DEPTH", "GRIPPER_PRESETS"}
    for name in mesh.__all__:
        assert name in covered | skipped, f"{name} is not in the hostile-input sweep"


@LABELLING
@given(
    shape=shapes(),
    scale=scales,
    seed=st.integers(0, 2**16),
    fingers=st.integers(2, 5),
    contact=st.sampled_from(["hard", "soft"]),
)
def test_fingertips_climb_on_the_surface(
    shape: Any, scale: float, seed: int, fingers: int, contact: str
) -> None:
    """Issue 22: on any small box or sphere at any scale, the certified Q never falls and every
    contact stays on the surface (in the object's frame, within 1e-9 of its size)."""
    obj = load_object(shape, scale=scale)
    result = ascend_fingertips(
        obj, fingers, 2, seed=seed, contact=contact, torsion=0.01 * obj.rho, rounds=3
    )
    before = np.array([r.value for r in result.seed_quality])
    after = np.array([r.value for r in result.quality])
    assert np.all(after >= before - 1e-12 * np.maximum(1.0, before))
    assert all(r.certified for r in result.quality)
    local = result.points - obj.center
    tri = obj.local_triangles[result.faces]
    normal = obj.face_normals[result.faces]
    off_plane = np.abs(np.sum((local - tri[:, :, 0]) * normal, axis=-1))
    assert np.all(off_plane <= 1e-9 * obj.length_scale), off_plane.max()
    assert np.all(result.barycentric >= 0)
