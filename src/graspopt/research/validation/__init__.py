r"""Validate Q values that hull-based tools reported, and say truly why they differ.

A *validation table* holds grasps with the quality another tool computed for them (JSON, CSV or
Parquet: :mod:`.tables`; the schema and the tools' field names: :mod:`.fields`). For each row a
convention preset (:mod:`graspopt.research.conventions`) builds the tool's own wrench set,
graspopt's exact method gives its Q, and the report (:mod:`.report`) says ``match``, or
``explained`` with a stable ``cause`` id (:mod:`.causes`) — a rule of the tool, its documented
inaccuracy, or a convention the table did not state (:mod:`.hypotheses`, tried only then) —,
``unexplained``, ``unreadable`` (that row only) or ``error``; with an independent hull of the
tool's wrench list as a second opinion (:mod:`.crosscheck`).

Examples
--------
>>> from graspopt.research.validation import validate
>>> rows = [{"id": "g", "source": "graspit", "points": [[1, 0, 0], [-1, 0, 0]],
...          "normals": [[-1, 0, 0], [1, 0, 0]], "mu": 0.5, "center": [0, 0, 0],
...          "max_radius": 1.0, "reported_q": -1}]
>>> v = validate(rows)[0]
>>> v.status, v.cause
('explained', 'graspit_flat_hull')
"""

from __future__ import annotations

from .causes import CAUSES
from .crosscheck import SECOND_OPINION_POINTS, hull_opinion
from .fields import ALIASES, FIELDS
from .hypotheses import EDGE_CANDIDATES, explain_by_hypotheses
from .report import (
    COLUMNS,
    STATUSES,
    Validation,
    counts,
    format_report,
    to_frame,
    validate,
    validate_record,
    write_report,
)
from .tables import Record, read_table, write_table

__all__ = [
    "ALIASES",
    "CAUSES",
    "COLUMNS",
    "EDGE_CANDIDATES",
    "FIELDS",
    "SECOND_OPINION_POINTS",
    "STATUSES",
    "Record",
    "Validation",
    "counts",
    "explain_by_hypotheses",
    "format_report",
    "hull_opinion",
    "read_table",
    "to_frame",
    "validate",
    "validate_record",
    "write_report",
    "write_table",
]
