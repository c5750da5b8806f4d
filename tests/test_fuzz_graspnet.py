"""GraspNet's score and the dataset files under hypothesis.

Properties: GraspNet's score does not depend on which jaw is called the first (the grasp turned
by π about its approach), any SDF / GraspGroup / label / isaac_grasp / ACRONYM / Dex-Net file of
random or truncated bytes is read or refused with a :class:`graspopt.GraspOptError`, and
graspopt's poses survive every dataset's frame conversion. ``make test`` runs a few examples of
each, ``make fuzz`` thousands (``conftest.py``).
"""

from __future__ import annotations

import gzip
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspopt import GraspOptError
from graspopt import io as gio
from graspopt.io import SdfGrid
from graspopt.mesh import (
    GraspPoses,
    acronym_poses,
    acronym_transforms,
    dexnet_configurations,
    dexnet_poses,
    graspnet_array,
    graspnet_poses,
    isaac_frames,
    isaac_poses,
)
from graspopt.research.conventions import DexNetSdf, graspnet_scores

pytestmark = pytest.mark.fuzz

SCRATCH = settings(database=None, suppress_health_check=[HealthCheck.data_too_large])


def _sphere() -> DexNetSdf:
    dims, padding, radius = 40, 5, 0.03
    dx = 2 * radius / (dims - 2 * padding)
    axis = -radius - padding * dx + dx * np.arange(dims)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    values = np.sqrt((x / 1.2) ** 2 + y**2 + (z / 0.8) ** 2) - radius  # (an ellipsoid-ish field)
    return DexNetSdf(SdfGrid(values, np.full(3, axis[0]), dx), seed=1)


SPHERE = _sphere()

unit = (
    st.tuples(*[st.floats(-1, 1) for _ in range(3)])
    .map(np.array)
    .filter(lambda v: np.linalg.norm(v) > 0.1)
)


@given(
    center=st.tuples(*[st.floats(-0.04, 0.04) for _ in range(3)]),
    axis=unit,
    angle=st.floats(-3.1, 3.1),
    width=st.floats(0.01, 0.12),
)
def test_the_score_does_not_depend_on_which_jaw_is_first(
    center: tuple[float, float, float], axis: np.ndarray, angle: float, width: float
) -> None:
    poses = GraspPoses([center], [axis], [angle])
    swapped = GraspPoses([center], [-axis], [angle])
    one = graspnet_scores(SPHERE, graspnet_array(poses, width, 0.0))
    two = graspnet_scores(SPHERE, graspnet_array(swapped, width, 0.0))
    assert one.scores[0] == two.scores[0]
    assert np.array_equal(one.contacts.found[0], two.contacts.found[0, ::-1])


READERS = {
    ".sdf": gio.read_sdf,
    ".sdf.gz": gio.read_sdf,
    ".npy": gio.read_grasp_group,
    ".npz": gio.read_grasp_labels,
    ".yaml": gio.read_isaac_grasps,
    ".h5": gio.read_acronym,
    ".hdf5": gio.read_dexnet_grasps,
}


@SCRATCH
@given(suffix=st.sampled_from(sorted(READERS)), data=st.binary(max_size=400), gz=st.booleans())
def test_random_bytes_are_read_or_refused_with_a_graspopt_error(
    suffix: str, data: bytes, gz: bool
) -> None:
    pytest.importorskip("h5py")
    pytest.importorskip("yaml")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"f{suffix}"
        path.write_bytes(gzip.compress(data) if gz else data)
        try:
            READERS[suffix](path)
        except GraspOptError:
            pass


@SCRATCH
@given(cut=st.integers(0, 2000))
def test_truncated_files_are_refused_with_a_graspopt_error(cut: int) -> None:
    grid = SPHERE.grid
    small = SdfGrid(grid.values[:6, :6, :6], grid.origin, grid.dx)
    with tempfile.TemporaryDirectory() as folder:
        full = gio.write_sdf(small, Path(folder) / "s.sdf")
        data = full.read_bytes()
        cut_path = Path(folder) / "c.sdf"
        cut_path.write_bytes(data[: min(cut, len(data) - 2)])
        with pytest.raises(GraspOptError):
            gio.read_sdf(cut_path)


@given(
    centers=st.lists(st.tuples(*[st.floats(-1, 1) for _ in range(3)]), min_size=1, max_size=5),
    seed=st.integers(0, 2**16),
)
def test_poses_survive_every_datasets_frames(
    centers: list[tuple[float, float, float]], seed: int
) -> None:
    rng = np.random.default_rng(seed)
    n = len(centers)
    poses = GraspPoses(centers, rng.normal(size=(n, 3)), rng.uniform(-np.pi, np.pi, n))
    conversions = [
        graspnet_poses(graspnet_array(poses, 0.05, 0.02))[0],
        acronym_poses(acronym_transforms(poses)),
        isaac_poses(*isaac_frames(poses)),
        dexnet_poses(dexnet_configurations(poses, 0.05))[0],
    ]
    for back in conversions:
        np.testing.assert_allclose(back.centers, poses.centers, atol=1e-12)
        np.testing.assert_allclose(back.frames(), poses.frames(), atol=1e-9)


# -- every argument of the new readers, writers and records, one hostile value at a time ----------

IO_SCRATCH = Path(tempfile.mkdtemp())
GRID = SdfGrid(np.zeros((3, 3, 3)) - 0.1, [0.0, 0.0, 0.0], 0.1)
G17 = np.zeros((2, 17))
G17[:, 4:13] = np.eye(3).ravel()


def _io_entry_points() -> dict[str, tuple[object, dict[str, object]]]:
    pytest.importorskip("h5py")
    pytest.importorskip("yaml")
    labels = gio.GraspLabels(np.zeros((1, 3)), np.zeros((1, 1, 1, 1, 3)), np.zeros((1, 1, 1, 1)))
    acronym = gio.AcronymGrasps("m.obj", 1.0, np.tile(np.eye(4), (2, 1, 1)), np.ones(2))
    isaac = gio.IsaacGrasps(
        ["a"], np.ones(1), np.zeros((1, 3)), np.array([[1.0, 0, 0, 0]]), [{}], [{}]
    )
    config = np.array([[0, 0, 0, 1, 0, 0, 0.05, 0, 0, 0.0]])
    dexnet = gio.DexNetGraspSet(np.arange(1), config)
    points = {
        "SdfGrid": (gio.SdfGrid, {"values": np.zeros((3, 3, 3)), "origin": [0, 0, 0], "dx": 0.1}),
        "write_sdf": (gio.write_sdf, {"grid": GRID, "path": IO_SCRATCH / "a.sdf", "digits": 6}),
        "write_grasp_group": (
            gio.write_grasp_group,
            {"array": G17, "path": IO_SCRATCH / "g.npy", "dtype": np.float32},
        ),
        "GraspLabels": (
            gio.GraspLabels,
            {
                "points": np.zeros((1, 3)),
                "offsets": np.zeros((1, 1, 1, 1, 3)),
                "scores": np.zeros((1, 1, 1, 1)),
                "collision": None,
            },
        ),
        "write_grasp_labels": (
            gio.write_grasp_labels,
            {"labels": labels, "path": IO_SCRATCH / "l.npz"},
        ),
        "AcronymGrasps": (
            gio.AcronymGrasps,
            {
                "mesh_file": "m.obj",
                "scale": 1.0,
                "transforms": np.tile(np.eye(4), (2, 1, 1)),
                "success": np.ones(2),
                "extra": {},
            },
        ),
        "write_acronym": (gio.write_acronym, {"grasps": acronym, "path": IO_SCRATCH / "a.h5"}),
        "IsaacGrasps": (
            gio.IsaacGrasps,
            {
                "names": ["a"],
                "confidence": np.ones(1),
                "positions": np.zeros((1, 3)),
                "quaternions": np.array([[1.0, 0, 0, 0]]),
                "cspace": [{}],
                "pregrasp": [{}],
                "object_frame": "",
                "gripper_frame": "",
                "extra": {},
            },
        ),
        "write_isaac_grasps": (
            gio.write_isaac_grasps,
            {"grasps": isaac, "path": IO_SCRATCH / "i.yaml"},
        ),
        "DexNetGraspSet": (
            gio.DexNetGraspSet,
            {"ids": np.arange(1), "configurations": config, "frames": ["object"], "metrics": [{}]},
        ),
        "write_dexnet_grasps": (
            gio.write_dexnet_grasps,
            {"grasps": dexnet, "path": IO_SCRATCH / "x.hdf5", "group": "grasps"},
        ),
    }
    for call, arguments in points.values():
        call(**arguments)  # (the base arguments are valid)
    points["read_dexnet_grasps"] = (
        gio.read_dexnet_grasps,
        {"path": IO_SCRATCH / "x.hdf5", "group": "grasps"},
    )
    points["read_sdf"] = (gio.read_sdf, {"path": IO_SCRATCH / "a.sdf"})
    return points


def test_every_argument_of_the_dataset_io_refuses_hostile_values(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # (a hostile path such as 'abc' is written where the test runs)
    from test_fuzz_inputs import FIXED_HOSTILE_VALUES, returns_or_raises_a_graspopt_error

    for call, arguments in _io_entry_points().values():
        for key in arguments:
            for value in FIXED_HOSTILE_VALUES:
                returns_or_raises_a_graspopt_error(
                    lambda: call(**{**arguments, key: value})  # type: ignore[operator]  # noqa: B023
                )


def _research_entry_points() -> dict[str, tuple[object, dict[str, object]]]:
    pytest.importorskip("trimesh")
    import trimesh

    from graspopt.mesh import RayCaster, load_object
    from graspopt.research.conventions import dexnet_grasps
    from graspopt.research.validation import (
        audit_causes,
        graspnet_mesh,
        mesh_scores,
        validate_graspnet,
    )

    grasps = G17[:1].copy()
    grasps[0, 1] = 0.05
    result = graspnet_scores(SPHERE, grasps)
    ball = load_object(trimesh.creation.icosphere(radius=0.03))
    caster = RayCaster(ball.vertices, ball.faces)
    grid = (1.2, 1.0, 0.8, 0.6, 0.4, 0.2)
    row = {"mesh": "x.ply", "grasp": grasps[0].tolist(), "score": -1}
    return {
        "DexNetSdf": (DexNetSdf, {"grid": SPHERE.grid, "seed": 1}),
        "graspnet_scores": (
            graspnet_scores,
            {"sdf": SPHERE, "grasps": grasps, "seed": None, "mus": grid},
        ),
        "dexnet_grasps": (dexnet_grasps, {"grasps": grasps}),
        "validate_graspnet": (validate_graspnet, {"table": [row], "folder": str(IO_SCRATCH)}),
        "graspnet_mesh": (graspnet_mesh, {"path": str(IO_SCRATCH / "none.obj"), "name": None}),
        "mesh_scores": (
            mesh_scores,
            {"obj": ball, "caster": caster, "graspnet": result, "mus": grid},
        ),
        "audit_causes": (
            audit_causes,
            {
                "graspnet": result,
                "mesh": mesh_scores(ball, caster, result),
                "dx": SPHERE.dx,
                "mus": grid,
            },
        ),
    }


def test_every_argument_of_the_graspnet_model_refuses_hostile_values(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # (a hostile path such as 'abc' is written where the test runs)
    from test_fuzz_inputs import FIXED_HOSTILE_VALUES, returns_or_raises_a_graspopt_error

    for call, arguments in _research_entry_points().values():
        for key in arguments:
            for value in FIXED_HOSTILE_VALUES:
                returns_or_raises_a_graspopt_error(
                    lambda: call(**{**arguments, key: value})  # type: ignore[operator]  # noqa: B023
                )
