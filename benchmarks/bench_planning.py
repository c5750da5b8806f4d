"""Time the polygon planner against a dense orientation sweep of the same gripper model.

Run from the repository root::

    .venv/bin/python benchmarks/bench_planning.py            # the README table
    .venv/bin/python benchmarks/bench_planning.py --quick    # fewer repeats

For a 100-vertex convex polygon (``examples/ellipse-100.geojson``) and each gripper, it reports the
median wall time of ``plan(search="candidates")`` (the paper's O(n) candidates) and of
``plan(search="continuous")``, the time of a sweep at 0.1° steps over the gripper's period, the best
Q each finds, and the time ratios — all measured in this run. Target: the two-jaw candidates plan
under 100 ms median.
"""

from __future__ import annotations

import argparse
import importlib
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import graspopt
from graspopt.planning import sweep_orientations

SHAPE = Path(__file__).resolve().parent.parent / "examples" / "ellipse-100.geojson"
TARGET_MS = 100.0


def timed_ms(fn: Callable[[], Any], repeats: int) -> tuple[float, float, Any]:
    """Median and fastest wall time in ms over ``repeats`` calls after a warm-up, and the result.

    The fastest run shows what the code costs when the shared machine leaves it alone.
    """
    result = fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times), min(times), result


def best_of(candidates: Any) -> float:
    return max((c.value for c in candidates if c.feasible), default=float("nan"))


def run(repeats: int, methods: list[str]) -> list[dict[str, Any]]:
    rows = []
    for method in methods:
        for gripper in ("two-jaw", "three-jaw"):
            period = graspopt.planning.as_gripper(gripper).period
            n_sweep = round(np.degrees(period) * 10)  # 0.1° steps
            t_plan, t_min, p = timed_ms(
                lambda g=gripper, m=method: graspopt.plan(SHAPE, g, method=m), repeats
            )
            t_cont, _, c = timed_ms(
                lambda g=gripper, m=method: graspopt.plan(SHAPE, g, search="continuous", method=m),
                max(1, repeats // 5),
            )
            t_sweep, _, s = timed_ms(
                lambda g=gripper, k=n_sweep, m=method: sweep_orientations(SHAPE, g, k, method=m), 1
            )
            rows.append(
                {
                    "gripper": gripper,
                    "method": method,
                    "vertices": p.object.n,
                    "candidates": len(p.candidates),
                    "plan_ms": t_plan,
                    "plan_min_ms": t_min,
                    "continuous_ms": t_cont,
                    "sweep": n_sweep,
                    "sweep_ms": t_sweep,
                    "q_plan": p.best.value,
                    "q_continuous": c.best.value,
                    "q_sweep": best_of(s),
                }
            )
    return rows


def format_row(r: dict[str, Any]) -> list[str]:
    """One table row: times, ratios measured in the same run, and the best Q of each search."""
    return [
        r["gripper"],
        r["method"],
        str(r["vertices"]),
        str(r["candidates"]),
        f"{r['plan_ms']:.1f}",
        f"{r['plan_min_ms']:.1f}",
        f"{r['continuous_ms']:.0f}",
        f"{r['sweep_ms']:.0f} ({r['sweep']})",
        f"{r['sweep_ms'] / r['plan_ms']:.1f}x",
        f"{r['continuous_ms'] / r['plan_ms']:.1f}x",
        f"{r['q_plan']:.6f}",
        f"{r['q_continuous']:.6f}",
        f"{r['q_sweep']:.6f}",
    ]


HEADER = [
    "gripper",
    "method",
    "n",
    "candidates",
    "plan ms",
    "plan ms (fastest)",
    "continuous ms",
    "sweep (0.1°) ms",
    "sweep / plan",
    "continuous / plan",
    "Q plan",
    "Q continuous",
    "Q sweep",
]


def print_table(rows: list[dict[str, Any]]) -> None:
    print("| " + " | ".join(HEADER) + " |")
    print("|" + "|".join("---" for _ in HEADER) + "|")
    for r in rows:
        print("| " + " | ".join(format_row(r)) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--quick", action="store_true", help="5 repeats")
    parser.add_argument("--methods", default=None, help="comma-separated (default: default,hull)")
    args = parser.parse_args()
    default = importlib.import_module("graspopt.methods").DEFAULT_METHOD
    methods = args.methods.split(",") if args.methods else list(dict.fromkeys([default, "hull"]))
    rows = run(5 if args.quick else args.repeats, methods)
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"polygon: {SHAPE.name}; default method: {default}; median of repeats; load {load}")
    print_table(rows)
    two = [r for r in rows if r["gripper"] == "two-jaw" and r["method"] == default]
    if two:
        ms = two[0]["plan_ms"]
        verdict = "meets" if ms < TARGET_MS else "MISSES"
        print(
            f"two-jaw plan, {default}: {ms:.1f} ms median {verdict} the {TARGET_MS:.0f} ms target"
        )


if __name__ == "__main__":
    main()
