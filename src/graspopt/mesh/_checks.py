"""Argument checks shared by the public functions of :mod:`graspopt.mesh`.

Each turns what a caller passed into the value the mesh code needs, or raises an
:class:`~graspopt.InvalidGraspError` (an :class:`~graspopt.InvalidGeometryError` for the arguments
of an object) that names the argument and says what was wrong, before any ray is cast or any
quality computed. They build on the checks every layer shares (:mod:`graspopt.core._arrays`).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np

from ..core._arrays import (
    FloatArray,
    bounded_repr,
    check_option,
    numeric_array,
    real_number,
    unit_rows,
    whole_number,
)
from ..core._grasp import MAX_FRICTION, ROTATION_ATOL
from ..errors import InvalidGeometryError, InvalidGraspError

MAX_ROWS = 10**7
"""The most grasps, rays or points one call takes (a larger array is a mistake, not a batch)."""

MAX_SEED = 2**63 - 1
"""Seeds are whole numbers in ``[0, MAX_SEED]`` (what :func:`numpy.random.default_rng` takes)."""

BATCH_OPTIONS = ("processes", "client", "chunksize", "progress", "solver", "time_limit", "kernel")
"""The keyword arguments the labelling functions pass on to :func:`graspopt.quality_many`: where
the batch runs, and the exact method's options that the labels do not set themselves."""


@contextlib.contextmanager
def geometry_errors() -> Iterator[None]:
    """Re-raise the argument errors of the block as :class:`~graspopt.InvalidGeometryError`."""
    try:
        yield
    except InvalidGraspError as exc:
        raise InvalidGeometryError(str(exc)) from None


def flag(value: object, name: str) -> bool:
    """``value`` if it is a bool (Python's or numpy's); otherwise an error naming ``name``."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidGraspError(f"{name} must be True or False, got {bounded_repr(value)}")
    return bool(value)


def friction(value: object, name: str = "mu") -> float:
    """A friction coefficient: a finite number in ``[0, MAX_FRICTION]``."""
    mu = real_number(value, name, minimum=0.0)
    if mu > MAX_FRICTION:
        raise InvalidGraspError(f"{name} must be at most MAX_FRICTION = {MAX_FRICTION:g}, got {mu}")
    return mu


def fraction(value: object, name: str) -> float:
    """A number in ``[0, 1]``."""
    number = real_number(value, name, minimum=0.0)
    if number > 1.0:
        raise InvalidGraspError(f"{name} must be a number in [0, 1], got {number}")
    return number


def seed_number(value: object, name: str = "seed") -> int:
    """A seed of :func:`numpy.random.default_rng`: a whole number in ``[0, MAX_SEED]``."""
    return whole_number(value, name, minimum=0, maximum=MAX_SEED)


def vector_rows(value: object, name: str, *, n: int | None = None) -> FloatArray:
    """Finite 3-vectors as an ``(n, 3)`` array (one 3-vector is one row).

    ``n``, when given, is the number of rows the caller needs.
    """
    arr = numeric_array(value, name, max_size=3 * MAX_ROWS)
    if arr.ndim == 1 and arr.shape[0] == 3:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InvalidGraspError(f"{name} must have shape (n, 3), got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise InvalidGraspError(f"{name} must have {n} rows, one per grasp, got {arr.shape[0]}")
    finite(arr, name)
    return arr


def finite(arr: np.ndarray, name: str) -> None:
    """An error naming the first row of ``arr`` with a NaN or an infinity, if there is one."""
    if arr.size == 0:
        return
    rows = arr.reshape(arr.shape[0], -1) if arr.ndim > 1 else arr.reshape(-1, 1)
    bad = np.flatnonzero(~np.all(np.isfinite(rows), axis=1))
    if bad.size:
        raise InvalidGraspError(
            f"{name} has {bad.size} row(s) with NaN or inf (row {bad[0]}: "
            f"{bounded_repr(rows[bad[0]].tolist())})"
        )


def direction_rows(value: object, name: str, *, n: int | None = None) -> FloatArray:
    """Finite, non-zero 3-vectors scaled to unit length, as an ``(n, 3)`` array.

    Each row is divided by its largest entry before its norm is taken
    (:func:`~graspopt.core._arrays.unit_rows`), so an axis of ``[1e200, 1e200, 0]`` is as good
    as ``[1, 1, 0]``; a row of unit length is kept as it is.
    """
    arr = vector_rows(value, name, n=n)
    units, length = unit_rows(arr)
    zero = np.flatnonzero(length == 0)
    if zero.size:
        raise InvalidGraspError(f"{name} row {zero[0]} has zero length: a direction is needed")
    return units


def rotation(value: object, name: str = "rotation") -> FloatArray:
    """A proper rotation matrix (3 x 3, orthonormal, determinant +1)."""
    rot = numeric_array(value, name, max_size=9)
    if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
        raise InvalidGraspError(f"{name} must be a finite 3x3 matrix, got shape {rot.shape}")
    if not np.allclose(rot.T @ rot, np.eye(3), rtol=0.0, atol=ROTATION_ATOL):
        raise InvalidGraspError(
            f"{name} must be orthonormal (R^T R = I): a rigid motion, not a scaling or a shear"
        )
    if np.linalg.det(rot) < 0:
        raise InvalidGraspError(f"{name} must be proper (det = +1), not a reflection")
    return rot


def rigid_motion(rotation_value: object, translation: object) -> tuple[FloatArray, FloatArray]:
    """``(R, t)`` of a rigid motion ``x -> R x + t`` (``translation=None``: no translation)."""
    rot = rotation(rotation_value)
    if translation is None:
        return rot, np.zeros(3)
    t = numeric_array(translation, "translation", max_size=3).reshape(-1)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise InvalidGraspError(
            f"translation must be a finite 3-vector, got {bounded_repr(t.tolist())}"
        )
    return rot, t


def frame_stack(value: object, name: str, n: int) -> FloatArray:
    """``n`` proper rotation matrices as an ``(n, 3, 3)`` array (the grasp frames)."""
    arr = numeric_array(value, name, max_size=9 * MAX_ROWS)
    if arr.shape != (n, 3, 3):
        raise InvalidGraspError(f"{name} must have shape ({n}, 3, 3), got {arr.shape}")
    finite(arr, name)
    gram = np.einsum("nji,njk->nik", arr, arr)
    bad = np.flatnonzero(
        ~np.all(np.abs(gram - np.eye(3)) <= ROTATION_ATOL, axis=(1, 2))
        | (np.linalg.det(arr) < 0 if n else np.zeros(0, dtype=bool))
    )
    if bad.size:
        raise InvalidGraspError(f"{name}[{bad[0]}] is not a proper rotation matrix")
    return arr


def instance(value: object, kind: type, name: str) -> Any:
    """``value`` if it is a ``kind``; otherwise an error naming ``name`` and what it got."""
    if not isinstance(value, kind):
        raise InvalidGraspError(
            f"{name} must be a {kind.__name__}, got {type(value).__name__} {bounded_repr(value)}"
        )
    return value


def optional_instance(value: object, kind: type, name: str) -> Any:
    """``value`` if it is ``None`` or a ``kind``."""
    return None if value is None else instance(value, kind, name)


def same_mesh(tool: Any, obj: Any, name: str) -> Any:
    """``tool`` (a ray caster or collision checker) if it was built on ``obj``'s mesh.

    One built on another mesh would answer for that mesh, silently: it is refused.
    """
    same = tool.vertices is obj.vertices or (
        tool.vertices.shape == obj.vertices.shape
        and tool.faces.shape == obj.faces.shape
        and np.array_equal(tool.faces, obj.faces)
        and np.array_equal(tool.vertices, obj.vertices)
    )
    if not same:
        raise InvalidGraspError(
            f"{name} was built on another mesh ({len(tool.faces)} faces) than the object's "
            f"({len(obj.faces)} faces): build it from obj.vertices and obj.faces"
        )
    return tool


def batch_options(batch: dict[str, Any]) -> dict[str, Any]:
    """The options a labelling call passes to :func:`graspopt.quality_many`, checked.

    They are :data:`BATCH_OPTIONS`; a solver must be installed, since the labels record a grasp
    whose evaluation fails instead of raising (a table of NaN would be the answer).
    """
    from ..methods.exact._step import KERNELS
    from ..parallel import check_scale_out, check_scheduler_address
    from ..solvers import get_backend

    clash = sorted({"tol", "max_iterations", "errors"} & batch.keys())
    if clash:
        raise InvalidGraspError(
            f"the labels set {', '.join(clash)} themselves (a capped grasp is computed again at "
            "10 * tol, a failing one recorded): leave it out"
        )
    unknown = sorted(set(batch) - set(BATCH_OPTIONS))
    if unknown:
        raise InvalidGraspError(
            f"unknown keyword argument(s) {', '.join(map(repr, unknown))}; the labels pass on "
            f"only {', '.join(BATCH_OPTIONS)} to the quality batch"
        )
    check_scale_out(batch.get("processes"), batch.get("chunksize"))
    if "progress" in batch:
        flag(batch["progress"], "progress")
    if isinstance(batch.get("client"), str):
        check_scheduler_address(batch["client"])
    if batch.get("solver") is not None:
        get_backend(batch["solver"])
    if "time_limit" in batch:
        real_number(batch["time_limit"], "time_limit", positive=True, finite=False)
    if batch.get("kernel") is not None:
        check_option("kernel", batch["kernel"], tuple(KERNELS))
    return batch


def opening_floor(min_opening: object, max_opening: float) -> float:
    """``min_opening`` checked: a length in ``[0, max_opening)`` (metres)."""
    narrow = real_number(min_opening, "min_opening", minimum=0.0)
    if narrow >= max_opening:
        raise InvalidGraspError(f"min_opening {narrow} must be below max_opening {max_opening}")
    return narrow


def contact_pairs(points: object, normals: object) -> tuple[FloatArray, FloatArray]:
    """The contact pairs of ``n`` two-finger grasps, checked.

    ``points`` and ``normals`` are ``(n, 2, 3)``, finite; the normals non-zero (returned of
    unit length); the distance between the two contacts of a grasp must be a float.
    """
    p = numeric_array(points, "points", max_size=6 * MAX_ROWS)
    if p.ndim != 3 or p.shape[1:] != (2, 3):
        raise InvalidGraspError(f"points must have shape (n, 2, 3), got {p.shape}")
    n = p.shape[0]
    nrm = numeric_array(normals, "normals", max_size=6 * MAX_ROWS)
    if nrm.shape != (n, 2, 3):
        raise InvalidGraspError(f"normals must have shape ({n}, 2, 3), got {nrm.shape}")
    finite(p, "points")
    with np.errstate(over="ignore", invalid="ignore"):
        finite(p[:, 1] - p[:, 0], "points (the distance between a grasp's two contacts)")
    return p, direction_rows(nrm.reshape(-1, 3), "normals").reshape(n, 2, 3)


def torsion_pairs(torsion: object, n: int) -> FloatArray:
    """The torsional friction coefficients ``(n, 2)`` of ``n`` contact pairs (finite, ``>= 0``)."""
    gam = numeric_array(torsion, "torsion", max_size=2 * MAX_ROWS)
    if gam.shape != (n, 2):
        raise InvalidGraspError(f"torsion must have shape ({n}, 2), got {gam.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(gam) & (gam >= 0), axis=1))
    if bad.size:
        raise InvalidGraspError(
            f"torsion must be finite and >= 0, got {gam[bad[0]].tolist()} (grasp {bad[0]})"
        )
    return gam


RTOL_RANGE = (1e-15, 0.5)
"""A bisection's relative bracket width lies in this range (a narrower one is below a double's
resolution: the bisection could never reach it)."""


def bisection_rtol(value: object) -> float:
    """The ``rtol`` of a μ* bisection: a number in :data:`RTOL_RANGE`."""
    rtol = real_number(value, "rtol", positive=True)
    low, high = RTOL_RANGE
    if not low <= rtol <= high:
        raise InvalidGraspError(f"rtol must be in [{low:g}, {high:g}], got {rtol:g}")
    return rtol


def grasp_sequence(grasps: object) -> list[Any]:
    """``grasps`` as a list of :class:`~graspopt.Grasp` (a sequence of them, not one grasp)."""
    from collections.abc import Sequence

    from ..core._grasp import Grasp

    if isinstance(grasps, (Grasp, str, bytes)) or not isinstance(grasps, Sequence):
        raise InvalidGraspError(
            f"grasps must be a sequence of Grasp, got {type(grasps).__name__} "
            f"{bounded_repr(grasps)}"
        )
    items = list(grasps)
    for k, g in enumerate(items):
        instance(g, Grasp, f"grasps[{k}]")
    return items
