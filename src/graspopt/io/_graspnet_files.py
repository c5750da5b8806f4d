"""GraspNet-1Billion's files: ``GraspGroup`` arrays (``.npy``) and per-object labels (``NNN_labels.npz``).

graspnetAPI (``graspnetAPI/grasp.py``, ``graspnet.py``) stores

``GraspGroup`` (``GraspGroup.save_npy`` / ``from_npy``)
    an ``(n, 17)`` array, one grasp a row: score, width, height, depth, rotation (3×3, row-major),
    translation, object id; gripper frame x = approach, y = closing, z = height; the translation
    is the gripper frame's origin, ``depth`` in front of which the fingertips close;
``NNN_labels.npz`` (``loadGraspLabels``)
    ``points`` (N, 3) the object's sampled grasp points, ``offsets`` (N, V, A, D, 3) the in-plane
    angle, depth and width of each view, angle and depth, ``scores`` (N, V, A, D) GraspNet's score
    of each (its friction grid, −1 none), and in some releases ``collision`` (N, V, A, D).

The readers check shapes and finiteness and name the file and the key; the writers write what
the readers read, so a round trip is the identity.
"""

from __future__ import annotations

import io
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core._arrays import bounded_repr, numeric_array
from ..errors import InvalidGraspError
from ._paths import check_writable, input_file, read_bytes

GRASP_GROUP_FIELDS = 17
"""Floats per grasp of a ``GraspGroup`` array."""

LABEL_KEYS = ("points", "offsets", "scores")
"""The arrays every ``NNN_labels.npz`` holds (``collision`` is optional)."""


def _load(path: Path) -> Any:
    try:
        return np.load(io.BytesIO(read_bytes(path)), allow_pickle=False)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        raise InvalidGraspError(f"{path}: not a NumPy .npy / .npz file ({exc})") from None


def read_grasp_group(path: str | os.PathLike[str]) -> np.ndarray:
    """A ``GraspGroup`` array, shape (n, 17), in the dtype stored (float32 or float64).

    Raises
    ------
    InvalidGraspError
        If the file is not a ``.npy`` array of shape (n, 17) of finite floats (the message names
        the file, and the first row that is not finite).
    """
    p = input_file(path, "GraspGroup file")
    array = _load(p)
    if not isinstance(array, np.ndarray):
        raise InvalidGraspError(f"{p}: a GraspGroup file is one .npy array, not an .npz archive")
    return _grasp_rows(array, str(p))


def _grasp_rows(array: np.ndarray, where: str) -> np.ndarray:
    if array.dtype.kind != "f" or array.ndim != 2 or array.shape[1] != GRASP_GROUP_FIELDS:
        raise InvalidGraspError(
            f"{where}: a GraspGroup is an (n, {GRASP_GROUP_FIELDS}) float array, got shape "
            f"{array.shape} of {array.dtype}"
        )
    bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
    if bad.size:
        raise InvalidGraspError(f"{where}: grasp row {bad[0]} is not finite")
    return array


def write_grasp_group(array: Any, path: str | os.PathLike[str], *, dtype: Any = np.float32) -> Path:
    """Write ``array`` (n, 17) as a ``GraspGroup`` ``.npy`` file.

    It is float32 by default, as GraspNet's networks write them; ``dtype=np.float64`` keeps every
    digit.
    """
    try:
        kind = np.dtype(dtype)
    except (TypeError, ValueError, RecursionError):
        kind = None
    if kind not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise InvalidGraspError(f"dtype must be float32 or float64, got {bounded_repr(dtype)}")
    with np.errstate(over="ignore"):
        rows = _grasp_rows(numeric_array(array, "grasps").astype(kind), "grasps")
    p = check_writable(path)
    buffer = io.BytesIO()
    np.save(buffer, rows)
    try:
        p.write_bytes(buffer.getvalue())
    except OSError as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc.strerror or exc})") from None
    return p


@dataclass(frozen=True, eq=False)
class GraspLabels:
    """One object's GraspNet labels (see the module docstring for the shapes).

    Attributes
    ----------
    points : ndarray, shape (N, 3)
        The object's grasp points.
    offsets : ndarray, shape (N, V, A, D, 3)
        Angle (radians), depth and width (metres) of each label.
    scores : ndarray, shape (N, V, A, D)
        GraspNet's score of each label.
    collision : ndarray of bool, shape (N, V, A, D), or None
        Whether each label's gripper collides (where the file has it).
    """

    points: np.ndarray
    offsets: np.ndarray
    scores: np.ndarray
    collision: np.ndarray | None = None

    def __post_init__(self) -> None:
        _check_labels(self.points, self.offsets, self.scores, self.collision, "labels")


def _check_labels(
    points: np.ndarray, offsets: np.ndarray, scores: np.ndarray, collision: Any, where: str
) -> None:
    for key, value in (("points", points), ("offsets", offsets), ("scores", scores)):
        if not isinstance(value, np.ndarray) or value.dtype.kind not in "fiu":
            raise InvalidGraspError(f"{where}: {key!r} must be an array of numbers")
        if not np.all(np.isfinite(value)):
            raise InvalidGraspError(f"{where}: {key!r} holds NaN or inf")
    if points.ndim != 2 or points.shape[1] != 3:
        raise InvalidGraspError(f"{where}: 'points' must have shape (N, 3), got {points.shape}")
    n = points.shape[0]
    if offsets.ndim != 5 or offsets.shape[0] != n or offsets.shape[-1] != 3:
        raise InvalidGraspError(
            f"{where}: 'offsets' must have shape ({n}, V, A, D, 3), got {offsets.shape}"
        )
    if scores.shape != offsets.shape[:-1]:
        raise InvalidGraspError(
            f"{where}: 'scores' must have shape {offsets.shape[:-1]}, got {scores.shape}"
        )
    if collision is not None and (
        not isinstance(collision, np.ndarray) or collision.dtype.kind not in "biuf"
    ):
        raise InvalidGraspError(f"{where}: 'collision' must be an array of flags")
    if collision is not None and np.shape(collision) != scores.shape:
        raise InvalidGraspError(
            f"{where}: 'collision' must have shape {scores.shape}, got {np.shape(collision)}"
        )


def read_grasp_labels(path: str | os.PathLike[str]) -> GraspLabels:
    """An object's ``NNN_labels.npz`` (``points``, ``offsets``, ``scores``, optional ``collision``).

    Raises
    ------
    InvalidGraspError
        If the file is not an ``.npz`` archive, lacks a key (named), or an array has the wrong
        shape or is not finite.
    """
    p = input_file(path, "label file")
    archive = _load(p)
    if isinstance(archive, np.ndarray):
        raise InvalidGraspError(f"{p}: a label file is an .npz archive, not one array")
    with archive:
        missing = [k for k in LABEL_KEYS if k not in archive.files]
        if missing:
            raise InvalidGraspError(f"{p}: missing key(s) {', '.join(map(repr, missing))}")
        arrays = {k: archive[k] for k in archive.files if k in (*LABEL_KEYS, "collision")}
    collision = arrays.get("collision")
    _check_labels(arrays["points"], arrays["offsets"], arrays["scores"], collision, str(p))
    return GraspLabels(
        arrays["points"],
        arrays["offsets"],
        arrays["scores"],
        None if collision is None else collision.astype(bool),
    )


def write_grasp_labels(labels: GraspLabels, path: str | os.PathLike[str]) -> Path:
    """Write ``labels`` as an ``NNN_labels.npz`` archive (compressed, as GraspNet's are)."""
    if not isinstance(labels, GraspLabels):
        raise InvalidGraspError(f"labels must be GraspLabels, got {type(labels).__name__}")
    p = check_writable(path)
    arrays: dict[str, Any] = {
        "points": labels.points,
        "offsets": labels.offsets,
        "scores": labels.scores,
    }
    if labels.collision is not None:
        arrays["collision"] = labels.collision
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    try:
        p.write_bytes(buffer.getvalue())
    except OSError as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc.strerror or exc})") from None
    return p


__all__ = [
    "GRASP_GROUP_FIELDS",
    "LABEL_KEYS",
    "GraspLabels",
    "read_grasp_group",
    "read_grasp_labels",
    "write_grasp_group",
    "write_grasp_labels",
]
