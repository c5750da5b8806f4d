"""Write the example validation tables of this folder.

The numbers are what a hull-based tool following GraspIt!'s or Dex-Net's conventions would print,
produced with graspopt's own convention machinery (:func:`graspopt.research.validation.tool_value`), with a few
deliberate mistakes (a wrong edge count, the raw torque, the 0 left out of the L∞ sum, edges not
cosine-weighted, -1 for a grasp without force closure) for ``graspopt validate`` to find.

    python examples/validation/make_tables.py
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

import graspopt
from graspopt.research.validation import Record, declared_settings, tool_value, write_table

HERE = Path(__file__).resolve().parent
BOX = np.array([[x, y, z] for x in (-2, 2) for y in (-1.5, 1.5) for z in (-1, 1)], dtype=float)


def sphere_grasp(rng: np.random.Generator, n: int, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Contacts on a sphere with slightly tilted inward normals, drawn until force closure."""
    while True:
        pts = rng.normal(size=(n, 3))
        pts /= np.linalg.norm(pts, axis=1, keepdims=True)
        nrm = -pts + 0.2 * rng.normal(size=(n, 3))
        if graspopt.quality(graspopt.Grasp(pts, nrm, 0.7), "l1", method="hull").force_closure:
            return radius * pts, nrm


def as_tool(rec: Record, mistake: str | None = None, **changes: object) -> Record:
    """``rec`` with the value its source tool would report, optionally with one mistake."""
    s = declared_settings(rec)
    if mistake is not None:
        s = replace(s, **changes)
    return replace(rec, reported=round(tool_value(rec, s, "hull"), 9))


def graspit_rows(rng: np.random.Generator) -> list[Record]:
    rows = []
    for k, (n, norm, mistake, changes) in enumerate(
        [
            (4, "l1", None, {}),
            (5, "l1", None, {}),
            (3, "linf", None, {}),
            (4, "l1", "edges", {"edges": 4}),
            (4, "l1", "torque", {"lam": 1.0}),
            (3, "linf", "zero", {"include_zero": False}),
        ]
    ):
        pts, nrm = sphere_grasp(rng, n, 1.5)
        rec = Record(
            id=f"graspit-{k}" + (f"-{mistake}" if mistake else ""),
            points=pts.round(6),
            normals=nrm.round(6),
            mu=np.full(n, 0.7),
            reported=0.0,
            source="graspit",
            norm=norm,
            vertices=BOX,
        )
        rows.append(as_tool(rec, mistake, **changes))
    pts = np.array([[0.0, 0.0, 1.0], [0.5, 0.0, 1.0], [0.0, 0.5, 1.0]])  # all on the top face
    nrm = np.tile([0.0, 0.0, -1.0], (3, 1))
    rows.append(
        as_tool(
            Record("graspit-no-closure", pts, nrm, np.full(3, 0.5), 0.0, "graspit", vertices=BOX)
        )
    )
    return rows


def dexnet_rows(rng: np.random.Generator) -> list[Record]:
    rows = []
    for k, (norm, mistake, changes) in enumerate(
        [("l1", None, {}), ("linf", None, {}), ("l1", "cosine", {"cosine_weighted": False})]
    ):
        pts, inward = sphere_grasp(rng, 3, 0.04)
        approach = -pts / np.linalg.norm(pts, axis=1, keepdims=True)
        rec = Record(
            id=f"dexnet-{k}" + (f"-{mistake}" if mistake else ""),
            points=pts.round(8),
            normals=inward.round(6),
            mu=np.full(3, 0.7),
            reported=0.0,
            source="dexnet",
            norm=norm,
            torque_scaling=25.0,
            approach=approach.round(6),
        )
        rows.append(as_tool(rec, mistake, **changes))
    return rows


def main() -> None:
    rng = np.random.default_rng(2026)
    write_table(graspit_rows(rng), HERE / "graspit-style.csv")
    write_table(dexnet_rows(rng), HERE / "dexnet-style.json")


if __name__ == "__main__":
    main()
