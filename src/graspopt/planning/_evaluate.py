"""The one place where the planner evaluates grasp quality.

``method=None`` means :data:`graspopt.methods.DEFAULT_METHOD` *looked up at call time*, so the
planner follows the library's default as it changes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .. import methods
from ..core._forcesets import ForceSet
from ..core._grasp import Grasp
from ..methods._result import QualityResult


def resolve_method(method: str | None) -> str:
    """``method``, or the library's current default method when it is ``None``."""
    return methods.DEFAULT_METHOD if method is None else method


def evaluate_grasps(
    grasps: Sequence[Grasp], norm: str | ForceSet, method: str, **options: Any
) -> list[QualityResult]:
    """Quality of each grasp, in order: one batch (the single call site of the quality methods)."""
    return list(methods.quality_many(grasps, norm, method=method, **options))


__all__ = ["evaluate_grasps", "resolve_method"]
