"""Exact method against the convex-hull reference, over a grid of spatial grasps (issue 4).

Run:  .venv/bin/python benchmarks/bench_exact.py [--seeds 3] [--hull-linf-points 7000]

For every cell (contacts n, edges m, norm) it times the exact method (with the compiled polytope
kernel, and with its NumPy twin) and the hull reference on the same seeded grasps, in the same
run, and prints the median of each and their ratio. Each grasp's time is itself a median over rounds
that time each method in turn (see ``interleaved_medians``). The L-infinity hull is only
attempted where its Minkowski point set is small enough (it is 6,561 points for n = 4, m = 8, and
about 1e7 and more beyond); elsewhere the table says so. A last table times exact friction cones
against the 16-edge pyramid.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from common import fmt_time, interleaved_medians, markdown_table, sphere_grasp

import graspopt
from graspopt.methods import polytope


def exact_with(kernel: str, grasp: graspopt.Grasp, norm: str) -> graspopt.QualityResult:
    previous, polytope.DEFAULT_KERNEL = polytope.DEFAULT_KERNEL, kernel
    try:
        return graspopt.quality(grasp, norm)
    finally:
        polytope.DEFAULT_KERNEL = previous


def run(seeds: int, hull_linf_points: int) -> None:
    kernel = polytope.DEFAULT_KERNEL
    rows = []
    for norm in ("l1", "linf"):
        for n in (4, 6, 8, 12):
            for m in (8, 16):
                exact_t, numpy_t, hull_t, errors, iters = [], [], [], [], []
                for seed in range(seeds):
                    g = sphere_grasp(n, m, seed)
                    funcs = {
                        "exact": lambda g=g, norm=norm: exact_with(kernel, g, norm),
                        "numpy": lambda g=g, norm=norm: exact_with("numpy", g, norm),
                    }
                    if norm == "l1" or (m + 1) ** n <= hull_linf_points:
                        funcs["hull"] = lambda g=g, norm=norm: graspopt.quality(
                            g, norm, method="hull"
                        )
                    timing = interleaved_medians(funcs)
                    r = timing["exact"][0]
                    exact_t.append(timing["exact"][1])
                    numpy_t.append(timing["numpy"][1])
                    iters.append(r.iterations)
                    if "hull" in timing:
                        ref, t = timing["hull"]
                        hull_t.append(t)
                        errors.append(abs(r.value - ref.value) / max(ref.value, 1e-300))
                te, tn = statistics.median(exact_t), statistics.median(numpy_t)
                th = statistics.median(hull_t) if hull_t else float("nan")
                ratio = (
                    "hull refused" if not hull_t else f"{th / te:,.{0 if th > 100 * te else 1}f}×"
                )
                err = f"{max(errors):.1e}" if errors else "—"
                rows.append(
                    (
                        norm,
                        n,
                        m,
                        fmt_time(te),
                        fmt_time(tn),
                        fmt_time(th),
                        ratio,
                        err,
                        int(statistics.median(iters)),
                    )
                )
                print(
                    f"  {norm} n={n} m={m}: exact {fmt_time(te)} ({fmt_time(tn)} with NumPy), "
                    f"hull {fmt_time(th)}",
                    file=sys.stderr,
                )
    print(
        f"\n### Exact method ({kernel} kernel) against the hull reference "
        "(spatial, median over seeds)\n"
    )
    header = ("norm", "n", "m", "exact", "exact, NumPy kernel", "hull", "hull / exact")
    print(markdown_table((*header, "max rel. error", "iterations"), rows))

    cone_rows = []
    for norm in ("l1", "linf"):
        for n in (4, 8, 12):
            pyr, cone, gaps = [], [], []
            for seed in range(seeds):
                g = sphere_grasp(n, 16, seed)
                gc = g.replace(cone="exact")
                timing = interleaved_medians(
                    {
                        "pyramid": lambda g=g, norm=norm: graspopt.quality(g, norm),
                        "cone": lambda gc=gc, norm=norm: graspopt.quality(gc, norm),
                    }
                )
                pyr.append(timing["pyramid"][1])
                rc, t = timing["cone"]
                cone.append(t)
                gaps.append(rc.gap / rc.upper if rc.upper else 0.0)
            tp, tc = statistics.median(pyr), statistics.median(cone)
            cone_rows.append(
                (norm, n, fmt_time(tp), fmt_time(tc), f"{tc / tp:.1f}×", f"{max(gaps):.1e}")
            )
    print("\n### Exact friction cones (tol 1e-6) against the 16-edge pyramid\n")
    print(
        markdown_table(
            ("norm", "n", "16-edge pyramid", "exact cone", "cone / pyramid", "bracket gap"),
            cone_rows,
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument(
        "--hull-linf-points",
        type=int,
        default=7000,
        help="attempt the L-infinity hull only when (m+1)^n is at most this",
    )
    args = parser.parse_args()
    run(args.seeds, args.hull_linf_points)


if __name__ == "__main__":
    main()
