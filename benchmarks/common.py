"""Helpers shared by the benchmark scripts: seeded grasps, timing, markdown tables."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import graspopt
from graspopt.examples import random_grasp


def sphere_grasp(n: int, edges: int, seed: int, mu: float = 0.6, **options: Any) -> graspopt.Grasp:
    """n contacts on the unit sphere, normals tilted inwards at random (force closure for n >= 3
    in almost every seed), torques about the centre with lam = 1."""
    return random_grasp(np.random.default_rng(seed), n, 3, mu, edges, tilt=0.3, **options)


def median_seconds(func: Callable[[], object], repeat: int = 5, min_time: float = 0.05) -> float:
    """Median wall time of one call, over ``repeat`` rounds of enough calls to last ``min_time``."""
    func()  # warm up (imports, caches)
    start = time.perf_counter()
    func()
    once = time.perf_counter() - start
    number = max(1, int(min_time / max(once, 1e-7)))
    rounds = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            func()
        rounds.append((time.perf_counter() - start) / number)
    return statistics.median(rounds)


def interleaved_medians(
    funcs: dict[str, Callable[[], Any]], block: float = 0.03, rounds: int = 5, slow: float = 0.5
) -> dict[str, tuple[Any, float]]:
    """``{name: (value, seconds)}``: each function's time per call, the median over ``rounds``
    rounds of back-to-back blocks of calls (about ``block`` seconds each), every function in turn
    in every round, so that a burst of load on the shared machine hits all alike.

    Calls are timed in blocks of one function, not one by one in turn: a qhull call just before
    evicts the caches, which would tax the fast method's next call and not its steady state. A
    function slower than ``slow`` on its first call keeps that one timing.
    """
    first = {name: _timed(func) for name, func in funcs.items()}
    again = {name: f for name, f in funcs.items() if first[name][1] <= slow}
    sizes = {name: max(1, int(block / max(first[name][1], 1e-6))) for name in again}
    means: dict[str, list[float]] = {name: [] for name in again}
    for _ in range(rounds):
        for name, func in again.items():
            start = time.perf_counter()
            for _ in range(sizes[name]):
                func()
            means[name].append((time.perf_counter() - start) / sizes[name])
    return {
        name: (value, statistics.median(means[name]) if name in again else once)
        for name, (value, once) in first.items()
    }


def _timed(func: Callable[[], Any]) -> tuple[Any, float]:
    start = time.perf_counter()
    value = func()
    return value, time.perf_counter() - start


def fmt_time(seconds: float) -> str:
    if seconds != seconds:  # NaN
        return "—"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
