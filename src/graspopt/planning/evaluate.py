"""The one place where the planner evaluates grasp quality.

``method=None`` means :data:`graspopt.quality.DEFAULT_METHOD` *looked up at call time*, so the
planner follows the library's default as it changes. The module is imported by name because
the package ``graspopt`` re-exports the function :func:`graspopt.quality` under the same name as
the subpackage.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from ..forcesets import ForceSet
from ..grasp import Grasp
from ..results import QualityResult


def quality_module() -> ModuleType:
    """The :mod:`graspopt.quality` subpackage (not the function of the same name)."""
    return importlib.import_module("graspopt.quality")


def resolve_method(method: str | None) -> str:
    """``method``, or the library's current default method when it is ``None``."""
    return str(quality_module().DEFAULT_METHOD) if method is None else method


def evaluate(
    grasps: Sequence[Grasp], norm: str | ForceSet, method: str, **options: Any
) -> list[QualityResult]:
    """Quality of each grasp, in order (the single call site of the quality methods)."""
    module = quality_module()
    return [module.quality(g, norm, method=method, **options) for g in grasps]


__all__ = ["evaluate", "quality_module", "resolve_method"]
