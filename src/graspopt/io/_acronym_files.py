"""ACRONYM's grasp files (HDF5, NVlabs/acronym): read and written field by field.

The keys ``acronym_tools.load_mesh`` and ``load_grasps`` read:

=============================================  ===============================================
``object/file``                                the mesh file (text)
``object/scale``                               its scale to metres
``grasps/transforms``                          (N, 4, 4): the Franka hand's pose in the object
                                               frame (+z approach, x closing, the fingers at
                                               x = ±0.041 m, their pads 0.066-0.112 m along z)
``grasps/qualities/flex/object_in_gripper``    (N,) 1 where the simulated grasp held the object
=============================================  ===============================================

Every other dataset of the file (``object/mass``, ``gripper/type``, the other ``flex``
qualities, ...) is kept in :attr:`AcronymGrasps.extra` by its path and written back, so a round
trip is the identity. New quality labels go under ``grasps/qualities/<name>/`` (e.g.
``grasps/qualities/graspopt/q1``). Needs h5py (``pip install "graspopt[datasets]"``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import numeric_array, real_number
from ..errors import InvalidGraspError
from ._paths import check_writable, input_file

MESH_FILE = "object/file"
MESH_SCALE = "object/scale"
TRANSFORMS = "grasps/transforms"
SUCCESS = "grasps/qualities/flex/object_in_gripper"
REQUIRED = (MESH_FILE, MESH_SCALE, TRANSFORMS, SUCCESS)
"""The keys ACRONYM's own loaders read (all required)."""


@dataclass(frozen=True, eq=False)
class AcronymGrasps:
    """The grasps of one ACRONYM file.

    Attributes
    ----------
    mesh_file : str
        ``object/file``.
    scale : float
        ``object/scale``.
    transforms : ndarray, shape (n, 4, 4)
        ``grasps/transforms``: rigid motions (a rotation, a translation, last row 0 0 0 1).
    success : ndarray, shape (n,)
        ``grasps/qualities/flex/object_in_gripper``.
    extra : dict
        Every other dataset, by its path in the file (arrays, numbers or text).
    """

    mesh_file: str
    scale: float
    transforms: np.ndarray
    success: np.ndarray
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.mesh_file, str):
            raise InvalidGraspError(f"{MESH_FILE!r} must be text")
        object.__setattr__(self, "scale", real_number(self.scale, MESH_SCALE, positive=True))
        transforms = numeric_array(self.transforms, TRANSFORMS)
        check_transforms(transforms, TRANSFORMS)
        object.__setattr__(self, "transforms", transforms)
        success = numeric_array(self.success, SUCCESS)
        if success.shape != (len(transforms),):
            raise InvalidGraspError(
                f"{SUCCESS!r} must have one value per grasp ({len(transforms)}), got shape "
                f"{success.shape}"
            )
        if not isinstance(self.extra, dict):
            raise InvalidGraspError("extra must be a dict of datasets by path")


def check_transforms(transforms: Any, where: str) -> None:
    """``transforms`` are (n, 4, 4) finite rigid motions (rotations to 1e-6), or an error."""
    t = np.asarray(transforms)
    if t.ndim != 3 or t.shape[1:] != (4, 4) or t.dtype.kind not in "fiu":
        raise InvalidGraspError(f"{where!r} must have shape (n, 4, 4), got {t.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(t), axis=(1, 2)))
    if bad.size:
        raise InvalidGraspError(f"{where!r}: grasp {bad[0]} is not finite")
    rotations = t[:, :3, :3]
    off = np.abs(rotations.transpose(0, 2, 1) @ rotations - np.eye(3)).max(axis=(1, 2)) > 1e-6
    off |= np.abs(t[:, 3] - [0, 0, 0, 1]).max(axis=1) > 0
    off |= np.linalg.det(rotations) < 0
    if off.any():
        raise InvalidGraspError(f"{where!r}: grasp {int(np.argmax(off))} is not a rigid motion")


def _h5py() -> Any:
    return optional_import("h5py", "reading and writing ACRONYM files")


def _decoded(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    return value


def read_acronym(path: str | os.PathLike[str]) -> AcronymGrasps:
    """Read an ACRONYM grasp file.

    Raises
    ------
    InvalidGraspError
        If the file is not HDF5, a required key is missing (named) or a dataset has the wrong
        shape (the key named).
    MissingDependencyError
        If h5py is not installed.
    """
    h5py = _h5py()
    p = input_file(path, "ACRONYM file")
    try:
        handle = h5py.File(p, "r")
    except OSError as exc:
        raise InvalidGraspError(f"{p}: not an HDF5 file ({exc})") from None
    with handle:
        data: dict[str, Any] = {}
        handle.visititems(
            lambda name, obj: (
                data.__setitem__(name, _decoded(obj[()])) if isinstance(obj, h5py.Dataset) else None
            )
        )
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise InvalidGraspError(f"{p}: missing key(s) {', '.join(map(repr, missing))}")
    mesh_file = data.pop(MESH_FILE)
    if not isinstance(mesh_file, str):
        raise InvalidGraspError(f"{p}: {MESH_FILE!r} must be text, got {type(mesh_file).__name__}")
    scale = data.pop(MESH_SCALE)
    try:
        scale = float(scale)
    except (TypeError, ValueError):
        raise InvalidGraspError(f"{p}: {MESH_SCALE!r} must be a number") from None
    try:
        return AcronymGrasps(mesh_file, scale, data.pop(TRANSFORMS), data.pop(SUCCESS), data)
    except InvalidGraspError as exc:
        raise InvalidGraspError(f"{p}: {exc}") from None


def write_acronym(grasps: AcronymGrasps, path: str | os.PathLike[str]) -> Path:
    """Write ``grasps`` as an ACRONYM file (every key it was read with, and its extra datasets)."""
    if not isinstance(grasps, AcronymGrasps):
        raise InvalidGraspError(f"grasps must be AcronymGrasps, got {type(grasps).__name__}")
    h5py = _h5py()
    p = check_writable(path)
    datasets = {
        MESH_FILE: grasps.mesh_file,
        MESH_SCALE: grasps.scale,
        TRANSFORMS: np.asarray(grasps.transforms),
        SUCCESS: np.asarray(grasps.success),
        **grasps.extra,
    }
    try:
        with h5py.File(p, "w") as handle:
            for key, value in datasets.items():
                if isinstance(value, str):
                    handle.create_dataset(key, data=value, dtype=h5py.string_dtype())
                else:
                    handle.create_dataset(key, data=value)
    except (OSError, TypeError, ValueError) as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc})") from None
    return p


__all__ = [
    "MESH_FILE",
    "MESH_SCALE",
    "REQUIRED",
    "SUCCESS",
    "TRANSFORMS",
    "AcronymGrasps",
    "check_transforms",
    "read_acronym",
    "write_acronym",
]
