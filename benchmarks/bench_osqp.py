"""OSQP where graspopt uses it, side by side with Clarabel in one run (issue 14).

Run:  .venv/bin/python benchmarks/bench_osqp.py [--directions 50] [--count 10]

1. **Direction LPs** (the paper's LQ) on the ``spatial-4x8`` suite, L1 and L-infinity: each program's
   value against HiGHS's simplex answer (solved = within 1e-6 relative plus 1e-9 times the grasp's
   largest primitive wrench, :data:`graspopt.research.study.LP_RTOL`/``LP_ATOL``), the dual's
   supporting hyperplane against the closed-form support function, and the median time per
   program. Rows: Clarabel; OSQP as graspopt runs it (certified proximal steps,
   :mod:`graspopt.solvers._osqp`); the previous configuration, OSQP on the bare LP (P = 0,
   eps 1e-7, polishing), as the baseline; and OSQP without each ingredient in turn (the
   later proximal steps, the ratio-test extrapolation, the active-set finish, the warm starts).
2. **The distance to force closure** (:func:`graspopt.programs.closure_distance`) of the suite's
   grasps that miss it, on OSQP and Clarabel, against two independent computations: qhull's facets
   with exact face projections (:mod:`graspopt.research.hull_reference`) and the non-negative least-squares
   nearest point (``graspopt.research.conventions._point_sets``).
3. **The least-squares contact forces** (``resist(..., "l2")``) on OSQP directly, through qpsolvers'
   OSQP, and on Clarabel: agreement with Clarabel and time per wrench.

Times are ratios to Clarabel measured in the same run; the machine is shared, so read the ratios.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp

sys.path.insert(0, str(Path(__file__).parent))

from common import fmt_time, markdown_table

import graspopt
from graspopt.core._support_function import support
from graspopt.core._wrench import primitive_wrenches
from graspopt.methods._sampled import direction_set
from graspopt.programs import DirectionProgram, ResistProgram, closure_distance
from graspopt.research import study
from graspopt.research.conventions._point_sets import outside_distance
from graspopt.research.hull_reference import hull_distance
from graspopt.solvers import _osqp as osqp_
from graspopt.solvers._base import (
    FAILED,
    INACCURATE,
    INFEASIBLE,
    OPTIMAL,
    Backend,
    ConicProgram,
    Session,
    Solution,
)

BARE_SETTINGS = {
    "eps_abs": 1e-7,
    "eps_rel": 1e-7,
    "polishing": True,
    "polish_refine_iter": 10,
    "max_iter": 20_000,
    "verbose": False,
}
"""graspopt's OSQP settings before issue 14: the LP handed over as a QP with P = 0."""


class BareOSQPSession(Session):
    """One OSQP solve of the program as it is, its status from OSQP's own flags (the baseline)."""

    def __init__(self, program: ConicProgram) -> None:
        self.program, self.b, self.A = program, program.b.copy(), program.A
        self.zero = program.rows("zero")
        n = program.n_variables
        self.model = osqp.OSQP()
        lower, upper = self._bounds()
        P = program.P if program.P is not None else sp.csc_matrix((n, n))
        self.model.setup(
            P=sp.triu(P, format="csc"), q=program.c, A=program.A, l=lower, u=upper, **BARE_SETTINGS
        )

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lower = np.full_like(self.b, -np.inf)
        lower[self.zero] = self.b[self.zero]
        return lower, self.b

    def _update(self, b: Any, c: Any, a_values: Any) -> None:
        if a_values is not None:
            self.model.update(Ax=a_values, Ax_idx=self.program.A_updatable)
        if b is not None:
            lower, upper = self._bounds()
            self.model.update(l=lower, u=upper)
        if c is not None:
            self.model.update(q=c)

    def _run(self, start: float) -> Solution:
        res = self.model.solve(raise_error=False)
        raw = str(res.info.status)
        if raw == "solved":
            status = OPTIMAL if res.info.status_polish == 1 else INACCURATE
        elif raw == "solved inaccurate":
            status = INACCURATE
        elif "primal infeasible" in raw and "inaccurate" not in raw:
            status = INFEASIBLE
        else:
            status = FAILED
        x = np.asarray(res.x, dtype=float)
        return self._solution(
            x,
            -np.asarray(res.y),
            status,
            float(res.info.obj_val),
            int(res.info.iter),
            start,
            "osqp",
        )


class BareOSQP(Backend):
    name = "osqp-bare"

    def _open(self, program: ConicProgram) -> Session:
        return BareOSQPSession(program)


@contextlib.contextmanager
def patched(obj: Any, name: str, value: Any) -> Iterator[None]:
    previous = getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, previous)


def no_extrapolation(self: Any, x_prev: np.ndarray, x: np.ndarray) -> np.ndarray:
    return x


CONFIGS: dict[str, tuple[Callable[[], Any], Callable[[], contextlib.AbstractContextManager[None]]]]
CONFIGS = {
    "Clarabel": (lambda: "clarabel", contextlib.nullcontext),
    "OSQP (graspopt: proximal steps + KKT certificate)": (lambda: "osqp", contextlib.nullcontext),
    "OSQP, bare LP (P = 0, eps 1e-7, polishing): before": (BareOSQP, contextlib.nullcontext),
    "OSQP, first proximal step only": (
        lambda: "osqp",
        lambda: patched(osqp_, "MAX_PROX_STEPS", 1),
    ),
    "OSQP, no ratio-test extrapolation": (
        lambda: "osqp",
        lambda: patched(osqp_.OSQPSession, "_extrapolated", no_extrapolation),
    ),
    "OSQP, no active-set finish": (
        lambda: "osqp",
        lambda: patched(osqp_, "ACTIVE_SET_SOLVE", False),
    ),
    "OSQP, no warm start": (lambda: "osqp", lambda: cold()),
}


@contextlib.contextmanager
def cold() -> Iterator[None]:
    """Every solve from scratch: no ADMM warm start, the proximal iteration centred at 0."""
    with (
        patched(osqp_, "SETTINGS", {**osqp_.SETTINGS, "warm_starting": False}),
        patched(osqp_.OSQPSession, "warm_centre", False),
    ):
        yield


def sweep_rows(count: int, steps: int = 40, arc: float = 0.5) -> str:
    """Nearby directions (an arc of a great circle), where the warm starts pay."""
    rng = np.random.default_rng(1)
    s = study.suite("spatial-4x8", count=count)
    sweeps = []
    for _, g in s:
        a, b = rng.normal(size=6), rng.normal(size=6)
        D = [np.cos(t) * a + np.sin(t) * b for t in np.linspace(0.0, arc, steps)]
        exact = DirectionProgram(g, "l1", "highs")
        sweeps.append((g, [d / np.linalg.norm(d) for d in D], exact))
    rows = []
    tally: dict[str, dict[str, list[float]]] = {
        k: {"its": [], "times": [], "solved": []} for k in ("warm", "cold")
    }
    for g, D, exact in sweeps:
        refs = [exact.solve(d).value for d in D]
        for label, context in (("warm", contextlib.nullcontext), ("cold", cold)):
            with context():
                program = DirectionProgram(g, "l1", "osqp")
                for d, ref in zip(D, refs, strict=True):
                    start = time.perf_counter()
                    r = program.solve(d)
                    tally[label]["times"].append(time.perf_counter() - start)
                    tally[label]["its"].append(r.iterations)
                    tally[label]["solved"].append(
                        bool(np.isfinite(r.value) and abs(r.value - ref) <= 1e-6 * abs(ref) + 1e-9)
                    )
    for label, t in tally.items():
        rows.append(
            (
                "warm (default)" if label == "warm" else "cold (every solve from 0)",
                f"{100 * np.mean(t['solved']):.1f} %",
                f"{statistics.median(t['its']):g}",
                f"{np.mean(t['its']):.0f}",
                fmt_time(statistics.median(t["times"])),
            )
        )
    return (
        f"#### OSQP warm starts on a sweep: {len(s)} grasps × {steps} directions along a "
        f"{arc} rad arc, L1\n\n"
        + markdown_table(
            ("start", "solved to 1e-6", "median ADMM iterations", "mean", "median time"), rows
        )
    )


def lp_rows(count: int, directions: int) -> str:
    s = study.suite("spatial-4x8", count=count)
    D = direction_set(6, directions)
    cases = []
    for _, g in s:
        scale = float(np.max(np.linalg.norm(primitive_wrenches(g), axis=2)))
        for norm in ("l1", "linf"):
            exact = DirectionProgram(g, norm, "highs")
            cases.append((g, norm, scale, [exact.solve(d).value for d in D]))
    tally = {
        label: {
            "solved": 0,
            "optimal": 0,
            "honest": 0,
            "dual": 0,
            "dual_n": 0,
            "times": [],
            "its": [],
        }
        for label in CONFIGS
    }
    for g, norm, scale, refs in cases:  # every configuration on each grasp in turn (shared load)
        for label, (solver, context) in CONFIGS.items():
            t = tally[label]
            with context():
                program = DirectionProgram(g, norm, solver())
                for d, ref in zip(D, refs, strict=True):
                    start = time.perf_counter()
                    r = program.solve(d)
                    t["times"].append(time.perf_counter() - start)
                    t["its"].append(r.iterations)
                    good = bool(
                        np.isfinite(r.value)
                        and abs(r.value - ref) <= study.LP_RTOL * abs(ref) + study.LP_ATOL * scale
                    )
                    t["solved"] += good
                    t["optimal"] += r.status == "optimal"
                    t["honest"] += good or r.status != "optimal"  # a failure flagged as one
                    if r.support_normal is not None and np.isfinite(r.support_value):
                        h = float(support(g, r.support_normal, norm)[0])
                        t["dual_n"] += 1
                        dual_tol = study.LP_RTOL * abs(h) + study.LP_ATOL * scale
                        t["dual"] += abs(h - r.support_value) <= dual_tol
    results: dict[str, dict[str, Any]] = {}
    for label, t in tally.items():
        n = len(t["times"])
        results[label] = {
            "solved": 100 * t["solved"] / n,
            "optimal": 100 * t["optimal"] / n,
            "honest": 100 * t["honest"] / n,
            "dual": 100 * t["dual"] / max(t["dual_n"], 1),
            "time": statistics.median(t["times"]),
            "iterations": statistics.median(t["its"]),
            "n": n,
        }
        print(f"  {label}: {results[label]}", file=sys.stderr)
    base = results["Clarabel"]["time"]
    table = [
        (
            label,
            f"{r['solved']:.1f} %",
            f"{r['optimal']:.1f} %",
            f"{r['honest']:.1f} %",
            f"{r['dual']:.1f} %",
            f"{r['iterations']:g}",
            fmt_time(r["time"]),
            f"{r['time'] / base:.1f}×",
        )
        for label, r in results.items()
    ]
    n = next(iter(results.values()))["n"]
    return (
        f"#### Direction LPs on spatial-4x8: {len(s)} grasps × {directions} directions × "
        f"L1, L∞ = {n} programs per row\n\n"
        + markdown_table(
            (
                "solver",
                "solved to 1e-6",
                "certified optimal",
                "optimal only when solved",
                "dual h(u) exact",
                "median iterations",
                "median time",
                "vs Clarabel",
            ),
            table,
        )
    )


def distance_rows(count: int) -> str:
    s = study.suite("spatial-4x8", count=count)
    worst: dict[str, float] = {"osqp": 0.0, "clarabel": 0.0, "osqp vs clarabel": 0.0, "nnls": 0.0}
    gaps: dict[str, float] = {"osqp": 0.0, "clarabel": 0.0}
    times: dict[str, list[float]] = {"osqp": [], "clarabel": [], "facets": []}
    missed = 0
    for _, g in s:
        if graspopt.quality(g, "l1").force_closure:
            continue
        missed += 1
        points = primitive_wrenches(g).reshape(-1, 6)
        start = time.perf_counter()
        ref = hull_distance(points)
        times["facets"].append(time.perf_counter() - start)
        worst["nnls"] = max(worst["nnls"], abs(outside_distance(points)[0] - ref))
        found = {}
        for solver in ("osqp", "clarabel"):
            start = time.perf_counter()
            found[solver] = closure_distance(g, "l1", solver)
            times[solver].append(time.perf_counter() - start)
            worst[solver] = max(worst[solver], abs(found[solver].distance - ref))
            gaps[solver] = max(gaps[solver], found[solver].gap)
        worst["osqp vs clarabel"] = max(
            worst["osqp vs clarabel"], abs(found["osqp"].distance - found["clarabel"].distance)
        )
    base = statistics.median(times["clarabel"])
    rows = [
        (
            "OSQP (QP)",
            f"{worst['osqp']:.1e}",
            f"{gaps['osqp']:.1e}",
            fmt_time(statistics.median(times["osqp"])),
            f"{statistics.median(times['osqp']) / base:.1f}×",
        ),
        (
            "Clarabel (SOCP)",
            f"{worst['clarabel']:.1e}",
            f"{gaps['clarabel']:.1e}",
            fmt_time(base),
            "1.0×",
        ),
        ("NNLS nearest point", f"{worst['nnls']:.1e}", "—", "—", "—"),
        (
            "facets (qhull + face projections)",
            "reference",
            "—",
            fmt_time(statistics.median(times["facets"])),
            f"{statistics.median(times['facets']) / base:.1f}×",
        ),
    ]
    return (
        f"#### Distance to force closure, L1: the {missed} grasps of spatial-4x8 that miss it\n\n"
        + markdown_table(
            ("method", "max |D − facets|", "max bracket width", "median time", "vs Clarabel"), rows
        )
        + f"\n\nOSQP against Clarabel: at most {worst['osqp vs clarabel']:.1e} apart."
    )


def resist_rows(count: int, wrenches: int) -> str:
    rng = np.random.default_rng(0)
    s = study.suite("spatial-4x8", count=count)
    labels = {
        "osqp": "OSQP (graspopt)",
        "qpsolvers:osqp": "qpsolvers' OSQP",
        "clarabel": "Clarabel",
    }
    agree = {k: 0 for k in labels}
    times: dict[str, list[float]] = {k: [] for k in labels}
    failed = {k: 0 for k in labels}
    total = 0
    for _, g in s:
        programs = {k: ResistProgram(g, "l2", k) for k in labels}
        for _ in range(wrenches):
            w = rng.normal(size=6) * 0.3
            found = {}
            for k, program in programs.items():
                start = time.perf_counter()
                try:
                    found[k] = program.solve(w)
                except graspopt.SolverError:
                    found[k] = None
                    failed[k] += 1
                times[k].append(time.perf_counter() - start)
            total += 1
            ref = found["clarabel"]
            for k, r in found.items():
                if r is None or ref is None:
                    continue
                if r.feasible == ref.feasible and (
                    not r.feasible or abs(r.magnitude - ref.magnitude) <= 1e-6 * ref.magnitude
                ):
                    agree[k] += 1
    base = statistics.median(times["clarabel"])
    rows = [
        (
            labels[k],
            f"{100 * agree[k] / total:.1f} %",
            str(failed[k]),
            fmt_time(statistics.median(times[k])),
            f"{statistics.median(times[k]) / base:.1f}×",
        )
        for k in labels
    ]
    return (
        f"#### Least-squares contact forces (resist l2): {total} random wrenches on spatial-4x8\n\n"
        + markdown_table(
            (
                "solver",
                "agrees with Clarabel (1e-6)",
                "raised SolverError",
                "median time",
                "vs Clarabel",
            ),
            rows,
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--directions", type=int, default=study.DEFAULT_LP_DIRECTIONS)
    parser.add_argument("--count", type=int, default=study.DEFAULT_COUNT)
    parser.add_argument("--wrenches", type=int, default=10)
    args = parser.parse_args()
    print(lp_rows(args.count, args.directions))
    print()
    print(sweep_rows(args.count))
    print()
    print(distance_rows(args.count))
    print()
    print(resist_rows(args.count, args.wrenches))


if __name__ == "__main__":
    main()
