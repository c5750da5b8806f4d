r"""Validate Q values that hull-based tools reported, and explain the mismatches.

A *validation table* holds grasps with the quality some other tool computed for them. For every
grasp, :func:`validate` computes graspopt's exact value under the conventions the row declares,
compares, and when they differ tries the usual culprits one at a time (then in pairs), keeping the
ones that reproduce the reported number:

* the torque scaling convention (raw torque, ÷ maxRadius, × torque_scaling, λ),
* the 0 missing from the L∞ sum (each finger pushing exactly 1 instead of at most 1),
* the number of friction-cone edges,
* cosine-weighted edges (Dex-Net) or not,
* the sign convention for a grasp that is not force closure (−1, 0 or a negative signed distance),
* the norm (Q1 and Q∞ swapped) and the torque reference point.

Table schema
------------
A JSON file holds a list of objects (or ``{"grasps": [...]}``); a CSV file one row per grasp, with
array-valued cells written as JSON (``"[[1, 0, 0], [-1, 0, 0]]"``) and empty cells for missing
values. Fields:

================  ========  ===============================================================
field             required  meaning
================  ========  ===============================================================
``reported_q``    yes       the Q the other tool gave
``points``        yes       contact points, (n, 2) or (n, 3)
``normals``       yes       contact normals, same shape
``mu``            yes       friction, a number or one per contact
``id``                      grasp name (default: the row number)
``source``                  the tool: ``graspit``, ``dexnet``, ``graspopt`` or any name; a
                            known tool sets the defaults of the convention fields below
``norm``                    ``l1`` (default) or ``linf``
``edges``                   friction-pyramid edges (default: the tool's, else 8)
``normals_point``           ``in`` (default) or ``out`` (Dex-Net stores outward normals)
``torque``                  ``lambda``, ``max_radius``, ``scaling`` or ``none`` (see
                            :mod:`graspopt.conventions`; default: the tool's, else
                            ``lambda`` if ``lam`` is given, else ``none``)
``lam``                     torque weight λ for ``torque = lambda``
``torque_scaling``          Dex-Net's factor for ``torque = scaling``
``max_radius``              GraspIt!'s maxRadius; else computed from ``vertices``
``vertices``                the object's vertices (for maxRadius)
``center``                  torque reference point (the centre of gravity; default origin)
``cosine_weighted``         ``true``/``false`` (default: the tool's)
``cosine``                  per-contact cosine factors; else from ``approach``
``approach``                per-contact closing directions (default for two contacts: the
                            axis between them)
================  ========  ===============================================================

Examples
--------
>>> from graspopt.research.validation import Record, validate_record
>>> rec = Record.from_mapping({"points": [[1, 0], [-1, 0]], "normals": [[-1, 0], [1, 0]],
...                            "mu": 0.5, "reported_q": 0.3333333, "lam": 1.0})
>>> v = validate_record(rec, method="hull")
>>> v.status, round(v.ours, 6)
('match', 0.333333)
"""

from __future__ import annotations

from .hypotheses import (
    ATOL,
    EDGE_CANDIDATES,
    RTOL,
    Settings,
    candidate_hypotheses,
    declared_settings,
    default_method,
    graspopt_value,
    signed_distance,
    tool_value,
)
from .report import Validation, format_report, to_frame, validate, validate_record
from .tables import Record, read_table, write_table

__all__ = [
    "ATOL",
    "EDGE_CANDIDATES",
    "RTOL",
    "Record",
    "Settings",
    "Validation",
    "candidate_hypotheses",
    "declared_settings",
    "default_method",
    "format_report",
    "graspopt_value",
    "read_table",
    "signed_distance",
    "to_frame",
    "tool_value",
    "validate",
    "validate_record",
    "write_table",
]
