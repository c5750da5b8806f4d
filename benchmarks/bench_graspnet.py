"""GraspNet-1Billion's score: graspopt's model of ``get_grasp_score`` against GraspNet's own times.

Run from the repository root::

    .venv/bin/python benchmarks/bench_graspnet.py

On the development rows (``tests/data/validation/graspnet-dev.json``, 100 grasps on each of two
objects), it measures in one run:

1. the one-time reading of each object's SDF (``read_sdf`` of the 100³ SDFGen text, and the
   Dex-Net model built on it: its surface cells and its seeded sample), reported apart;
2. graspopt's ``graspnet_scores`` per grasp, for the 100 grasps of an object in one call (median
   of rounds), and one grasp per call (median over the first 20 grasps);
3. beside them, the ``time_score_s`` graspnetAPI's own ``get_grasp_score`` took on the same grasps,
   as recorded in the rows: **a cross-run comparison** (GraspNet ran in another process, with its
   pinned numpy 1.23.4, on this 2-core shared machine), so the ratio is indicative; and the
   reference median of 0.058 s a grasp measured on GraspNet's own code for the issue. Target:
   at least 100× faster per grasp than 0.058 s;
4. a whole ``validate_graspnet`` run of the table (both objects: SDFs, meshes, the model, the
   exact-mesh audit), wall time.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from common import fmt_time, markdown_table, median_seconds

from graspopt.io import read_sdf
from graspopt.research.conventions import DexNetSdf, graspnet_scores
from graspopt.research.validation import validate_graspnet

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "validation"
TABLE = DATA / "graspnet-dev.json"
GRASPNET_MEDIAN_S = 0.058
"""GraspNet's median time per grasp, measured on its own code (the issue's reference)."""
TARGET_RATIO = 100.0


def main() -> int:
    rows = json.loads(TABLE.read_text())
    by_object: dict[str, list[dict]] = defaultdict(list)
    for row in rows:
        by_object[row["mesh"].split(".")[0]].append(row)
    table = []
    ratios = []
    for stem, group in sorted(by_object.items()):
        start = time.perf_counter()
        grid = read_sdf(DATA / "graspnet-dev" / f"{stem}.sdf.gz")
        t_read = time.perf_counter() - start
        start = time.perf_counter()
        model = DexNetSdf(grid, group[0]["sdf"]["np_random_seed"])
        t_model = time.perf_counter() - start
        grasps = np.array([r["grasp"] for r in group])
        batch = median_seconds(lambda m=model, g=grasps: graspnet_scores(m, g), repeat=7) / len(
            grasps
        )
        single = statistics.median(
            median_seconds(lambda m=model, g=g: graspnet_scores(m, g), repeat=3)
            for g in grasps[:20]
        )
        theirs = [r["time_score_s"] for r in group]
        scoring = [r["time_score_s"] for r in group if r["score"] > 0]
        ratio = GRASPNET_MEDIAN_S / batch
        ratios.append(ratio)
        table.append(
            [
                stem,
                len(group),
                fmt_time(t_read),
                fmt_time(t_model),
                fmt_time(batch),
                fmt_time(single),
                fmt_time(statistics.median(theirs)),
                fmt_time(statistics.median(scoring)),
                f"{statistics.median(theirs) / batch:,.0f}×",
                f"{ratio:,.0f}×",
            ]
        )
    header = [
        "object",
        "grasps",
        "SDF read (once)",
        "SDF model (once)",
        "graspopt, per grasp in a batch",
        "graspopt, one grasp a call",
        "GraspNet median (rows)",
        "GraspNet median, scoring rows",
        "rows / batch (cross-run)",
        "0.058 s / batch",
    ]
    print(markdown_table(header, table))
    start = time.perf_counter()
    results = validate_graspnet(TABLE)
    t_validate = time.perf_counter() - start
    statuses: dict[str, int] = defaultdict(int)
    for v in results:
        statuses[v.status] += 1
    print(
        f"\nvalidate_graspnet of the whole table ({len(results)} rows, {len(by_object)} objects): "
        f"{t_validate:.2f} s; " + ", ".join(f"{n} {s}" for s, n in statuses.items())
    )
    worst = min(ratios)
    print(
        f"target: >= {TARGET_RATIO:.0f}x faster than {GRASPNET_MEDIAN_S} s a grasp: {worst:,.0f}x"
    )
    return 0 if worst >= TARGET_RATIO else 1


if __name__ == "__main__":
    sys.exit(main())
