"""NVIDIA's ``isaac_grasp`` files (YAML, format version 1.0): read and written key by key.

As Isaac ROS and Isaac Sim's grasp editor define them::

    format: isaac_grasp
    format_version: 1.0
    object_frame: /World/mug          # (for human readers)
    gripper_frame: /World/panda_hand
    grasps:
      grasp_0:
        confidence: 1.0
        position: [x, y, z]           # the gripper frame's origin in the object frame
        orientation: {w: w, xyz: [x, y, z]}   # its rotation, a unit quaternion
        cspace_position: {panda_finger_joint1: 0.00943}
        pregrasp_cspace_position: {panda_finger_joint1: 0.04}

Top-level keys other than these are kept in :attr:`IsaacGrasps.extra`. Needs PyYAML
(``pip install "graspopt[datasets]"``).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import bounded_repr, numeric_array
from ..errors import InvalidGraspError
from ._paths import check_writable, input_file, read_bytes
from ._text import decode_text

FORMAT = "isaac_grasp"
FORMAT_VERSION = 1.0


@dataclass(frozen=True, eq=False)
class IsaacGrasps:
    """The grasps of one ``isaac_grasp`` file, in file order.

    Attributes
    ----------
    names : list of str
        The grasps' names (the keys of ``grasps``).
    confidence : ndarray, shape (n,)
        Each grasp's ``confidence`` (1 where the file has none).
    positions : ndarray, shape (n, 3)
        The gripper frame's origin in the object frame.
    quaternions : ndarray, shape (n, 4)
        Its rotation ``(w, x, y, z)``, unit.
    cspace : list of dict
        ``cspace_position`` of each grasp (joint name to value).
    pregrasp : list of dict
        ``pregrasp_cspace_position`` of each grasp.
    object_frame, gripper_frame : str
        The frames the file names (for human readers).
    extra : dict
        The other top-level keys.
    """

    names: list[str]
    confidence: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray
    cspace: list[dict[str, float]]
    pregrasp: list[dict[str, float]]
    object_frame: str = ""
    gripper_frame: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.names) if isinstance(self.names, (list, tuple)) else -1
        if n < 0 or not all(isinstance(v, str) for v in self.names):
            raise InvalidGraspError("names must be a list of text")
        shapes = {"confidence": (n,), "positions": (n, 3), "quaternions": (n, 4)}
        for name, shape in shapes.items():
            value = numeric_array(getattr(self, name), name)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise InvalidGraspError(f"{name} must be {shape} finite numbers")
            object.__setattr__(self, name, value)
        for name in ("cspace", "pregrasp"):
            value = getattr(self, name)
            if not isinstance(value, (list, tuple)) or len(value) != n:
                raise InvalidGraspError(f"{name} must be a list of {n} joint mappings")
            for entry in value:
                _joints(entry, name)
        for name in ("object_frame", "gripper_frame"):
            if not isinstance(getattr(self, name), str):
                raise InvalidGraspError(f"{name} must be text")
        if not isinstance(self.extra, dict):
            raise InvalidGraspError("extra must be a dict")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidGraspError(f"{where} must be a finite number, got {bounded_repr(value)}")
    return float(value)


def _vector(value: Any, size: int, where: str) -> list[float]:
    if not isinstance(value, list) or len(value) != size:
        raise InvalidGraspError(
            f"{where} must be a list of {size} numbers, got {bounded_repr(value)}"
        )
    return [_number(v, f"{where}[{k}]") for k, v in enumerate(value)]


def _joints(value: Any, where: str) -> dict[str, float]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InvalidGraspError(
            f"{where} must map joint names to numbers, got {bounded_repr(value)}"
        )
    return {str(k): _number(v, f"{where}.{k}") for k, v in value.items()}


def _grasp_entry(
    name: str, entry: Any, where: str
) -> tuple[float, list[float], list[float], Any, Any]:
    at = f"{where}: grasps.{name}"
    if not isinstance(entry, dict):
        raise InvalidGraspError(f"{at} must be a mapping")
    for key in ("position", "orientation"):
        if key not in entry:
            raise InvalidGraspError(f"{at}: missing key {key!r}")
    orientation = entry["orientation"]
    if not isinstance(orientation, dict) or "w" not in orientation or "xyz" not in orientation:
        raise InvalidGraspError(f"{at}.orientation must have keys 'w' and 'xyz'")
    q = [_number(orientation["w"], f"{at}.orientation.w")]
    q += _vector(orientation["xyz"], 3, f"{at}.orientation.xyz")
    norm = math.sqrt(sum(v * v for v in q))
    if abs(norm - 1) > 1e-3:
        raise InvalidGraspError(
            f"{at}.orientation must be a unit quaternion, its length is {norm:.6g}"
        )
    confidence = _number(entry.get("confidence", 1.0), f"{at}.confidence")
    position = _vector(entry["position"], 3, f"{at}.position")
    cspace = _joints(entry.get("cspace_position"), f"{at}.cspace_position")
    pregrasp = _joints(entry.get("pregrasp_cspace_position"), f"{at}.pregrasp_cspace_position")
    return confidence, position, q, cspace, pregrasp


def read_isaac_grasps(path: str | os.PathLike[str]) -> IsaacGrasps:
    """Read an ``isaac_grasp`` YAML file.

    Raises
    ------
    InvalidGraspError
        If the file is not YAML, not ``format: isaac_grasp`` version 1.0, or a grasp lacks a
        key or has a value of the wrong kind (the key named, e.g. ``grasps.grasp_0.position``).
    MissingDependencyError
        If PyYAML is not installed.
    """
    yaml = optional_import("yaml", "reading isaac_grasp files")
    p = input_file(path, "isaac_grasp file")
    text = decode_text(read_bytes(p), str(p))
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InvalidGraspError(f"{p}: not YAML ({exc})") from None
    if not isinstance(data, dict):
        raise InvalidGraspError(f"{p}: an isaac_grasp file is a YAML mapping")
    if data.get("format") != FORMAT:
        raise InvalidGraspError(
            f"{p}: 'format' must be {FORMAT!r}, got {bounded_repr(data.get('format'))}"
        )
    if data.get("format_version") != FORMAT_VERSION:
        raise InvalidGraspError(
            f"{p}: 'format_version' {bounded_repr(data.get('format_version'))} is not the {FORMAT_VERSION} read here"
        )
    grasps = data.get("grasps")
    if not isinstance(grasps, dict):
        raise InvalidGraspError(f"{p}: missing key 'grasps' (a mapping of named grasps)")
    rows = [_grasp_entry(str(name), entry, str(p)) for name, entry in grasps.items()]
    extra = {
        k: v
        for k, v in data.items()
        if k not in ("format", "format_version", "object_frame", "gripper_frame", "grasps")
    }
    return IsaacGrasps(
        names=[str(n) for n in grasps],
        confidence=np.array([r[0] for r in rows], dtype=float),
        positions=np.array([r[1] for r in rows], dtype=float).reshape(-1, 3),
        quaternions=np.array([r[2] for r in rows], dtype=float).reshape(-1, 4),
        cspace=[r[3] for r in rows],
        pregrasp=[r[4] for r in rows],
        object_frame=str(data.get("object_frame", "")),
        gripper_frame=str(data.get("gripper_frame", "")),
        extra=extra,
    )


def write_isaac_grasps(grasps: IsaacGrasps, path: str | os.PathLike[str]) -> Path:
    """Write ``grasps`` as an ``isaac_grasp`` YAML file (numbers with every digit: repr)."""
    if not isinstance(grasps, IsaacGrasps):
        raise InvalidGraspError(f"grasps must be IsaacGrasps, got {type(grasps).__name__}")
    yaml = optional_import("yaml", "writing isaac_grasp files")
    p = check_writable(path)
    entries = {}
    for k, name in enumerate(grasps.names):
        w, x, y, z = (float(v) for v in grasps.quaternions[k])
        entry: dict[str, Any] = {
            "confidence": float(grasps.confidence[k]),
            "position": [float(v) for v in grasps.positions[k]],
            "orientation": {"w": w, "xyz": [x, y, z]},
        }
        if grasps.cspace[k]:
            entry["cspace_position"] = dict(grasps.cspace[k])
        if grasps.pregrasp[k]:
            entry["pregrasp_cspace_position"] = dict(grasps.pregrasp[k])
        entries[name] = entry
    document = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "object_frame": grasps.object_frame,
        "gripper_frame": grasps.gripper_frame,
        **grasps.extra,
        "grasps": entries,
    }
    try:
        p.write_text(yaml.safe_dump(document, sort_keys=False), encoding="utf-8")
    except (OSError, yaml.YAMLError) as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc})") from None
    return p


__all__ = ["FORMAT", "FORMAT_VERSION", "IsaacGrasps", "read_isaac_grasps", "write_isaac_grasps"]
