"""The exact method against the convex-hull reference, one grasp at a time and in batches.

Run:  .venv/bin/python benchmarks/bench_exact.py [--grasps 200] [--hull-grasps 15]
      [--throughput 20000] [--hull-linf-points 7000] [--cone-seeds 5] [--only cells|throughput|cones]

For every cell (norm, contacts n, edges m) of seeded spatial grasps (``common.sphere_grasp``) it
times, in the same run and on the same grasps:

* the hull reference, per grasp (the median over ``--hull-grasps`` grasps, each timed as a
  median of blocks of calls, see ``interleaved_medians``);
* the exact method's single call ``quality(g, norm)`` (the compiled loop), per grasp, the same way;
* the exact method in a batch, ``quality_many`` over ``--grasps`` grasps in-process: wall time
  per grasp, the median of 5 rounds;
* the Python loop (``kernel="numpy"``, what runs without a C compiler), per grasp.

The ratios are against the hull and against the batch, measured in the same run. A second table
measures ``quality_many`` throughput at 4 x 8 L1 on ``--throughput`` grasps, in-process and on 2
worker processes (the pool is started once before timing: pools are reused). The L-infinity hull
is attempted only where its Minkowski point set is at most ``--hull-linf-points``. A last table
times exact friction cones (the compiled loop, ``tol`` 1e-6) against 16-edge pyramids, one call
at a time (``bench_curved.py`` times them in batches, soft fingers too).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from common import fmt_time, interleaved_medians, markdown_table, sphere_grasp

import graspopt


def batch_seconds(
    grasps: list[graspopt.Grasp], norm: str, rounds: int = 5, **options: object
) -> float:
    """Wall time per grasp of one ``quality_many`` call over ``grasps``, the median of rounds."""
    graspopt.quality_many(grasps[:10], norm, **options)  # (warm up)
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        graspopt.quality_many(grasps, norm, **options)
        times.append((time.perf_counter() - start) / len(grasps))
    return statistics.median(times)


def per_grasp(grasps: list[graspopt.Grasp], norm: str, hull: bool) -> dict[str, list[float]]:
    """Per-grasp medians of the single call, the Python loop and (if asked) the hull."""
    out: dict[str, list[float]] = {"single": [], "python": [], "hull": [], "error": []}
    for g in grasps:
        funcs = {
            "single": lambda g=g: graspopt.quality(g, norm),
            "python": lambda g=g: graspopt.quality(g, norm, kernel="numpy"),
        }
        if hull:
            funcs["hull"] = lambda g=g: graspopt.quality(g, norm, method="hull")
        timing = interleaved_medians(funcs, block=0.02, rounds=3)
        out["single"].append(timing["single"][1])
        out["python"].append(timing["python"][1])
        if hull:
            ref, t = timing["hull"]
            out["hull"].append(t)
            value = timing["single"][0].value
            out["error"].append(abs(value - ref.value) / max(ref.value, 1e-300))
    return out


def cells(args: argparse.Namespace) -> list[tuple[object, ...]]:
    rows = []
    for norm in ("l1", "linf"):
        for n in (4, 6, 8, 12):
            for m in (8, 16):
                grasps = [sphere_grasp(n, m, seed) for seed in range(args.grasps)]
                batch = batch_seconds(grasps, norm)
                hull = norm == "l1" or (m + 1) ** n <= args.hull_linf_points
                timing = per_grasp(grasps[: args.hull_grasps], norm, hull)
                single = statistics.median(timing["single"])
                python = statistics.median(timing["python"])
                th = statistics.median(timing["hull"]) if timing["hull"] else float("nan")
                iterations = statistics.median(
                    r.iterations for r in graspopt.quality_many(grasps, norm)
                )
                rows.append(
                    (
                        norm,
                        n,
                        m,
                        fmt_time(th) if hull else "—",
                        fmt_time(single),
                        fmt_time(batch),
                        fmt_time(python),
                        f"{th / batch:,.0f}×" if hull else "hull refused",
                        f"{single / batch:.2f}",
                        f"{max(timing['error']):.1e}" if timing["error"] else "—",
                        int(iterations),
                    )
                )
                print(f"  {norm} n={n} m={m}: batch {fmt_time(batch)}", file=sys.stderr)
    return rows


def throughput(count: int) -> list[tuple[object, ...]]:
    grasps = [sphere_grasp(4, 8, seed) for seed in range(count)]
    graspopt.quality_many(grasps[:2000], "l1", processes=2)  # start the pool (reused after)
    rows = []
    runs = {"in-process": None, "2 processes": 2}
    seconds: dict[str, list[float]] = {label: [] for label in runs}
    for _ in range(5):  # (the two in turn, so that a slow spell of the shared machine hits both)
        for label, processes in runs.items():
            start = time.perf_counter()
            graspopt.quality_many(grasps, "l1", processes=processes)
            seconds[label].append(time.perf_counter() - start)
    rates = {label: count / statistics.median(times) for label, times in seconds.items()}
    for label, rate in rates.items():
        rows.append((label, f"{count:,}", f"{rate:,.0f}", f"{rate / rates['in-process']:.2f}×"))
    return rows


def cones(seeds: int) -> list[tuple[object, ...]]:
    """Exact friction cones (tol 1e-6) against the 16-edge pyramid, one call each (both compiled)."""
    rows = []
    for norm in ("l1", "linf"):
        for n in (4, 8, 12):
            pyramid, cone, gaps = [], [], []
            for seed in range(seeds):
                g = sphere_grasp(n, 16, seed)
                gc = g.replace(cone="exact")
                timing = interleaved_medians(
                    {
                        "pyramid": lambda g=g, norm=norm: graspopt.quality(g, norm),
                        "cone": lambda gc=gc, norm=norm: graspopt.quality(gc, norm),
                    }
                )
                pyramid.append(timing["pyramid"][1])
                result, seconds = timing["cone"]
                cone.append(seconds)
                if result.force_closure:  # (the gap of a grasp with Q = 0 is its upper bound)
                    gaps.append(result.gap / result.upper)
            tp, tc = statistics.median(pyramid), statistics.median(cone)
            rows.append(
                (norm, n, fmt_time(tp), fmt_time(tc), f"{tc / tp:.1f}×", f"{max(gaps):.1e}")
            )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--grasps", type=int, default=200, help="grasps per cell (the batch)")
    parser.add_argument("--hull-grasps", type=int, default=15, help="of them, timed one by one")
    parser.add_argument("--throughput", type=int, default=20_000, help="grasps for quality_many")
    parser.add_argument("--hull-linf-points", type=int, default=7000)
    parser.add_argument("--cone-seeds", type=int, default=5, help="grasps per exact-cone row")
    parser.add_argument(
        "--only", choices=("cells", "throughput", "cones"), help="measure one table only"
    )
    args = parser.parse_args()
    header = (
        "norm",
        "n",
        "m",
        "hull",
        "exact, one call",
        "exact, in a batch",
        "Python loop",
        "hull / batch",
        "one call / batch",
        "max rel. error",
        "iterations",
    )
    if args.only in (None, "cells"):
        print("\n### The exact method (compiled loop) against the hull reference, per grasp\n")
        print(markdown_table(header, cells(args)))
    if args.only in (None, "throughput"):
        print("\n### quality_many throughput, 4 contacts x 8 edges, L1\n")
        print(
            markdown_table(
                ("run", "grasps", "grasps / s", "vs in-process"), throughput(args.throughput)
            )
        )
    if args.only in (None, "cones"):
        print("\n### Exact friction cones (tol 1e-6) against the 16-edge pyramid\n")
        print(
            markdown_table(
                ("norm", "n", "16-edge pyramid", "exact cone", "cone / pyramid", "bracket gap"),
                cones(args.cone_seeds),
            )
        )


if __name__ == "__main__":
    main()
