"""graspopt: grasp quality by linear and conic programming (Ferrari & Canny, "Planning Optimal Grasps").

The top level holds the names a user needs; everything else lives in its subpackage:

=====================  ===========================================================================
``graspopt.core``      the model: contacts, :class:`Grasp`, wrenches, force sets, support functions
``graspopt.solvers``   one module per solver backend, behind :func:`available_solvers`
``graspopt.programs``  LQ, support, force-closure and resist programs
``graspopt.io``        grasp files (JSON, CSV, Parquet)
``graspopt.methods``   :func:`quality`, :func:`quality_many` and the exact, hull and sampled methods
``graspopt.planning``  the paper's §5 planner for polygons
``graspopt.research``  other tools' conventions, validation of their numbers, solver studies
``graspopt.plot``      the paper's figures
``graspopt.cli``       the ``graspopt`` command
=====================  ===========================================================================

>>> import graspopt
>>> g = graspopt.Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
>>> graspopt.quality(g, "l1", method="hull").force_closure
True
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any

from .core.contacts import Contact, edge_contact, face_contact
from .core.forcesets import L1, ForceSet, LInf, Polyhedral, Weighted
from .core.grasp import Grasp, torque_weight
from .core.wrench import wrench_from
from .errors import (
    GraspOptError,
    InvalidGeometryError,
    InvalidGraspError,
    MissingDependencyError,
    ParallelError,
    ProblemTooLargeError,
    SolverError,
    SolverNotFoundError,
)
from .methods import QualityBatch, QualityResult, force_closure, quality, quality_many
from .planning import Plan, ThreeJawGripper, TwoJawGripper, plan
from .programs import ResistResult, resist
from .solvers import available_solvers

__version__ = "0.1.0"

__all__ = [
    "L1",
    "Contact",
    "ForceSet",
    "Grasp",
    "GraspOptError",
    "InvalidGeometryError",
    "InvalidGraspError",
    "LInf",
    "MissingDependencyError",
    "ParallelError",
    "Plan",
    "Polyhedral",
    "ProblemTooLargeError",
    "QualityBatch",
    "QualityResult",
    "ResistResult",
    "SolverError",
    "SolverNotFoundError",
    "ThreeJawGripper",
    "TwoJawGripper",
    "Weighted",
    "__version__",
    "available_solvers",
    "edge_contact",
    "face_contact",
    "force_closure",
    "plan",
    "quality",
    "quality_many",
    "resist",
    "torque_weight",
    "wrench_from",
]

SUBPACKAGES = (
    "cli",
    "core",
    "examples",
    "io",
    "methods",
    "optional",
    "parallel",
    "planning",
    "plot",
    "programs",
    "research",
    "solvers",
)
"""Reachable as attributes (``graspopt.plot.figure1``), imported on first use."""

MODULE_ALIASES = {
    "conventions": "graspopt.conventions",
    "study": "graspopt.study",
    "validate": "graspopt.research.validation",
}
"""Old top-level modules, which moved to ``graspopt.research`` (``graspopt.conventions`` and
``graspopt.study`` are still importable modules; ``graspopt.validate`` is an attribute only, since
its function ``validate`` must not share its module's name)."""

MOVED = {
    "CONVENTIONS": "graspopt.research.conventions",
    "Convention": "graspopt.research.conventions",
    "DEFAULT_METHOD": "graspopt.methods",
    "METHODS": "graspopt.methods",
    "HULL_POINT_LIMIT": "graspopt.methods",
    "DirectionProgram": "graspopt.programs",
    "DirectionResult": "graspopt.programs",
    "SupportProgram": "graspopt.programs",
    "local_quality": "graspopt.programs",
    "SupportOracle": "graspopt.core",
    "support": "graspopt.core",
    "as_force_set": "graspopt.core",
    "characteristic_length": "graspopt.core",
    "contact_wrench_basis": "graspopt.core",
    "grasp_matrix": "graspopt.core",
    "primitive_wrenches": "graspopt.core",
    "tangent_basis": "graspopt.core",
    "parallel_map": "graspopt.parallel",
    "Suite": "graspopt.research.study",
    "run_study": "graspopt.research.study",
    "suite": "graspopt.research.study",
    "summarize": "graspopt.research.study",
}
"""Names the top level exported before 0.2, and where they live now (a DeprecationWarning says so)."""


def __getattr__(name: str) -> Any:
    if name in SUBPACKAGES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in MODULE_ALIASES:
        return importlib.import_module(MODULE_ALIASES[name])
    if name in MOVED:
        warnings.warn(
            f"graspopt.{name} moved to {MOVED[name]}.{name}; the top-level name will go away",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(MOVED[name]), name)
    raise AttributeError(f"module 'graspopt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*__all__, *SUBPACKAGES])
