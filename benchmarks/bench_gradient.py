"""The cost of certified derivatives: ``quality_many(..., gradient=True)`` against the value alone.

Run:  .venv/bin/python benchmarks/bench_gradient.py [--grasps 500] [--rounds 5] [--seed 0]

Seeded spatial grasps (``common.sphere_grasp``: 4 contacts on the unit sphere, 8-edge pyramids,
μ = 0.6, λ = 1), Q1 and Q∞, in one batch each: the first ``--grasps`` that are force closure, and
apart from them the first ``--grasps`` that miss it (whose derivative is that of the signed
quality: the nearest point of the 0-less wrench set, by Wolfe's algorithm on the whole batch).
In the same run and on the same grasps it times ``quality_many`` with and without ``gradient=True`` (wall time per grasp, the
median of ``--rounds`` rounds, the two in turn in every round), and reports their ratio (the
issue's target: at most 1.5 for force-closure grasps), the share of grasps whose gradient is
certified ``"differentiable"`` and how the extra time divides between the faces, weights and
chain rule (NumPy, the batch's stacks at once; for a miss, Wolfe's nearest point too) and the
certificate (one more compiled batch: the pushed run).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

from common import fmt_time, markdown_table, sphere_grasp

import graspopt
from graspopt.methods.gradient import _driver


def timed(grasps: list[graspopt.Grasp], norm: str, **options: Any) -> float:
    """Wall time per grasp of one ``quality_many`` call."""
    start = time.perf_counter()
    graspopt.quality_many(grasps, norm, **options)
    return (time.perf_counter() - start) / len(grasps)


def certificate_seconds(grasps: list[graspopt.Grasp], norm: str) -> tuple[float, float]:
    """Seconds in the faces and chain rule, and in the pushed runs, of one gradient batch."""
    spent = {"certify": 0.0}
    original = _driver.certify

    def counted(pending: list[Any]) -> None:
        start = time.perf_counter()
        original(pending)
        spent["certify"] += time.perf_counter() - start

    _driver.certify = counted  # type: ignore[assignment]
    try:
        results = graspopt.quality_many(grasps, norm)
        start = time.perf_counter()
        _driver.with_gradients(list(results), grasps, graspopt.core.as_force_set(norm))
        total = time.perf_counter() - start
    finally:
        _driver.certify = original  # type: ignore[assignment]
    return total - spent["certify"], spent["certify"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=500)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    drawn = [sphere_grasp(4, 8, args.seed + k) for k in range(4 * args.grasps)]
    verdicts = [graspopt.force_closure(g) for g in drawn]
    closure = [g for g, v in zip(drawn, verdicts, strict=True) if v][: args.grasps]
    misses = [g for g, v in zip(drawn, verdicts, strict=True) if v is False][: args.grasps]
    rows = []
    for norm, kind, grasps in [
        ("l1", "force closure", closure),
        ("linf", "force closure", closure),
        ("l1", "misses", misses),
        ("linf", "misses", misses),
    ]:
        graspopt.quality_many(grasps[:20], norm, gradient=True)  # (warm up: imports, caches)
        plain, derived = [], []
        for _ in range(args.rounds):
            plain.append(timed(grasps, norm))
            derived.append(timed(grasps, norm, gradient=True))
        value, both = statistics.median(plain), statistics.median(derived)
        batch = graspopt.quality_many(grasps, norm, gradient=True)
        statuses = Counter(r.gradient.status for r in batch if r.gradient is not None)
        faces, certify = certificate_seconds(grasps, norm)
        rows.append(
            [
                norm,
                kind,
                len(grasps),
                fmt_time(value),
                fmt_time(both),
                f"{both / value:.2f}",
                f"{statuses['differentiable'] / len(batch):.0%}",
                fmt_time(faces / len(grasps)),
                fmt_time(certify / len(grasps)),
            ]
        )
    print(
        markdown_table(
            [
                "norm",
                "grasps",
                "count",
                "value alone",
                "value + gradient",
                "ratio",
                "differentiable",
                "faces + chain rule",
                "certificate",
            ],
            rows,
        )
    )


if __name__ == "__main__":
    main()
