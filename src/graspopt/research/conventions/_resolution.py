"""Reading a grasp description's fields for a preset: checked values, defaults that never override.

Every preset resolves its fields through a :class:`FieldReader`: ``reader.get(name, default)``
returns the stated value when the description has one and the preset's default otherwise,
remembering which fields were filled, so a report can say what the preset supplied. Bad values
raise :class:`~graspopt.InvalidGraspError` naming the field.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ...core._arrays import FloatArray
from ...errors import InvalidGraspError

NORM_ALIASES = {
    "l1": "l1",
    "l1 norm": "l1",
    "l_1": "l1",
    "linf": "linf",
    "inf": "linf",
    "l_inf": "linf",
    "linfinity": "linf",
    "linfinity norm": "linf",
    "l-infinity": "linf",
}
"""Spellings of the two norms (GraspIt!'s GWS types "L1 Norm" and "LInfinity Norm" included)."""

DIRECTION_ALIASES = {"in": "in", "inward": "in", "out": "out", "outward": "out"}


class FieldReader:
    """Stated fields, and the defaults a preset fills in (see the module docstring)."""

    def __init__(self, fields: Mapping[str, Any]) -> None:
        self.fields = {k: v for k, v in fields.items() if v is not None}
        self.filled: list[str] = []

    def has(self, name: str) -> bool:
        return name in self.fields

    def get(self, name: str, default: Any = None, *, note: bool = True) -> Any:
        """The stated value, else ``default``.

        The default is recorded as filled when it is not ``None`` and ``note``: a tool's choice,
        not a neutral default such as hard contacts.
        """
        if name in self.fields:
            return self.fields[name]
        if default is not None and note:
            self.filled.append(name)
        return default

    def fill(self, name: str) -> None:
        """Record that the preset derived ``name`` (e.g. maxRadius from the vertices)."""
        self.filled.append(name)

    def require(self, name: str, why: str) -> Any:
        if name not in self.fields:
            raise InvalidGraspError(f"missing field {name!r}: {why}")
        return self.fields[name]


def float_array(value: Any, name: str, *, ndim: int | None = None) -> FloatArray:
    """A finite float array from ``value``, with the expected number of dimensions."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidGraspError(f"{name}: not numeric: {value!r}") from exc
    if ndim is not None and arr.ndim != ndim:
        raise InvalidGraspError(f"{name}: expected {ndim}-D data, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidGraspError(f"{name}: contains NaN or inf")
    return arr


def number(value: Any, name: str, *, positive: bool = False) -> float:
    arr = float_array(value, name)
    if arr.size != 1:
        raise InvalidGraspError(f"{name}: expected one number, got {arr.tolist()}")
    x = float(arr.reshape(-1)[0])
    if positive and not x > 0:
        raise InvalidGraspError(f"{name}: must be > 0, got {x}")
    return x


def integer(value: Any, name: str, *, minimum: int = 1) -> int:
    x = number(value, name)
    if x != int(x) or x < minimum:
        raise InvalidGraspError(f"{name}: an integer >= {minimum}, got {value!r}")
    return int(x)


def flag(value: Any, name: str) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, float)) and value in (0, 1):
        return bool(value)
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "on"):
        return True
    if text in ("0", "false", "no", "off"):
        return False
    raise InvalidGraspError(f"{name}: expected true or false, got {value!r}")


def option(
    value: Any, name: str, valid: Sequence[str], aliases: Mapping[str, str] | None = None
) -> str:
    text = str(value).strip().lower()
    if aliases is not None:
        text = aliases.get(text, aliases.get(text.replace(" ", ""), text))
    if text not in valid:
        raise InvalidGraspError(f"{name}: one of {', '.join(map(repr, valid))}, got {value!r}")
    return text


def per_contact(value: Any, n: int, name: str) -> FloatArray:
    """A number or one number per contact, as an (n,) array of finite values >= 0."""
    arr = float_array(value, name).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,):
        raise InvalidGraspError(f"{name}: one value or one per contact ({n}), got {arr.size}")
    if np.any(arr < 0):
        raise InvalidGraspError(f"{name}: must be >= 0, got {arr.tolist()}")
    return arr


def contact_rows(value: Any, n: int, dim: int, name: str) -> FloatArray:
    """An (n, dim) array of per-contact vectors (closing directions, tangents)."""
    arr = float_array(value, name, ndim=2)
    if arr.shape != (n, dim):
        raise InvalidGraspError(f"{name}: shape ({n}, {dim}), one row per contact; got {arr.shape}")
    return arr


def contact_arrays(reader: FieldReader, normals_point: str) -> tuple[FloatArray, FloatArray]:
    """Contact points and *inward* normals, flipping ``normals_point: out``.

    ``normals_point`` defaults to the preset's.
    """
    points = float_array(reader.require("points", "the contact points"), "points", ndim=2)
    normals = float_array(reader.require("normals", "the contact normals"), "normals", ndim=2)
    if points.shape != normals.shape:
        raise InvalidGraspError(
            f"points {points.shape} and normals {normals.shape} differ in shape"
        )
    if points.shape[0] == 0 or points.shape[1] not in (2, 3):
        raise InvalidGraspError(f"points must have shape (n, 2) or (n, 3), got {points.shape}")
    if np.any(np.linalg.norm(normals, axis=1) == 0):
        raise InvalidGraspError("a contact normal has zero length")
    direction = option(
        reader.get("normals_point", normals_point),
        "normals_point",
        ("in", "out"),
        DIRECTION_ALIASES,
    )
    return points, (-normals if direction == "out" else normals)


def faces_of(value: Any, name: str = "faces") -> tuple[tuple[int, ...], ...]:
    """Mesh faces as tuples of vertex indices (triangles or larger polygons)."""
    try:
        faces = tuple(tuple(int(i) for i in face) for face in value)
    except (TypeError, ValueError) as exc:
        raise InvalidGraspError(f"{name}: a list of vertex-index lists, got {value!r}") from exc
    if not faces:
        raise InvalidGraspError(f"{name}: the mesh has no faces")
    return faces


__all__ = [
    "DIRECTION_ALIASES",
    "NORM_ALIASES",
    "FieldReader",
    "contact_arrays",
    "contact_rows",
    "faces_of",
    "flag",
    "float_array",
    "integer",
    "number",
    "option",
    "per_contact",
]
