r"""The grasp poses of other datasets' files in graspopt's terms, and back.

graspopt's pose (:class:`~._poses.GraspPoses`) is a centre :math:`c` (where the jaws close), a
unit closing axis :math:`a` and an approach angle; its frame is :math:`R = [x, a, x \times a]`,
:math:`x` the approach. Each dataset's gripper frame maps onto it so:

GraspNet (17 floats: R, t, depth :math:`d`)
    gripper frame x approach, y closing, z height: axis :math:`R e_y`, approach
    :math:`R e_x`, centre :math:`t + d\,R e_x`.
ACRONYM (``grasps/transforms`` T, the Franka hand)
    +z approach, x closing: axis :math:`T e_x`, approach :math:`T e_z`, centre
    :math:`T\,(0, 0, h)` with :math:`h` = :data:`FRANKA_TCP_DEPTH` (the hand's tool centre
    point).
Dex-Net (``configuration``: centre c, axis a, width, approach angle :math:`\theta`)
    its approach :math:`\cos\theta\, x_0 + \sin\theta\, (x_0 \times a)`, :math:`x_0 =
    (a_y, -a_x, 0)` normalised (:math:`e_x` when it is 0; ``unrotated_full_axis``), the centre
    and axis as they are. (graspopt's own angle turns the other way and has another fallback
    axis, so the conversion goes through the approach direction.)
isaac_grasp (position p, quaternion q of ``panda_hand``)
    +z approach, y closing: axis :math:`R(q)\,e_y`, approach :math:`R(q)\,e_z`, centre
    :math:`p + h\,R(q)\,e_z`.

A frame that is not right-handed in this order is refused; a round trip is the identity to
rounding (the frames are rebuilt from the axis and the approach angle).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core._arrays import FloatArray, bounded_repr, numeric_array, real_number
from ..errors import InvalidGraspError
from ..io._acronym_files import check_transforms
from ._checks import MAX_ROWS, instance
from ._poses import GraspPoses, reference_directions

FRANKA_TCP_DEPTH = 0.1034
"""Metres from the Franka hand's frame to its tool centre point along +z (franka_description's
``panda_hand_tcp``): where its fingertips close."""

GRASPNET_HEIGHT = 0.02
"""GraspNet's gripper height (metres), written when none is given."""


def _finite_rows(value: Any, name: str, width: int) -> FloatArray:
    """``value`` as an (n, width) array of finite numbers (one row may be given flat)."""
    arr = numeric_array(value, name, max_size=MAX_ROWS * width)
    if arr.ndim == 1 and arr.size == width:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width or arr.shape[0] == 0:
        raise InvalidGraspError(f"{name} must have shape (n, {width}), n >= 1, got {arr.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if bad.size:
        raise InvalidGraspError(f"{name} row {bad[0]} is not finite")
    return arr


def _per_grasp(value: Any, name: str, n: int) -> FloatArray:
    """One finite number per grasp (a single number for all)."""
    arr = numeric_array(value, name, max_size=MAX_ROWS)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InvalidGraspError(
            f"{name} must be one number or one per grasp ({n}), got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidGraspError(f"{name} must be finite")
    return arr


def _depth(value: Any) -> float:
    return real_number(value, "tcp_depth", minimum=0.0)


def poses_from_frames(centers: Any, approach: Any, axes: Any) -> GraspPoses:
    """Poses from centres, approach directions and closing axes.

    Parameters
    ----------
    centers : array_like, shape (n, 3)
        Where the jaws close, in metres.
    approach : array_like, shape (n, 3)
        The approach directions (palm to fingertips), of any length.
    axes : array_like, shape (n, 3)
        The closing axes, of any length, orthogonal to the approaches.

    Returns
    -------
    GraspPoses
        The poses whose frames are ``[approach, axis, approach x axis]``.

    Raises
    ------
    InvalidGraspError
        If the shapes differ, or an approach is not orthogonal to its axis (to 1e-6).
    """
    c = _finite_rows(centers, "centers", 3)
    x = _finite_rows(approach, "approach", 3)
    a = _finite_rows(axes, "axes", 3)
    if not c.shape == x.shape == a.shape:
        raise InvalidGraspError(
            f"centers, approach and axes must be (n, 3) each, got {c.shape}, {x.shape}, {a.shape}"
        )
    for name, v in (("approach", x), ("axes", a)):
        zero = np.linalg.norm(v, axis=1) == 0
        if zero.any():
            raise InvalidGraspError(f"{name} row {int(np.argmax(zero))} has zero length")
    with np.errstate(over="ignore", invalid="ignore"):
        a = a / np.linalg.norm(a, axis=1)[:, None]
        x = x / np.linalg.norm(x, axis=1)[:, None]
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(x))):
        raise InvalidGraspError("approach and axes must have lengths a float can hold")
    skew = np.abs(np.einsum("ij,ij->i", x, a)) > 1e-6
    if skew.any():
        raise InvalidGraspError(
            f"grasp {int(np.argmax(skew))}: its approach is not orthogonal to its axis"
        )
    b0 = reference_directions(a)
    angles = np.arctan2(np.einsum("ij,ij->i", x, np.cross(a, b0)), np.einsum("ij,ij->i", x, b0))
    return GraspPoses(c, a, angles)


def _proper(rotations: FloatArray, where: str) -> None:
    off = np.abs(rotations.transpose(0, 2, 1) @ rotations - np.eye(3)).max(axis=(1, 2)) > 1e-5
    off |= np.linalg.det(rotations) < 0
    if off.any():
        raise InvalidGraspError(f"{where}: grasp {int(np.argmax(off))} has no proper rotation")


def graspnet_poses(array: Any) -> tuple[GraspPoses, FloatArray, FloatArray]:
    r"""The poses, widths and depths of GraspNet grasps.

    Parameters
    ----------
    array : array_like, shape (n, 17)
        GraspNet's grasps (a ``GraspGroup`` array).

    Returns
    -------
    poses : GraspPoses
        Centres :math:`t + d\,R e_x`, axes :math:`R e_y`, approaches :math:`R e_x`.
    widths, depths : ndarray, shape (n,)
        The grasps' widths and depths, in metres.

    Raises
    ------
    InvalidGraspError
        If the array is not (n, 17) or a rotation is not proper.
    """
    g = _finite_rows(array, "grasps", 17)
    rotations = g[:, 4:13].reshape(-1, 3, 3)
    _proper(rotations, "grasps")
    depths = g[:, 3]
    centers = g[:, 13:16] + depths[:, None] * rotations[:, :, 0]
    return poses_from_frames(centers, rotations[:, :, 0], rotations[:, :, 1]), g[:, 1], depths


def graspnet_array(
    poses: GraspPoses,
    widths: Any,
    depths: Any,
    *,
    heights: Any = GRASPNET_HEIGHT,
    scores: Any = 0.0,
    object_ids: Any = 0,
) -> FloatArray:
    """GraspNet's 17 floats of graspopt poses (the inverse of :func:`graspnet_poses`).

    Parameters
    ----------
    poses : GraspPoses
        The poses.
    widths, depths : float or array_like, shape (n,)
        The widths and depths, in metres.
    heights : float or array_like, shape (n,)
        The gripper heights (default GraspNet's 0.02 m).
    scores : float or array_like, shape (n,)
        The scores (default 0).
    object_ids : float or array_like, shape (n,)
        The object ids (default 0).

    Returns
    -------
    ndarray, shape (n, 17)
        One GraspNet grasp a row.
    """
    instance(poses, GraspPoses, "poses")
    n = len(poses)
    frames = poses.frames()
    columns = [
        _per_grasp(v, k, n)
        for k, v in (
            ("scores", scores),
            ("widths", widths),
            ("heights", heights),
            ("depths", depths),
        )
    ]
    translation = poses.centers - columns[3][:, None] * frames[:, :, 0]
    ids = _per_grasp(object_ids, "object_ids", n)
    return np.column_stack([*columns, frames.reshape(n, 9), translation, ids])


def acronym_poses(transforms: Any, tcp_depth: float = FRANKA_TCP_DEPTH) -> GraspPoses:
    """The poses of ACRONYM's Franka hand transforms.

    Parameters
    ----------
    transforms : array_like, shape (n, 4, 4)
        ``grasps/transforms``: the hand's poses in the object frame.
    tcp_depth : float
        The tool centre point along the hand's +z (default :data:`FRANKA_TCP_DEPTH`).

    Returns
    -------
    GraspPoses
        Centres :math:`T (0, 0, h)`, axes :math:`T e_x`, approaches :math:`T e_z`.

    Raises
    ------
    InvalidGraspError
        If a transform is not a finite rigid motion.
    """
    t = numeric_array(transforms, "transforms", max_size=MAX_ROWS * 16)
    if t.ndim == 2:
        t = t[None]
    check_transforms(t, "transforms")
    approach = t[:, :3, 2]
    return poses_from_frames(t[:, :3, 3] + _depth(tcp_depth) * approach, approach, t[:, :3, 0])


def acronym_transforms(poses: GraspPoses, tcp_depth: float = FRANKA_TCP_DEPTH) -> FloatArray:
    """ACRONYM's hand transforms of graspopt poses (the inverse of ``acronym_poses``).

    Parameters
    ----------
    poses : GraspPoses
        The poses.
    tcp_depth : float
        The tool centre point along the hand's +z (default :data:`FRANKA_TCP_DEPTH`).

    Returns
    -------
    ndarray, shape (n, 4, 4)
        The hand's poses: columns closing axis, approach x axis, approach; origin
        :math:`c - h x`.
    """
    instance(poses, GraspPoses, "poses")
    depth = _depth(tcp_depth)
    frames = poses.frames()
    x, a = frames[:, :, 0], frames[:, :, 1]
    out = np.zeros((len(poses), 4, 4))
    out[:, :3, 0], out[:, :3, 1], out[:, :3, 2] = a, np.cross(x, a), x
    out[:, :3, 3] = poses.centers - depth * x
    out[:, 3, 3] = 1.0
    return out


def _dexnet_reference(axes: FloatArray) -> FloatArray:
    """Dex-Net's ``unrotated_full_axis`` x: (a_y, -a_x, 0) normalised, e_x when it is 0."""
    x0 = np.stack([axes[:, 1], -axes[:, 0], np.zeros(len(axes))], axis=1)
    length = np.linalg.norm(x0, axis=1)
    x0[length == 0] = [1.0, 0.0, 0.0]
    return np.asarray(x0 / np.linalg.norm(x0, axis=1)[:, None])


def dexnet_poses(configurations: Any) -> tuple[GraspPoses, FloatArray]:
    r"""The poses and open widths of Dex-Net grasp configurations.

    Parameters
    ----------
    configurations : array_like, shape (n, 9) or (n, 10)
        Centre, unit axis, open width, approach angle (and jaw width, min width).

    Returns
    -------
    poses : GraspPoses
        The poses (approach :math:`\cos\theta\, x_0 + \sin\theta\, (x_0 \times a)`).
    widths : ndarray, shape (n,)
        The open widths.

    Raises
    ------
    InvalidGraspError
        If the configurations do not have 9 or 10 columns.
    """
    arr = numeric_array(configurations, "configurations", max_size=MAX_ROWS * 10)
    c = _finite_rows(arr, "configurations", 10 if arr.shape[-1:] == (10,) else 9)
    length = np.linalg.norm(c[:, 3:6], axis=1)
    if np.any(np.abs(length - 1) > 1e-5):
        k = int(np.argmax(np.abs(length - 1) > 1e-5))
        raise InvalidGraspError(f"configurations row {k}: the axis must have length 1 (Dex-Net's)")
    axes = c[:, 3:6] / length[:, None]
    x0 = _dexnet_reference(axes)
    theta = c[:, 7]
    approach = np.cos(theta)[:, None] * x0 + np.sin(theta)[:, None] * np.cross(x0, axes)
    return poses_from_frames(c[:, :3], approach, axes), c[:, 6].copy()


def dexnet_configurations(
    poses: GraspPoses, widths: Any, *, jaw_width: float = 0.0, min_width: float = 0.0
) -> FloatArray:
    """Dex-Net's 10-float configurations of graspopt poses (the inverse of ``dexnet_poses``).

    Parameters
    ----------
    poses : GraspPoses
        The poses.
    widths : float or array_like, shape (n,)
        The open widths.
    jaw_width, min_width : float
        Dex-Net's jaw width and minimum width (default 0).

    Returns
    -------
    ndarray, shape (n, 10)
        Centre, axis, width, approach angle in [0, 2π), jaw width, min width.
    """
    instance(poses, GraspPoses, "poses")
    n = len(poses)
    frames = poses.frames()
    x, a = frames[:, :, 0], frames[:, :, 1]
    x0 = _dexnet_reference(a)
    theta = np.mod(
        np.arctan2(np.einsum("ij,ij->i", x, np.cross(x0, a)), np.einsum("ij,ij->i", x, x0)),
        2 * np.pi,
    )
    width = _per_grasp(widths, "widths", n)
    jaw = real_number(jaw_width, "jaw_width", minimum=0.0)
    least = real_number(min_width, "min_width", minimum=0.0)
    return np.column_stack([poses.centers, a, width, theta, np.full(n, jaw), np.full(n, least)])


DATASET_FORMATS = ("graspnet", "acronym", "dexnet", "isaac")
"""The dataset files :func:`read_dataset_poses` reads."""


def read_dataset_poses(fmt: str, path: Any) -> tuple[GraspPoses, dict[str, Any]]:
    """The grasp poses of a dataset's file, and what else the file says.

    Parameters
    ----------
    fmt : {"graspnet", "acronym", "dexnet", "isaac"}
        The file's format: a GraspNet ``GraspGroup`` ``.npy``, an ACRONYM HDF5 file, a Dex-Net
        HDF5 grasps group, an ``isaac_grasp`` YAML file.
    path : str or path-like
        The file.

    Returns
    -------
    poses : GraspPoses
        One pose per grasp, in the file's order.
    info : dict
        ``source`` (what the reader returned), and ``scale`` for ACRONYM (its ``object/scale``).

    Raises
    ------
    InvalidGraspError
        If ``fmt`` is not one of those, or the file cannot be read (naming the key).
    """
    from ..io import read_acronym, read_dexnet_grasps, read_grasp_group, read_isaac_grasps

    if not isinstance(fmt, str) or fmt not in DATASET_FORMATS:
        raise InvalidGraspError(
            f"format {bounded_repr(fmt)} is not one of {', '.join(map(repr, DATASET_FORMATS))}"
        )
    if fmt == "graspnet":
        array = read_grasp_group(path)
        return graspnet_poses(array)[0], {"source": array}
    if fmt == "acronym":
        grasps = read_acronym(path)
        return acronym_poses(grasps.transforms), {"source": grasps, "scale": grasps.scale}
    if fmt == "dexnet":
        found = read_dexnet_grasps(path)
        return dexnet_poses(found.configurations)[0], {"source": found}
    if fmt == "isaac":
        isaac = read_isaac_grasps(path)
        return isaac_poses(isaac.positions, isaac.quaternions), {"source": isaac}
    raise InvalidGraspError(f"format {fmt!r} is not one of {', '.join(map(repr, DATASET_FORMATS))}")


def quaternion_matrices(quaternions: Any) -> FloatArray:
    """Rotation matrices (n, 3, 3) of unit quaternions ``(w, x, y, z)`` (normalised first)."""
    q = _finite_rows(quaternions, "quaternions", 4)
    length = np.linalg.norm(q, axis=1)
    if np.any(length == 0) or not np.all(np.isfinite(length)):
        raise InvalidGraspError("quaternions must have a finite, non-zero length")
    q = q / length[:, None]
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def matrix_quaternions(rotations: FloatArray) -> FloatArray:
    """Unit quaternions ``(w, x, y, z)``, ``w >= 0``, of rotation matrices (n, 3, 3)."""
    r = np.asarray(rotations, dtype=float)
    out = np.empty((len(r), 4))
    for k, m in enumerate(r):  # (Shepperd's method: the largest of the four first)
        diagonal = [np.trace(m), m[0, 0], m[1, 1], m[2, 2]]
        i = int(np.argmax(diagonal))
        if i == 0:
            s = 2 * np.sqrt(1 + diagonal[0])
            q = [s / 4, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
        else:
            j, k2 = (i % 3) + 1, ((i + 1) % 3) + 1
            a, b, c = i - 1, j - 1, k2 - 1
            s = 2 * np.sqrt(1 + m[a, a] - m[b, b] - m[c, c])
            q = [0.0] * 4
            q[0] = (m[c, b] - m[b, c]) / s
            q[i] = s / 4
            q[j] = (m[b, a] + m[a, b]) / s
            q[k2] = (m[c, a] + m[a, c]) / s
        out[k] = q if q[0] >= 0 else [-v for v in q]
    return out


def isaac_poses(
    positions: Any, quaternions: Any, tcp_depth: float = FRANKA_TCP_DEPTH
) -> GraspPoses:
    """The poses of ``isaac_grasp`` gripper frames (``panda_hand``: +z approach, y closing).

    Parameters
    ----------
    positions : array_like, shape (n, 3)
        The gripper frames' origins in the object frame.
    quaternions : array_like, shape (n, 4)
        Their rotations ``(w, x, y, z)``.
    tcp_depth : float
        The tool centre point along the frame's +z (default :data:`FRANKA_TCP_DEPTH`).

    Returns
    -------
    GraspPoses
        Centres :math:`p + h R e_z`, axes :math:`R e_y`, approaches :math:`R e_z`.

    Raises
    ------
    InvalidGraspError
        If the counts differ.
    """
    p = _finite_rows(positions, "positions", 3)
    r = quaternion_matrices(quaternions)
    if len(r) != len(p):
        raise InvalidGraspError(f"{len(p)} positions but {len(r)} orientations")
    approach = r[:, :, 2]
    return poses_from_frames(p + _depth(tcp_depth) * approach, approach, r[:, :, 1])


def isaac_frames(
    poses: GraspPoses, tcp_depth: float = FRANKA_TCP_DEPTH
) -> tuple[FloatArray, FloatArray]:
    """``isaac_grasp`` positions and quaternions of graspopt poses (inverse of isaac_poses).

    Parameters
    ----------
    poses : GraspPoses
        The poses.
    tcp_depth : float
        The tool centre point along the frame's +z (default :data:`FRANKA_TCP_DEPTH`).

    Returns
    -------
    positions : ndarray, shape (n, 3)
        The gripper frames' origins :math:`c - h x`.
    quaternions : ndarray, shape (n, 4)
        Their rotations ``(w, x, y, z)``, ``w >= 0``.
    """
    instance(poses, GraspPoses, "poses")
    depth = _depth(tcp_depth)
    frames = poses.frames()
    x, a = frames[:, :, 0], frames[:, :, 1]
    rotations = np.stack([np.cross(a, x), a, x], axis=2)
    return poses.centers - depth * x, matrix_quaternions(rotations)


__all__ = [
    "DATASET_FORMATS",
    "FRANKA_TCP_DEPTH",
    "GRASPNET_HEIGHT",
    "acronym_poses",
    "acronym_transforms",
    "dexnet_configurations",
    "dexnet_poses",
    "graspnet_array",
    "graspnet_poses",
    "isaac_frames",
    "isaac_poses",
    "matrix_quaternions",
    "poses_from_frames",
    "quaternion_matrices",
    "read_dataset_poses",
]
