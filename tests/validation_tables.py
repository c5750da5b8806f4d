"""The development tables of Dex-Net's and GraspIt!'s own outputs (``tests/data/validation``,
copied unchanged from ``shared/validation``; provenance in that folder's README).

Most tests take a sample of rows, one of each kind, so that they stay fast; the full tables run
in ``test_validate.py::test_development_tables_every_row_true``.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

DATA = Path(__file__).resolve().parent / "data" / "validation"

DEXNET_TABLES = ("dexnet-dev.json", "dexnet-dev-soft.json")

DEXNET_SAMPLE = (
    "dexnet-dev-A000",  # well-spread contacts, 8 cone faces
    "dexnet-dev-A001",
    "dexnet-dev-A004",  # 4 cone faces
    "dexnet-dev-A006",  # cvxopt's value inaccurate
    "dexnet-dev-B045",  # a closing direction outside the cone: Dex-Net's slip check
    "dexnet-dev-B047",
    "dexnet-dev-B062",  # 16 cone faces
    "dexnet-dev-C087",  # contacts inside one cap: the force-closure boundary
    "dexnet-dev-D105",  # two-contact parallel-jaw pairs
    "dexnet-dev-D107",
    "dexnet-dev-E120",  # normals exactly +-x
    "dexnet-dev-E122",
    "dexnet-dev-S130",  # soft fingers
    "dexnet-dev-S131",
    "dexnet-dev-S144",
)
"""One Dex-Net row of each kind: family letters as in the provenance README."""

GRASPIT_SAMPLE = (
    "dev-o00box-g1-n3m4",  # 4 edges, a box with axis normals
    "dev-o03box-g2-n5m12",  # 12 edges
    "dev-o04box-g2-n3m8",
    "dev-o05box-g0-n5m16",  # 16 edges
    "dev-o06box-g0-n3m8",  # a boundary grasp GraspIt! calls force closure
    "dev-o09box-g0-n2m8",  # two contacts: GraspIt!'s qhull fails on the flat set
    "dev-o17pol-g1-n3m8",  # convex hulls of points on ellipsoids
    "dev-o20pol-g2-n2m12",
    "dev-o25pol-g1-n3m8",
    "dev-o30pri-g0-n3m8",  # a rotated prism, shifted by GraspIt!'s qhull pre-merge
    "dev-o32pri-g2-n3m6",  # 6 edges
)
"""One GraspIt! grasp of each kind (a grasp has an L1 row and, when small enough, an L-infinity
row: ``<grasp>-l1``, ``<grasp>-linf``)."""


@cache
def table(name: str) -> Any:
    """A table or extras file of ``tests/data/validation``, parsed (once)."""
    return json.loads((DATA / name).read_text())


def dexnet_extras() -> dict[str, Any]:
    """Dex-Net's internals by row id: ``t1``, slip flags, cosine factors, soft, its grasp matrix."""
    return table("dexnet-dev-extras.json")


def graspit_extras() -> dict[str, Any]:
    """GraspIt!'s internals by grasp id: ``tangentX``, ``maxRadius``, per-norm planes, wrenches."""
    return table("graspit-dev-extras.json")


def dexnet_rows() -> list[dict[str, Any]]:
    """The sample's Dex-Net rows, in :data:`DEXNET_SAMPLE` order."""
    by_id = {r["id"]: r for name in DEXNET_TABLES for r in table(name)}
    return [dict(by_id[i]) for i in DEXNET_SAMPLE]


def graspit_rows() -> list[dict[str, Any]]:
    """The sample's GraspIt! rows (L1, then L-infinity where there is one), in table order."""
    wanted = set(GRASPIT_SAMPLE)
    return [dict(r) for r in table("graspit-dev.json") if r["id"].rsplit("-", 1)[0] in wanted]
