"""Exact friction cones and soft fingers in a batch, against their inscribed 16-edge pyramids.

Run:  .venv/bin/python benchmarks/bench_curved.py [--grasps 200] [--rounds 5]

For each row (contact model, norm, contacts n) it draws ``--grasps`` seeded spatial grasps
(``common.sphere_grasp``: random contacts on the unit sphere, μ = 0.6, λ = 1; soft fingers with
torsion 0.05) with 16-edge pyramids, and the same grasps with exact cones (``cone="exact"``, the
grasps' 16 edges only setting the scale), and times ``quality_many`` over each set in-process:
wall time per grasp, the median of ``--rounds`` rounds, the two sets in turn in every round, so
that a burst of load on the shared machine hits both. The pyramid is the baseline: it is inscribed
in the cone, measured in the same run, on the same contacts. Both run the compiled loop; the
Python loop on the exact cones (``kernel="numpy"``, the reference, what runs without a C
compiler) is timed on the first ``--python-grasps`` of them for scale.

The other columns: how many cone grasps are force closure, the share the compiled loop handed to
the Python loop (a step its retries could not repair, where the Python loop rebuilds the polytope
with qhull), the median iterations of the cone runs against the pyramids', and the largest
relative bracket gap of the force-closure cone grasps (``tol`` 1e-6).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from common import fmt_time, markdown_table, sphere_grasp

import graspopt

MODELS = {"hard": {}, "soft": {"contact": "soft", "torsion": 0.05}}


def batch_seconds(
    sets: dict[str, list[graspopt.Grasp]], norm: str, rounds: int
) -> dict[str, float]:
    """Wall time per grasp of one ``quality_many`` call over each set, the median of rounds."""
    for grasps in sets.values():
        graspopt.quality_many(grasps[:10], norm)  # (warm up)
    times: dict[str, list[float]] = {name: [] for name in sets}
    for _ in range(rounds):
        for name, grasps in sets.items():
            start = time.perf_counter()
            graspopt.quality_many(grasps, norm)
            times[name].append((time.perf_counter() - start) / len(grasps))
    return {name: statistics.median(values) for name, values in times.items()}


def python_seconds(grasps: list[graspopt.Grasp], norm: str) -> float:
    """Wall time per grasp of the Python loop over ``grasps``, one call each."""
    start = time.perf_counter()
    for g in grasps:
        graspopt.quality(g, norm, kernel="numpy")
    return (time.perf_counter() - start) / max(len(grasps), 1)


def row(model: str, norm: str, n: int, args: argparse.Namespace) -> tuple[object, ...]:
    pyramids = [sphere_grasp(n, 16, seed, **MODELS[model]) for seed in range(args.grasps)]
    cones = [g.replace(cone="exact") for g in pyramids]
    seconds = batch_seconds({"pyramid": pyramids, "cone": cones}, norm, args.rounds)
    python = python_seconds(cones[: args.python_grasps], norm)
    results = graspopt.quality_many(cones, norm)
    handed = sum(r.details.get("loop") == "python" for r in results)
    closure = [r for r in results if r.force_closure]
    gap = max((r.gap / r.upper for r in closure), default=float("nan"))
    its_cone = statistics.median(r.iterations for r in results)
    its_pyramid = statistics.median(r.iterations for r in graspopt.quality_many(pyramids, norm))
    print(
        f"  {model} {norm} n={n}: cone / pyramid {seconds['cone'] / seconds['pyramid']:.2f}",
        file=sys.stderr,
    )
    return (
        model,
        norm,
        n,
        fmt_time(seconds["pyramid"]),
        fmt_time(seconds["cone"]),
        f"{seconds['cone'] / seconds['pyramid']:.2f}×",
        fmt_time(python),
        f"{python / seconds['cone']:.0f}×",
        f"{sum(r.force_closure is True for r in results)} / {len(results)}",
        f"{handed / len(results):.1%}",
        f"{its_cone:g} / {its_pyramid:g}",
        f"{gap:.1e}",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--grasps", type=int, default=200, help="grasps per row (the batch)")
    parser.add_argument("--rounds", type=int, default=5, help="timing rounds of each batch")
    parser.add_argument("--python-grasps", type=int, default=20, help="of them, the Python loop")
    args = parser.parse_args()
    rows = [
        row(model, norm, n, args) for model in MODELS for norm in ("l1", "linf") for n in (4, 8, 12)
    ]
    header = (
        "contacts",
        "norm",
        "n",
        "16-edge pyramid, batch",
        "exact cone, batch",
        "cone / pyramid",
        "Python loop (cone)",
        "Python / compiled",
        "force closure",
        "handed to Python",
        "iterations cone / pyramid",
        "max bracket gap",
    )
    print(
        "\n### Exact cones and soft fingers (compiled loop) against the inscribed 16-edge pyramid\n"
    )
    print(markdown_table(header, rows))


if __name__ == "__main__":
    main()
