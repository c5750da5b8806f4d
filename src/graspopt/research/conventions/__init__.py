r"""Other tools' conventions, modelled so that graspopt reproduces their wrench sets and numbers.

Hull-based tools compute the same measure as graspopt, :math:`Q = \min_{\|u\|=1} h_W(u)`, on
wrench sets they build with their own choices: the friction pyramid's orientation about the
normal, its edges, how torques are scaled and about which point, cosine weights, extra torsion
wrenches; and around Q they have rules of their own (−1 or 0 without force closure, a slip
check, a distance reported as Q). Each preset models one tool from its source code and is
checked element by element against the tool's own wrenches:

============  =================================================================================
preset        module
============  =================================================================================
``graspopt``  :mod:`~.native`: graspopt's own :class:`~graspopt.Grasp` fields; 0 without closure
``graspit``   :mod:`~.graspit`: GraspIt!'s ``QualEpsilon`` (L1 and L∞)
``dexnet``    :mod:`~.dexnet`: Dex-Net's ``ferrari_canny_L1``
============  =================================================================================

:func:`build` turns a grasp description (the fields of a validation-table row) into a
:class:`ToolGrasp`: graspopt's grasp and force set — ``graspopt.quality`` on them is the Q of the
tool's wrench set — and the tool's own wrench list, in the tool's order.
``preset.tool_number(tool, result)`` is what the tool reports.

Examples
--------
>>> import graspopt
>>> tool = build([[0.03, 0, 0], [-0.03, 0, 0.01], [0, 0.03, -0.01], [0, -0.03, 0]],
...              [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], 0.8,
...              convention="dexnet", torque_scaling=20.0, center=[0, 0, 0])
>>> grasp, force_set = tool
>>> tool.wrenches.shape, grasp.lam
((32, 6), 400.0)
>>> result = graspopt.quality(grasp, force_set)
>>> get_convention("dexnet").tool_number(tool, result).value == result.value
True
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...errors import InvalidGraspError
from .closing import COSINE_ZERO, ScaledL1, cosine_factors, cosine_force_set, slipping_contacts
from .dexnet import DEXNET, DexNetConvention
from .frames import FRAME_RULES, dexnet_tangents, frame_tangents, graspit_tangents
from .graspit import GRASPIT, GraspItConvention
from .native import NATIVE, NativeConvention
from .point_sets import affine_dimension, outside_distance
from .preset import (
    ATOL,
    MATCH,
    RTOL,
    Cause,
    Convention,
    Fit,
    GraspSpec,
    Tolerance,
    ToolGrasp,
    ToolNumber,
)
from .torque import (
    TORQUE_CONVENTIONS,
    dexnet_torque_scaling,
    max_radius,
    surface_centroid,
    torque_lambda,
)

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
    """The resolved :class:`GraspSpec` of a grasp description (``convention``: the preset; by
    default the one of the ``source`` field, else ``graspopt``)."""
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
    points, normals : array_like, shape (n, 3) (or (n, 2) for ``graspopt``)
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
    return out


__all__ = [
    "ATOL",
    "CONVENTIONS",
    "COSINE_ZERO",
    "DEXNET",
    "FRAME_RULES",
    "GRASPIT",
    "MATCH",
    "NATIVE",
    "RTOL",
    "SOURCE_ALIASES",
    "TORQUE_CONVENTIONS",
    "Cause",
    "Convention",
    "DexNetConvention",
    "Fit",
    "GraspItConvention",
    "GraspSpec",
    "NativeConvention",
    "ScaledL1",
    "Tolerance",
    "ToolGrasp",
    "ToolNumber",
    "affine_dimension",
    "all_causes",
    "build",
    "cosine_factors",
    "cosine_force_set",
    "dexnet_tangents",
    "dexnet_torque_scaling",
    "frame_tangents",
    "get_convention",
    "graspit_tangents",
    "max_radius",
    "outside_distance",
    "preset_name",
    "resolve_spec",
    "slipping_contacts",
    "surface_centroid",
    "torque_lambda",
]
