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
``graspopt.sim``       simulated grasp trials in MuJoCo (does the label predict the outcome?)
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
from typing import Any

import lazy_loader

__version__ = "0.1.0"

_stub_attribute, _, _names = lazy_loader.attach_stub(__name__, __file__)
__all__ = [*_names, "__version__"]
"""The top level's names (``__init__.pyi`` lists where each lives; each module is imported on
first use, so ``import graspopt`` costs little more than the interpreter)."""

SUBPACKAGES = (
    "cli",
    "core",
    "examples",
    "io",
    "mesh",
    "methods",
    "parallel",
    "planning",
    "plot",
    "programs",
    "research",
    "sim",
    "solvers",
)
"""Reachable as attributes (``graspopt.plot.figure1``), imported on first use."""


def __getattr__(name: str) -> Any:
    if name in SUBPACKAGES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _names:
        return _stub_attribute(name)
    raise AttributeError(f"module 'graspopt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*__all__, *SUBPACKAGES])
