"""One direction program (the paper's LQ) per backend, against the structure-reusing direct path.

Run:  .venv/bin/python benchmarks/bench_programs.py

For a spatial 4-contact, 8-edge grasp (an LP) and the same grasp with exact cones (an SOCP), it
times one LQ solve along a fresh direction for every installed backend, re-using the program
built once (Clarabel/OSQP ``update``, cvxpy DPP parameters, HiGHS rebuilt by ``linprog``), and
the cost of building the program anew for every direction. The baseline of each table is
Clarabel's direct API with structure reuse, measured in the same run.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from common import fmt_time, markdown_table, median_seconds, sphere_grasp

import graspopt
from graspopt.programs import DirectionProgram
from graspopt.solvers import get_backend

SOLVERS = ["clarabel", "osqp", "highs", "cvxpy", "cvxpy:ECOS", "cvxpy:HIGHS", "cvxpy:SCS"]


def directions(count: int = 64) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    d = rng.normal(size=(count, 6))
    return list(d / np.linalg.norm(d, axis=1, keepdims=True))


def reuse_time(grasp: graspopt.Grasp, solver: str) -> float:
    program = DirectionProgram(grasp, "l1", solver)
    cycle = itertools.cycle(directions())
    return median_seconds(lambda: program.solve(next(cycle)), repeat=5, min_time=0.1)


def rebuild_time(grasp: graspopt.Grasp, solver: str) -> float:
    cycle = itertools.cycle(directions())
    return median_seconds(
        lambda: DirectionProgram(grasp, "l1", solver).solve(next(cycle)), repeat=3, min_time=0.1
    )


def table(grasp: graspopt.Grasp, title: str) -> None:
    installed = graspopt.available_solvers()
    soc = grasp.cone == "exact"
    rows, base = [], None
    for solver in SOLVERS:
        if solver not in installed or (soc and not get_backend(solver).handles_soc):
            continue
        t_reuse = reuse_time(grasp, solver)
        t_build = rebuild_time(grasp, solver)
        base = base or t_reuse
        rows.append(
            (
                f"`{solver}`",
                fmt_time(t_reuse),
                f"{t_reuse / base:.1f}×",
                fmt_time(t_build),
                f"{t_build / base:.1f}×",
            )
        )
        print(f"  {title}: {solver} {fmt_time(t_reuse)} / {fmt_time(t_build)}", file=sys.stderr)
    print(f"\n### {title}\n")
    print(
        markdown_table(
            ("solver", "re-solve (built once)", "vs clarabel", "build + solve", "vs clarabel"), rows
        )
    )


def main() -> None:
    g = sphere_grasp(4, 8, seed=0)
    table(g, "LQ program, 4 contacts x 8 edges (LP)")
    table(g.replace(cone="exact"), "LQ program, 4 contacts, exact cones (SOCP)")


if __name__ == "__main__":
    main()
