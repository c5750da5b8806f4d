"""Dex-Net's grasps in its HDF5 databases (``dexnet.database.hdf5_factory``), read and written.

A grasps group (in a Dex-Net database, ``datasets/<name>/objects/<key>/grasps/<gripper>``) has
the attribute ``num_grasps`` and one subgroup ``grasp_<id>`` a grasp, whose attributes are

``id``
    the grasp's id;
``type``
    ``ParallelJawPtGrasp3D`` (the only type Dex-Net reads back);
``configuration``
    10 floats: centre (3), unit axis (3), open width, approach angle, jaw width, min width
    (9 in old databases: no min width);
``frame``
    the reference frame's name (``object``);

and whose subgroup ``metrics`` holds one attribute per quality metric (``robust_ferrari_canny``,
``force_closure``, ...). Needs h5py (``pip install "graspopt[datasets]"``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import bounded_repr, numeric_array
from ..errors import InvalidGraspError
from ._paths import check_writable, input_file

GRASP_TYPE = "ParallelJawPtGrasp3D"
CONFIGURATION_SIZES = (9, 10)


@dataclass(frozen=True, eq=False)
class DexNetGraspSet:
    """The parallel-jaw grasps of one Dex-Net grasps group.

    Attributes
    ----------
    ids : ndarray of int, shape (n,)
        The grasps' ids.
    configurations : ndarray, shape (n, 10)
        Centre, axis, open width, approach angle, jaw width, min width (0 where a 9-float
        configuration had none).
    frames : list of str
        Each grasp's ``frame``.
    metrics : list of dict
        Each grasp's metrics by name.
    """

    ids: np.ndarray
    configurations: np.ndarray
    frames: list[str] = field(default_factory=list)
    metrics: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        c = numeric_array(self.configurations, "configurations")
        if c.ndim != 2 or c.shape[1] != 10:
            raise InvalidGraspError(f"configurations must have shape (n, 10), got {c.shape}")
        axis = np.linalg.norm(c[:, 3:6], axis=1)
        off = np.abs(axis - 1) > 1e-5
        if off.any():
            raise InvalidGraspError(
                f"grasp {int(np.argmax(off))}: the axis of a configuration must have length 1 "
                f"(Dex-Net refuses it), got {axis[np.argmax(off)]:.9g}"
            )
        n = len(c)
        ids = numeric_array(self.ids, "ids")
        if ids.shape != (n,) or not np.all(ids == np.round(ids)):
            raise InvalidGraspError(f"ids must be {n} whole numbers")
        for name, value in (("frames", self.frames), ("metrics", self.metrics)):
            if value is not None and not isinstance(value, (list, tuple)):
                raise InvalidGraspError(f"{name} must be a list, got {bounded_repr(value)}")
        frames = list(self.frames or []) or ["object"] * n
        metrics = list(self.metrics or []) or [{} for _ in range(n)]
        if len(frames) != n or len(metrics) != n:
            raise InvalidGraspError("ids, configurations, frames and metrics differ in length")
        object.__setattr__(self, "configurations", c)
        object.__setattr__(self, "ids", ids.astype(np.int64))
        object.__setattr__(self, "frames", frames)
        object.__setattr__(self, "metrics", metrics)


def _decoded(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def _whole(value: Any, where: str) -> int:
    try:
        number = int(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidGraspError(f"{where} must be a whole number, got {value!r}") from None
    if number < 0 or number != value:
        raise InvalidGraspError(f"{where} must be a whole number >= 0, got {value!r}")
    return number


def grasp_groups(handle: Any) -> list[str]:
    """The paths of the groups of an open HDF5 file that have a ``num_grasps`` attribute."""
    found: list[str] = []
    if "num_grasps" in handle.attrs:
        found.append("/")
    handle.visititems(
        lambda name, obj: (
            found.append(name)
            if hasattr(obj, "attrs") and "num_grasps" in obj.attrs and hasattr(obj, "keys")
            else None
        )
    )
    return found


def read_dexnet_grasps(path: str | os.PathLike[str], group: str | None = None) -> DexNetGraspSet:
    """The grasps of the grasps group ``group`` of a Dex-Net HDF5 file, in ``grasp_<i>`` order.

    ``group`` defaults to the file's one group with a ``num_grasps`` attribute (a database of
    several objects or grippers must name it).

    Like Dex-Net's ``Hdf5ObjectFactory.grasps``, grasps ``0 .. num_grasps - 1`` are read and a
    missing ``grasp_<i>`` is skipped.

    Raises
    ------
    InvalidGraspError
        If the file is not HDF5, ``group`` or its ``num_grasps`` is missing, or a grasp lacks an
        attribute or has a configuration of the wrong size (the key named).
    MissingDependencyError
        If h5py is not installed.
    """
    if group is not None and (not isinstance(group, str) or not group):
        raise InvalidGraspError(f"group must be a group's path, got {bounded_repr(group)}")
    h5py = optional_import("h5py", "reading Dex-Net databases")
    p = input_file(path, "Dex-Net database")
    try:
        handle = h5py.File(p, "r")
    except OSError as exc:
        raise InvalidGraspError(f"{p}: not an HDF5 file ({exc})") from None
    with handle:
        if group is None:
            groups = grasp_groups(handle)
            if len(groups) != 1:
                raise InvalidGraspError(
                    f"{p}: {'no group' if not groups else f'{len(groups)} groups'} with "
                    f"'num_grasps'{': ' + ', '.join(map(repr, groups[:5])) if groups else ''}; "
                    "name the grasps group"
                )
            group = groups[0]
        if group not in handle:
            raise InvalidGraspError(f"{p}: no group {group!r}")
        data = handle[group]
        if "num_grasps" not in data.attrs:
            raise InvalidGraspError(f"{p}: {group!r} has no attribute 'num_grasps'")
        ids, configurations, frames, metrics = [], [], [], []
        count = _whole(data.attrs["num_grasps"], f"{p}: {group!r} attribute 'num_grasps'")
        for i in range(count):
            key = f"grasp_{i}"
            if key not in data:
                continue
            attrs = data[key].attrs
            for name in ("id", "type", "configuration"):
                if name not in attrs:
                    raise InvalidGraspError(f"{p}: {group}/{key} has no attribute {name!r}")
            if _decoded(attrs["type"]) != GRASP_TYPE:
                continue  # (Dex-Net reads back parallel-jaw grasps only)
            try:
                config = np.asarray(attrs["configuration"], dtype=float).ravel()
            except (TypeError, ValueError):
                raise InvalidGraspError(
                    f"{p}: {group}/{key} configuration must be numbers"
                ) from None
            if config.size not in CONFIGURATION_SIZES:
                raise InvalidGraspError(
                    f"{p}: {group}/{key} configuration must have 9 or 10 floats, got {config.size}"
                )
            ids.append(_whole(_decoded(attrs["id"]), f"{p}: {group}/{key} attribute 'id'"))
            configurations.append(np.concatenate([config, np.zeros(10 - config.size)]))
            frames.append(str(_decoded(attrs.get("frame", "object"))))
            found = data[key]["metrics"].attrs if "metrics" in data[key] else {}
            metrics.append({str(k): _decoded(v) for k, v in found.items()})
    try:
        return DexNetGraspSet(
            np.array(ids, dtype=np.int64), np.array(configurations).reshape(-1, 10), frames, metrics
        )
    except InvalidGraspError as exc:
        raise InvalidGraspError(f"{p}: {exc}") from None


def write_dexnet_grasps(
    grasps: DexNetGraspSet, path: str | os.PathLike[str], group: str = "grasps"
) -> Path:
    """Write ``grasps`` as a Dex-Net grasps group ``group`` of a new HDF5 file."""
    if not isinstance(grasps, DexNetGraspSet):
        raise InvalidGraspError(f"grasps must be a DexNetGraspSet, got {type(grasps).__name__}")
    if not isinstance(group, str) or not group.strip("/"):
        raise InvalidGraspError(f"group must be a group's path, got {bounded_repr(group)}")
    h5py = optional_import("h5py", "writing Dex-Net databases")
    p = check_writable(path)
    try:
        with h5py.File(p, "w") as handle:
            data = handle.require_group(group)
            data.attrs["num_grasps"] = int(grasps.ids.max()) + 1 if len(grasps.ids) else 0
            for k, grasp_id in enumerate(grasps.ids):
                entry = data.create_group(f"grasp_{int(grasp_id)}")
                entry.attrs["id"] = int(grasp_id)
                entry.attrs["type"] = GRASP_TYPE
                entry.attrs["configuration"] = grasps.configurations[k]
                entry.attrs["frame"] = grasps.frames[k]
                metrics = entry.create_group("metrics")
                for name, value in grasps.metrics[k].items():
                    metrics.attrs[name] = value
    except (OSError, TypeError, ValueError) as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc})") from None
    return p


__all__ = [
    "GRASP_TYPE",
    "DexNetGraspSet",
    "grasp_groups",
    "read_dexnet_grasps",
    "write_dexnet_grasps",
]
