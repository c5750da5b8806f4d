"""Other datasets' grasp files: GraspNet's .npy / .npz, ACRONYM's HDF5, NVIDIA's isaac_grasp YAML.

Each format round-trips exactly, is read the way its own reference code reads it (graspnetAPI:
``np.load``; ACRONYM: ``h5py`` by key), refuses a malformed file with an error naming the key,
and maps onto graspopt's poses by the frame conversions of :mod:`graspopt.mesh._dataset_poses`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from graspopt.errors import InvalidGraspError
from graspopt.io import (
    AcronymGrasps,
    DexNetGraspSet,
    GraspLabels,
    read_acronym,
    read_dexnet_grasps,
    read_grasp_group,
    read_grasp_labels,
    read_isaac_grasps,
    write_acronym,
    write_dexnet_grasps,
    write_grasp_group,
    write_grasp_labels,
    write_isaac_grasps,
)
from graspopt.mesh import (
    FRANKA_TCP_DEPTH,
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
from validation_tables import DATA

h5py = pytest.importorskip("h5py")
yaml = pytest.importorskip("yaml")


def random_poses(n: int = 12, seed: int = 3) -> GraspPoses:
    rng = np.random.default_rng(seed)
    return GraspPoses(rng.normal(0, 0.05, (n, 3)), rng.normal(size=(n, 3)), rng.uniform(-3, 3, n))


def same_poses(a: GraspPoses, b: GraspPoses, tol: float = 1e-12) -> None:
    np.testing.assert_allclose(a.centers, b.centers, atol=tol)
    np.testing.assert_allclose(a.frames(), b.frames(), atol=tol)


# -- GraspNet ---------------------------------------------------------------------------------------


def test_grasp_groups_round_trip_and_are_what_graspnetapi_loads(tmp_path: Path) -> None:
    poses = random_poses()
    array = graspnet_array(poses, np.full(12, 0.05), np.full(12, 0.02), scores=0.4)
    for dtype in (np.float64, np.float32):
        path = write_grasp_group(array, tmp_path / f"g-{np.dtype(dtype).name}.npy", dtype=dtype)
        back = read_grasp_group(path)
        assert back.dtype == dtype
        assert np.array_equal(back, array.astype(dtype))
        assert np.array_equal(np.load(path), back)  # (GraspGroup.from_npy is np.load)
    again, widths, depths = graspnet_poses(read_grasp_group(tmp_path / "g-float64.npy"))
    same_poses(again, poses)
    assert np.all(widths == 0.05) and np.all(depths == 0.02)


def test_graspnet_poses_put_the_centre_where_graspnets_own_conversion_does() -> None:
    rows = json.loads((DATA / "graspnet-dev.json").read_text())[:20]
    poses, widths, _ = graspnet_poses([r["grasp"] for r in rows])
    for k, row in enumerate(rows):
        np.testing.assert_allclose(poses.centers[k], row["dexnet_grasp"]["center"], atol=1e-9)
        np.testing.assert_allclose(poses.axes[k], row["dexnet_grasp"]["axis"], atol=1e-9)
        assert widths[k] == pytest.approx(row["dexnet_grasp"]["open_width"], abs=1e-9)


def test_bad_grasp_groups_are_refused_naming_what(tmp_path: Path) -> None:
    np.save(tmp_path / "short.npy", np.zeros((3, 16)))
    with pytest.raises(InvalidGraspError, match=r"short\.npy.*\(n, 17\)"):
        read_grasp_group(tmp_path / "short.npy")
    bad = np.zeros((3, 17))
    bad[1, 5] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    with pytest.raises(InvalidGraspError, match="row 1 is not finite"):
        read_grasp_group(tmp_path / "nan.npy")
    (tmp_path / "text.npy").write_text("not numpy")
    with pytest.raises(InvalidGraspError, match=r"text\.npy"):
        read_grasp_group(tmp_path / "text.npy")
    reflected = graspnet_array(random_poses(2), 0.05, 0.02)
    reflected[:, 4:13] *= -1
    with pytest.raises(InvalidGraspError, match="proper rotation"):
        graspnet_poses(reflected)


def labels(n: int = 4, collision: bool = True) -> GraspLabels:
    rng = np.random.default_rng(1)
    offsets = rng.uniform(0, 0.1, (n, 3, 2, 4, 3)).astype(np.float32)
    scores = rng.choice([-1.0, 0.2, 0.4, 1.2], size=(n, 3, 2, 4)).astype(np.float32)
    hits = rng.random((n, 3, 2, 4)) < 0.3 if collision else None
    return GraspLabels(rng.normal(size=(n, 3)).astype(np.float32), offsets, scores, hits)


@pytest.mark.parametrize("collision", [True, False])
def test_label_files_round_trip_and_name_a_missing_key(tmp_path: Path, collision: bool) -> None:
    written = labels(collision=collision)
    path = write_grasp_labels(written, tmp_path / "000_labels.npz")
    back = read_grasp_labels(path)
    for key in ("points", "offsets", "scores"):
        assert np.array_equal(getattr(back, key), getattr(written, key))
    assert (back.collision is None) == (not collision)
    if collision:
        assert np.array_equal(back.collision, written.collision)
    with np.load(path) as archive:  # (graspnetAPI's loadGraspLabels)
        assert np.array_equal(archive["scores"], written.scores)
    np.savez(tmp_path / "001_labels.npz", points=written.points, offsets=written.offsets)
    with pytest.raises(InvalidGraspError, match=r"missing key.*'scores'"):
        read_grasp_labels(tmp_path / "001_labels.npz")
    np.savez(
        tmp_path / "002_labels.npz",
        points=written.points,
        offsets=written.offsets,
        scores=written.scores[:, :2],
    )
    with pytest.raises(InvalidGraspError, match="'scores' must have shape"):
        read_grasp_labels(tmp_path / "002_labels.npz")


# -- ACRONYM ----------------------------------------------------------------------------------------


def acronym_file(path: Path, transforms: np.ndarray, drop: str = "") -> Path:
    """A file laid out as ACRONYM's (keys, dtypes), as its dataset's files are."""
    with h5py.File(path, "w") as f:
        items = {
            "object/file": "meshes/Mug/10f6e0.obj",
            "object/scale": 0.00026,
            "object/mass": 0.4,
            "gripper/type": "panda",
            "grasps/transforms": transforms,
            "grasps/qualities/flex/object_in_gripper": (np.arange(len(transforms)) % 2),
        }
        for key, value in items.items():
            if key == drop:
                continue
            if isinstance(value, str):
                f.create_dataset(key, data=value, dtype=h5py.string_dtype())
            else:
                f.create_dataset(key, data=value)
    return path


def test_acronym_files_round_trip_field_by_field(tmp_path: Path) -> None:
    poses = random_poses()
    transforms = acronym_transforms(poses)
    source = acronym_file(tmp_path / "mug.h5", transforms)
    grasps = read_acronym(source)
    assert grasps.mesh_file == "meshes/Mug/10f6e0.obj" and grasps.scale == 0.00026
    assert np.array_equal(grasps.transforms, transforms)
    assert grasps.extra["gripper/type"] == "panda"
    same_poses(acronym_poses(grasps.transforms), poses)
    copy = write_acronym(grasps, tmp_path / "copy.h5")
    with h5py.File(copy, "r") as data:  # (ACRONYM's load_mesh and load_grasps, key by key)
        assert data["object/file"][()].decode("utf-8") == grasps.mesh_file
        assert data["object/scale"][()] == grasps.scale
        assert np.array_equal(np.array(data["grasps/transforms"]), transforms)
        success = np.array(data["grasps/qualities/flex/object_in_gripper"])
        assert np.array_equal(success, grasps.success)
        assert data["object/mass"][()] == 0.4


def test_the_franka_hand_frame_maps_onto_graspopts_pose() -> None:
    t = np.eye(4)[None].copy()
    t[0, :3, 3] = [0.1, 0.2, 0.3]
    pose = acronym_poses(t)
    np.testing.assert_allclose(pose.centers[0], [0.1, 0.2, 0.3 + FRANKA_TCP_DEPTH], atol=1e-15)
    np.testing.assert_allclose(pose.axes[0], [1, 0, 0], atol=1e-15)  # closing along x
    np.testing.assert_allclose(pose.frames()[0][:, 0], [0, 0, 1], atol=1e-15)  # approach +z


def test_bad_acronym_files_name_the_key(tmp_path: Path) -> None:
    transforms = acronym_transforms(random_poses(3))
    path = acronym_file(tmp_path / "a.h5", transforms, drop="grasps/transforms")
    with pytest.raises(InvalidGraspError, match=r"missing key.*'grasps/transforms'"):
        read_acronym(path)
    squashed = transforms.copy()
    squashed[1, :3, :3] *= 2
    with pytest.raises(InvalidGraspError, match="grasp 1 is not a rigid motion"):
        read_acronym(acronym_file(tmp_path / "b.h5", squashed))
    (tmp_path / "c.h5").write_text("text")
    with pytest.raises(InvalidGraspError, match="not an HDF5 file"):
        read_acronym(tmp_path / "c.h5")
    with pytest.raises(InvalidGraspError, match="one value per grasp"):
        AcronymGrasps("m.obj", 1.0, transforms, np.zeros(2))


# -- isaac_grasp ------------------------------------------------------------------------------------

SPEC_EXAMPLE = """\
format: isaac_grasp
format_version: 1.0

# These reference frames come from a grasp authored in USD
object_frame: /World/mug
gripper_frame: /World/panda_hand

grasps:
  "grasp_0":
    confidence: 1.0
    position: [-0.04346, 0.06759, 0.19895]
    orientation: {w: 0.00332, xyz: [0.98453, 0.16837, 0.04837]}
    cspace_position:
      panda_finger_joint1: 0.00943
    pregrasp_cspace_position:
      panda_finger_joint1: 0.04
"""
"""The example of the isaac_grasp specification (Isaac ROS documentation)."""


def test_the_specifications_example_is_read_and_round_trips(tmp_path: Path) -> None:
    source = tmp_path / "mug.yaml"
    source.write_text(SPEC_EXAMPLE)
    grasps = read_isaac_grasps(source)
    assert grasps.names == ["grasp_0"] and grasps.gripper_frame == "/World/panda_hand"
    np.testing.assert_array_equal(grasps.positions, [[-0.04346, 0.06759, 0.19895]])
    np.testing.assert_array_equal(grasps.quaternions, [[0.00332, 0.98453, 0.16837, 0.04837]])
    assert grasps.cspace == [{"panda_finger_joint1": 0.00943}]
    back = read_isaac_grasps(write_isaac_grasps(grasps, tmp_path / "copy.yaml"))
    assert back.names == grasps.names and back.pregrasp == grasps.pregrasp
    assert np.array_equal(back.quaternions, grasps.quaternions)
    assert np.array_equal(back.positions, grasps.positions)


def test_isaac_frames_round_trip_through_graspopts_poses() -> None:
    poses = random_poses()
    positions, quaternions = isaac_frames(poses)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, atol=1e-15)
    same_poses(isaac_poses(positions, quaternions), poses)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda t: t.replace("    position: [-0.04346, 0.06759, 0.19895]\n", ""),
            "grasp_0.*'position'",
        ),
        (lambda t: t.replace("0.06759, ", ""), r"grasps\.grasp_0\.position must be a list of 3"),
        (lambda t: t.replace("w: 0.00332", "w: 3.0"), "unit quaternion"),
        (lambda t: t.replace("format: isaac_grasp", "format: other"), "'format' must be"),
        (lambda t: t.replace("0.00943", "abc"), r"cspace_position\.panda_finger_joint1"),
        (lambda t: t + "  : [\n", "not YAML"),
    ],
)
def test_bad_isaac_files_name_the_key(tmp_path: Path, change: object, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(change(SPEC_EXAMPLE))  # type: ignore[operator]
    with pytest.raises(InvalidGraspError, match=message):
        read_isaac_grasps(path)


# -- Dex-Net ----------------------------------------------------------------------------------------


def dexnet_group(path: Path, configurations: np.ndarray, drop: str = "") -> Path:
    """A grasps group laid out as Dex-Net's ``Hdf5ObjectFactory.write_grasps`` writes it."""
    with h5py.File(path, "w") as f:
        data = f.create_group("grasps/yumi_metal_spline")
        data.attrs.create("num_grasps", len(configurations))
        for i, config in enumerate(configurations):
            g = data.create_group(f"grasp_{i}")
            for key, value in (
                ("id", i),
                ("type", "ParallelJawPtGrasp3D"),
                ("configuration", config),
                ("frame", "object"),
            ):
                if not (key == drop and i == 1):
                    g.attrs.create(key, value)
            g.create_group("metrics").attrs.create("robust_ferrari_canny", 0.001 * i)
    return path


def test_dexnet_groups_round_trip_and_keep_their_metrics(tmp_path: Path) -> None:
    poses = random_poses()
    configurations = dexnet_configurations(poses, 0.05)
    source = dexnet_group(tmp_path / "db.hdf5", configurations)
    grasps = read_dexnet_grasps(source, "grasps/yumi_metal_spline")
    assert np.array_equal(grasps.configurations, configurations)
    assert grasps.metrics[3] == {"robust_ferrari_canny": 0.003}
    again, widths = dexnet_poses(grasps.configurations)
    same_poses(again, poses)
    assert np.all(widths == 0.05)
    copy = read_dexnet_grasps(write_dexnet_grasps(grasps, tmp_path / "copy.hdf5"), "grasps")
    assert np.array_equal(copy.configurations, grasps.configurations)
    assert copy.metrics == grasps.metrics and copy.frames == grasps.frames


def test_dexnet_approach_angles_turn_as_dexnets_grasp_frame() -> None:
    # Dex-Net's rotated_full_axis: R = [x0, a, x0 x a] R_y(theta), R_y's columns (c, 0, s),
    # (0, 1, 0), (-s, 0, c): the approach is cos(theta) x0 + sin(theta) (x0 x a)
    rng = np.random.default_rng(8)
    axes = rng.normal(size=(20, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    axes[0] = [0, 0, 1]  # (x0 = (a_y, -a_x, 0) is 0: Dex-Net takes e_x)
    theta = rng.uniform(0, 2 * np.pi, 20)
    configurations = np.column_stack(
        [np.zeros((20, 3)), axes, np.full(20, 0.05), theta, np.zeros((20, 2))]
    )
    poses, _ = dexnet_poses(configurations)
    for k in range(20):
        x0 = np.array([axes[k, 1], -axes[k, 0], 0.0])
        x0 = np.array([1.0, 0, 0]) if np.linalg.norm(x0) == 0 else x0 / np.linalg.norm(x0)
        unrotated = np.column_stack([x0, axes[k], np.cross(x0, axes[k])])
        c, s_ = np.cos(theta[k]), np.sin(theta[k])
        rotation_y = np.column_stack([[c, 0, s_], [0, 1, 0], [-s_, 0, c]])
        np.testing.assert_allclose(
            poses.frames()[k][:, 0], (unrotated @ rotation_y)[:, 0], atol=1e-12
        )
    back = dexnet_configurations(poses, 0.05)
    np.testing.assert_allclose(back[:, 7], theta, atol=1e-9)


def test_graspnets_dexnet_angles_turn_the_other_way() -> None:
    # graspnetAPI's matrix_to_dexnet_params takes sin(theta) = -approach . (x0 x a): its angle
    # is minus Dex-Net's (harmless for its scores, which do not use the approach)
    rows = json.loads((DATA / "graspnet-dev.json").read_text())[:30]
    configurations = [
        [
            *r["dexnet_grasp"]["center"],
            *r["dexnet_grasp"]["axis"],
            r["dexnet_grasp"]["open_width"],
            -r["dexnet_grasp"]["approach_angle"],
            0,
            0,
        ]
        for r in rows
    ]
    poses, _ = dexnet_poses(configurations)
    approach = np.array([np.reshape(r["grasp"][4:13], (3, 3))[:, 0] for r in rows])
    np.testing.assert_allclose(poses.frames()[:, :, 0], approach, atol=1e-8)


def test_bad_dexnet_groups_name_the_key(tmp_path: Path) -> None:
    configurations = dexnet_configurations(random_poses(3), 0.05)
    path = dexnet_group(tmp_path / "a.hdf5", configurations, drop="configuration")
    with pytest.raises(InvalidGraspError, match=r"grasp_1 has no attribute 'configuration'"):
        read_dexnet_grasps(path, "grasps/yumi_metal_spline")
    with pytest.raises(InvalidGraspError, match="no group 'nothing'"):
        read_dexnet_grasps(path, "nothing")
    with pytest.raises(InvalidGraspError, match="no attribute 'num_grasps'"):
        read_dexnet_grasps(path, "grasps")
    bent = configurations.copy()
    bent[0, 3:6] *= 1.1
    with pytest.raises(InvalidGraspError, match="axis of a configuration must have length 1"):
        DexNetGraspSet(np.arange(3), bent)


def test_dexnet_and_acronym_values_of_the_wrong_kind_name_the_key(tmp_path: Path) -> None:
    path = tmp_path / "d.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("g").attrs["num_grasps"] = "many"
    with pytest.raises(InvalidGraspError, match="'num_grasps' must be a whole number"):
        read_dexnet_grasps(path, "g")
    with h5py.File(path, "w") as f:
        g = f.create_group("g")
        g.attrs["num_grasps"] = 1
        entry = g.create_group("grasp_0")
        entry.attrs.update({"id": 0, "type": "ParallelJawPtGrasp3D", "configuration": "abc"})
    with pytest.raises(InvalidGraspError, match="grasp_0 configuration must be numbers"):
        read_dexnet_grasps(path, "g")
    with h5py.File(tmp_path / "a.h5", "w") as f:
        f.create_dataset("object/file", data="m.obj", dtype=h5py.string_dtype())
        f["object/scale"] = 1.0
        f["grasps/transforms"] = np.tile(np.eye(4), (2, 1, 1))
        f.create_dataset(
            "grasps/qualities/flex/object_in_gripper", data=["a", "b"], dtype=h5py.string_dtype()
        )
    with pytest.raises(
        InvalidGraspError, match="object_in_gripper must be a number or an array of numbers"
    ):
        read_acronym(tmp_path / "a.h5")


# -- graspopt label --format ------------------------------------------------------------------------

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
BLOCK = str(EXAMPLES / "meshes" / "angle_block.STL")
ACRONYM_EXAMPLE = EXAMPLES / "datasets" / "angle_block-acronym.h5"


def test_label_writes_its_labels_into_a_copy_of_an_acronym_file(tmp_path: Path) -> None:
    pytest.importorskip("trimesh")
    from graspopt.cli import main
    from graspopt.mesh import read_table

    out = tmp_path / "labelled.h5"
    argv = ["label", BLOCK, str(ACRONYM_EXAMPLE), "--format", "acronym", "--gripper", "franka"]
    assert main([*argv, "--out", str(out)]) == 0  # (the scale is the file's object/scale)
    source, labelled = read_acronym(ACRONYM_EXAMPLE), read_acronym(out)
    assert np.array_equal(labelled.transforms, source.transforms)
    assert labelled.extra["gripper/type"] == "panda"
    q1 = labelled.extra["grasps/qualities/graspopt/q1"]
    table = tmp_path / "labels.csv"
    assert main([*argv, "--out", str(table)]) == 0
    frame, _ = read_table(table)
    assert np.array_equal(q1, frame.q1.to_numpy())
    assert main([*argv, "--scale", "0.1", "--out", str(tmp_path / "x.csv")]) == 2
    npy = write_grasp_group(
        graspnet_array(acronym_poses(source.transforms), 0.08, 0.0), tmp_path / "g.npy"
    )
    graspnet_argv = ["label", BLOCK, str(npy), "--format", "graspnet", "--scale", "0.05"]
    assert main([*graspnet_argv, "--gripper", "franka", "--out", str(tmp_path / "g.csv")]) == 0
    again, _ = read_table(tmp_path / "g.csv")
    np.testing.assert_allclose(again.q1.to_numpy(), frame.q1.to_numpy(), rtol=1e-5)
    assert main([*graspnet_argv, "--out", str(tmp_path / "g.h5")]) == 2  # (.h5: ACRONYM only)
