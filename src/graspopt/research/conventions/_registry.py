"""The presets by name, and the one-call ``build`` of a tool's wrench set.

The registry says which :class:`~._preset.Convention` a tool's name or a row's ``source`` means.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...errors import InvalidGraspError
from ._dexnet import DEXNET
from ._graspit import GRASPIT
from ._graspnet import CAUSES as GRASPNET_CAUSES
from ._native import NATIVE
from ._preset import Cause, Convention, GraspSpec, ToolGrasp

CONVENTIONS: dict[str, Convention] = {"graspopt": NATIVE, "graspit": GRASPIT, "dexnet": DEXNET}
"""The presets by name."""

SOURCE_ALIASES = {
    "graspopt": "graspopt",
    "graspit": "graspit",
    "graspit!": "graspit",
    "dexnet": "dexnet",
    "dex-net": "dexnet",
    "dex_net": "dexnet",
}
"""Spellings of the tools' names in a row's ``source``."""


def preset_name(source: str | None) -> str | None:
    """The preset of a ``source`` name, or ``None`` for a tool without one."""
    if source is None:
        return None
    return SOURCE_ALIASES.get(str(source).strip().lower())


def get_convention(name: str | Convention) -> Convention:
    """A preset by name (``"graspopt"``, ``"graspit"``, ``"dexnet"``, or a spelling of them).

    Examples
    --------
    >>> get_convention("Dex-Net").name
    'dexnet'
    """
    if isinstance(name, Convention):
        return name
    key = preset_name(name)
    if key is None:
        raise InvalidGraspError(
            f"unknown convention {name!r}; choose one of {', '.join(map(repr, CONVENTIONS))}"
        )
    return CONVENTIONS[key]


def resolve_spec(
    fields: Mapping[str, Any], convention: str | Convention | None = None
) -> GraspSpec:
    """The resolved :class:`GraspSpec` of a grasp description.

    ``convention`` is the preset; by default the one of the ``source`` field, else ``graspopt``.
    """
    preset = get_convention(convention or preset_name(fields.get("source")) or "graspopt")
    return preset.resolve(fields)


def build(
    points: Any,
    normals: Any,
    mu: Any = None,
    *,
    convention: str | Convention = "graspopt",
    **fields: Any,
) -> ToolGrasp:
    """A tool's wrench set in graspopt's terms: ``grasp, force_set = build(...)``.

    Parameters
    ----------
    points, normals : array_like, shape (n, 3) (or (n, 2) for ``graspopt`` and ``graspit``)
        Contacts, and their normals as the tool stores them (``normals_point`` defaults to the
        tool's: ``out`` for Dex-Net, ``in`` otherwise).
    mu : float or array_like
    convention : str or Convention
    **fields
        Any field of the validation-table schema (:mod:`graspopt.research.validation`):
        ``norm``, ``edges``, ``center``, ``torque_scaling``, ``max_radius``, ``vertices``,
        ``faces``, ``approach``, ``tangent``, ``soft_fingers``, ``finger_radius``, ... A preset
        fills what is missing from the tool's defaults and never overrides a stated field.
    """
    preset = get_convention(convention)
    description = {"points": points, "normals": normals, **fields}
    if mu is not None:
        description["mu"] = mu
    return preset.build(preset.resolve(description))


def all_causes() -> dict[str, Cause]:
    """Every tool and generic cause the presets define, by id."""
    out: dict[str, Cause] = {}
    for preset in CONVENTIONS.values():
        out.update({c.id: c for c in preset.causes})
    out.update({c.id: c for c in GRASPNET_CAUSES})  # (GraspNet's score: not a wrench set)
    return out
