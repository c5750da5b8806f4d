"""Start-up: what ``import graspopt``, the command line and a first process pool cost.

Every figure is the median over fresh interpreters, each timed against a baseline measured in the
same run, in turn (``python -c pass`` and ``import numpy``): the machine is shared and noisy, so
the ratios and differences are what carries from one run to the next. The package's bytecode is
compiled first, as ``pip install`` does for an installed wheel (an editable checkout under
``PYTHONDONTWRITEBYTECODE`` would otherwise recompile every module in every process).

    python benchmarks/bench_startup.py [--rounds 10] [--pool-rounds 5]
"""

from __future__ import annotations

import argparse
import compileall
import statistics
import subprocess
import sys
import time
from pathlib import Path

from common import markdown_table

import graspopt

PYTHON = sys.executable
SCRIPTS = Path(PYTHON).parent

STATEMENTS = {
    "python -c pass": "pass",
    "import numpy": "import numpy",
    "import graspopt": "import graspopt",
    "a worker of the compiled loop (graspopt.methods.exact._compiled)": "import graspopt.methods.exact._compiled",
    "graspopt.quality(g) on the compiled loop": (
        "import graspopt; graspopt.quality(graspopt.examples.sphere_tetrahedron())"
    ),
}

COMMANDS = {
    "graspopt --help": [str(SCRIPTS / "graspopt"), "--help"],
    "graspopt --version": [str(SCRIPTS / "graspopt"), "--version"],
}

FIRST_POOL_CALL = """
import sys, time
sys.path.insert(0, {benchmarks!r})
from common import sphere_grasp
import graspopt

def main():
    grasps = [sphere_grasp(4, 8, seed) for seed in range({count})]
    graspopt.quality_many(grasps[:10], "l1")  # (imports the batch path, in-process)
    seconds = {{}}
    for mode in {order!r}:
        start = time.perf_counter()
        graspopt.quality_many(grasps, "l1", processes=2 if mode == "pool" else None)
        seconds[mode] = time.perf_counter() - start
    print(seconds["in-process"], seconds["pool"])

if __name__ == "__main__":
    main()
"""


def process_seconds(command: list[str]) -> float:
    """Wall time of one fresh process running ``command``."""
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - start


def startup_table(rounds: int) -> list[tuple[object, ...]]:
    """Median wall time of each statement and command in fresh processes, all timed in turn in
    every round."""
    runs = {name: [PYTHON, "-c", code] for name, code in STATEMENTS.items()} | COMMANDS
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(rounds):
        for name, command in runs.items():
            times[name].append(process_seconds(command))
    median = {name: statistics.median(t) for name, t in times.items()}
    bare, numpy = median["python -c pass"], median["import numpy"]
    return [
        (
            f"`{name}`",
            f"{median[name] * 1e3:.0f} ms",
            f"{(median[name] - bare) * 1e3:+.0f} ms",
            f"{(median[name] - numpy) * 1e3:+.0f} ms",
        )
        for name in runs
    ]


def first_pool_call(rounds: int, count: int) -> list[tuple[object, ...]]:
    """The first ``quality_many(..., processes=2)`` of a fresh process (pool start-up included)
    against the in-process call on the same grasps in the same process; half the rounds run the
    pool first, half the in-process call."""
    pairs = []
    for k in range(rounds):
        order = ("pool", "in-process") if k % 2 == 0 else ("in-process", "pool")
        code = FIRST_POOL_CALL.format(
            benchmarks=str(Path(__file__).parent), count=count, order=order
        )
        out = subprocess.run([PYTHON, "-c", code], check=True, capture_output=True, text=True)
        serial, pooled = map(float, out.stdout.split())
        pairs.append((serial, pooled))
    serial = statistics.median(s for s, _ in pairs)
    pooled = statistics.median(p for _, p in pairs)
    ratios = sorted(s / p for s, p in pairs)
    return [
        (
            f"{count:,} 4 × 8 L1 grasps",
            f"{serial:.3f} s",
            f"{pooled:.3f} s",
            f"{serial / pooled:.2f}×",
            f"{ratios[0]:.2f}–{ratios[-1]:.2f}×",
        )
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=10, help="fresh processes per statement")
    parser.add_argument("--pool-rounds", type=int, default=6, help="fresh processes, pool call")
    parser.add_argument("--grasps", type=int, default=20000)
    args = parser.parse_args()
    compileall.compile_dir(Path(graspopt.__file__).parent, quiet=1)
    print(f"#### Start-up, median of {args.rounds} fresh processes\n")
    print(
        markdown_table(
            ("what", "wall time", "vs `python -c pass`", "vs `import numpy`"),
            startup_table(args.rounds),
        )
    )
    print(f"\n#### A first process pool, median of {args.pool_rounds} fresh processes\n")
    print(
        markdown_table(
            ("batch", "in-process", "first call, 2 processes", "speed-up", "range"),
            first_pool_call(args.pool_rounds, args.grasps),
        )
    )


if __name__ == "__main__":
    main()
