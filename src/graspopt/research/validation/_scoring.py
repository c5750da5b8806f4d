"""Scoring rows that state a tool's conventions: each row's Q in the wrench set of its tool.

A grasp file in graspopt's own schema is scored as graspopt grasps (:mod:`graspopt.io`); a table
whose rows name a ``source`` or state a convention field (``torque_scaling``, ``max_radius``,
``approach``, ``frame``, ``soft_fingers``, ...) is scored through the rows' presets, so that
``graspopt quality`` on a GraspIt! or Dex-Net export gives the Q of that tool's wrench set.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ...errors import GraspOptError
from ...io import ROW_FIELDS
from ...methods._pipeline import failed_result
from ...methods._result import QualityResult
from ..conventions import get_convention, preset_name
from ._tables import Record


def convention_fields(record: Record) -> set[str]:
    """The fields of a row beyond graspopt's grasp-file schema (``reported_q`` aside)."""
    return set(record.fields) - set(ROW_FIELDS)


def needs_conventions(records: Sequence[Record]) -> bool:
    """Whether any row states a tool or a convention (or uses a tool's field names)."""
    return any(convention_fields(r) or r.aliases for r in records)


def score_records(
    records: Sequence[Record], norm: str, method: str = "exact", **options: Any
) -> list[tuple[str, QualityResult]]:
    """``(id, result)`` per row: the Q of the row's tool wrench set under ``norm``.

    A row that cannot be read or built gets an ``error`` result saying why.
    """
    out: list[tuple[str, QualityResult]] = []
    for record in records:
        if record.error is not None:
            out.append((record.id, failed_result(norm, method, record.error)))
            continue
        try:
            preset = get_convention(preset_name(record.source) or "graspopt")
            tool = preset.build(preset.resolve({**record.fields, "norm": norm}))
            out.append((record.id, tool.quality(method, **options)))
        except GraspOptError as exc:
            message = f"row {record.index} (id {record.id!r}): {exc}"
            out.append((record.id, failed_result(norm, method, message)))
    return out


__all__ = ["convention_fields", "needs_conventions", "score_records"]
