r"""Validate Q values that hull-based tools reported, and say truly why they differ.

A *validation table* holds grasps with the quality another tool computed for them (JSON, CSV or
Parquet: :mod:`._tables`; the schema and the tools' field names: :mod:`._fields`). For each row a
convention preset (:mod:`graspopt.research.conventions`) builds the tool's own wrench set,
graspopt's exact method gives its Q, and the report (:mod:`._report`) says ``match``, or
``explained`` with a stable ``cause`` id (:mod:`._causes`) — a rule of the tool, its documented
inaccuracy, or a convention the table did not state (:mod:`._hypotheses`, tried only then) —,
``unexplained``, ``unreadable`` (that row only) or ``error``; with an independent hull of the
tool's wrench list as a second opinion (:mod:`._crosscheck`).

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

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
