"""Robustness sweep of the exact method: random mixed grasps for a while, every status counted.

Run:  .venv/bin/python benchmarks/stress_exact.py [--seconds 120] [--seed 1] [--kernel compiled]

Grasps: 2 to 8 contacts, planar or spatial, pyramids (3 to 11 edges), exact cones, soft fingers,
near-frictionless contacts (mu ~ 1e-7), with the l1, linf and weighted force sets. Each result is
checked (``QualityResult.check``), polyhedral ones against the hull reference where its point
set is small; calls slower than ``--slow`` seconds are listed with what they were.
"""

from __future__ import annotations

import argparse
import collections
import time

import numpy as np

import graspopt
from graspopt.examples import random_grasp
from graspopt.methods.exact import _polytope as polytope

HULL_POINTS = 3000
"""Compare with the hull where its L-infinity point set, (m+1)^n, has at most this many points."""


def random_case(rng: np.random.Generator) -> tuple[str, graspopt.Grasp, object]:
    kind = ("pyramid", "exact cone", "soft finger", "near frictionless", "weighted")[
        int(rng.integers(5))
    ]
    dim = 3 if rng.random() < 0.8 or kind in ("exact cone", "soft finger") else 2
    n = int(rng.integers(2, 9))
    options: dict[str, object] = {"edges": int(rng.integers(3, 12))}
    mu: tuple[float, float] = (0.2, 1.0)
    if kind == "exact cone":
        options["cone"] = "exact"
    elif kind == "soft finger":
        options.update(contact="soft", cone="exact", torsion=0.05)
    elif kind == "near frictionless":
        mu = (1e-8, 1e-6)
    grasp = random_grasp(rng, n, dim, mu=mu, **options)
    norm: object = "l1" if rng.random() < 0.5 else "linf"
    if kind == "weighted":
        norm = graspopt.Weighted(rng.uniform(0.2, 2.0, n))
    return f"{kind}, n={n}, dim={dim}", grasp, norm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=120.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--kernel", default=polytope.DEFAULT_KERNEL, choices=sorted(polytope.KERNELS)
    )
    parser.add_argument("--slow", type=float, default=1.0)
    args = parser.parse_args()
    polytope.DEFAULT_KERNEL = args.kernel
    rng = np.random.default_rng(args.seed)
    statuses: collections.Counter[str] = collections.Counter()
    worst, compared, slow = 0.0, 0, []
    start = time.perf_counter()
    while time.perf_counter() - start < args.seconds:
        label, grasp, norm = random_case(rng)
        result = graspopt.quality(grasp, norm)  # type: ignore[arg-type]
        result.check()
        statuses[result.status] += 1
        if result.seconds > args.slow:
            slow.append(f"{result.seconds:.1f} s: {label}, {norm}, {result.status}")
        small = (grasp.n_generators + 1) ** grasp.n_contacts <= HULL_POINTS
        if grasp.is_polyhedral and (norm == "l1" or small):
            ref = graspopt.quality(grasp, norm, method="hull")  # type: ignore[arg-type]
            if ref.value > 1e-8:
                worst = max(worst, abs(result.value - ref.value) / ref.value)
                compared += 1
    total = sum(statuses.values())
    print(f"{total} grasps in {args.seconds:.0f} s ({args.kernel} kernel): {dict(statuses)}")
    print(f"worst relative error against the hull over {compared} grasps: {worst:.1e}")
    print(f"calls slower than {args.slow} s: {len(slow)}", *slow, sep="\n  ")


if __name__ == "__main__":
    main()
