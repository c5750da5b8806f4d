"""3-D planning: optimised jaws and fingertips against best-of-N random sampling and DFC's surrogate.

Run from the repository root::

    .venv/bin/python benchmarks/bench_plan3d.py                       # every mesh of ../shared/meshes
    .venv/bin/python benchmarks/bench_plan3d.py --meshes fuze.obj,soup.stl --large 10000

Each mesh is scaled so that its largest extent is ``--size`` metres (0.15: what the default
parallel-jaw gripper, 85 mm open, can hold across its narrow side); every Q is the certified Q1 of
the exact method (λ = 1/ρ², μ = 0.5, 8-edge pyramids), in one run and on one core:

1. **Jaws** (two soft fingers, torsion 2 mm): ``top_jaw_seeds`` (the sampler's best 20 distinct
   grasps of a pool of ``--pool``) climbed by ``ascend_jaws``, against the best of N random samples
   (``sample_grasps``, each labelled; N = ``--small`` and ``--large``) and against the best of the
   random samples drawn in the ascent's own wall time (the first k of the N, k from the measured
   time per sample). Target (issue 22): at least the best of 10,000 in a tenth of their time.
2. **Fingertips** (n = 3, 4 hard contacts): ``ascend_fingertips`` from 20 uniform surface seeds,
   and from the best 20 of ``--tip-pool`` random sets (``pool=``), each against the best of N
   random sets of surface points drawn in its own wall time; and against DFC's
   surrogate ascent (``objective="surrogate"``: −‖G·n‖² by the same optimiser from the same
   seeds), both scored by the true certified Q1; the two distributions (median and best of the 20
   returned grasps, and how many are force closure).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from common import markdown_table

import graspopt
from graspopt.mesh import (
    ParallelJawGripper,
    RayCaster,
    ascend_fingertips,
    ascend_jaws,
    close_jaws,
    load_object,
    sample_grasps,
    top_jaw_seeds,
)
from graspopt.mesh._fingertips import surface_seeds
from graspopt.mesh._jaw_ascent import soft_pair

MESHES = Path(__file__).resolve().parents[2] / "shared" / "meshes"
SEEDS = 20
MU = 0.5


def scaled(path: Path, size: float) -> Any:
    """The mesh with its largest extent ``size`` metres."""
    raw = load_object(path)
    return load_object(path, scale=size / float(np.max(np.ptp(raw.vertices, axis=0))))


def best_prefix(values: np.ndarray, seconds: float, budget: float) -> float:
    """The best of the first k values, k the number drawn in ``budget`` at the measured rate."""
    k = max(1, min(len(values), int(len(values) * budget / seconds)))
    return float(np.max(values[:k]))


def random_jaws(
    obj: Any, gripper: ParallelJawGripper, n: int, seed: int
) -> tuple[np.ndarray, float]:
    """The certified Q1 of n sampled jaw grasps (in the sampler's order) and the wall time."""
    start = time.perf_counter()
    caster = RayCaster(obj.vertices, obj.faces)
    poses = sample_grasps(obj, gripper, n, seed=seed, caster=caster).poses
    jaws = close_jaws(obj, caster, poses.centers, poses.axes, gripper.max_opening)
    grasps = [soft_pair(obj, gripper, jaws, i, MU, 8) for i in range(len(poses))]
    values = np.array([r.value for r in graspopt.quality_many(grasps, "l1")])
    return values, time.perf_counter() - start


def optimised_jaws(
    obj: Any, gripper: ParallelJawGripper, pool: int, seed: int
) -> tuple[float, float]:
    """The best certified Q1 of the jaw ascent from the pool's top seeds, and the wall time."""
    start = time.perf_counter()
    seeds, _ = top_jaw_seeds(obj, gripper, SEEDS, pool=pool, seed=seed)
    result = ascend_jaws(obj, gripper, seeds, rounds=40)
    return max(r.value for r in result.quality), time.perf_counter() - start


def random_tips(obj: Any, fingers: int, n: int, seed: int) -> tuple[np.ndarray, float]:
    """The certified Q1 of n random sets of surface points, and the wall time."""
    start = time.perf_counter()
    faces, bary = surface_seeds(obj, n, fingers, np.random.default_rng(seed))
    points = np.einsum("gfk,gfkd->gfd", bary, obj.local_triangles[faces])
    normals = -obj.face_normals[faces]
    grasps = [
        graspopt.Grasp(p, nn, MU, edges=8, lam=obj.lam, center=np.zeros(3))
        for p, nn in zip(points, normals, strict=True)
    ]
    values = np.array([r.value for r in graspopt.quality_many(grasps, "l1")])
    return values, time.perf_counter() - start


def jaw_rows(obj: Any, args: argparse.Namespace) -> list[list[str]]:
    gripper = ParallelJawGripper(mu=MU)
    best, seconds = optimised_jaws(obj, gripper, args.pool, args.seed)
    row = [obj.name, f"{best:.5f}", f"{seconds:.1f}"]
    for n in (args.small, args.large):
        values, t = random_jaws(obj, gripper, n, args.seed + 1)
        if len(values) == 0:
            row += ["—", "—", "—", "—"]
            continue
        row += [
            f"{values.max():.5f} ({len(values)} in {t:.1f} s)",
            f"{best / values.max():.3f}",
            f"{seconds / t:.3f}",
            f"{best / best_prefix(values, t, seconds):.3f}",
        ]
    print(" | ".join(row), flush=True)
    return [row]


def tip_rows(obj: Any, args: argparse.Namespace) -> list[list[str]]:
    rows = []
    for fingers in (3, 4):
        ours = ascend_fingertips(obj, fingers, SEEDS, seed=args.seed, mu=MU, rounds=args.rounds)
        dfc = ascend_fingertips(
            obj, fingers, SEEDS, seed=args.seed, mu=MU, rounds=args.rounds, objective="surrogate"
        )
        picked = ascend_fingertips(
            obj, fingers, SEEDS, seed=args.seed, mu=MU, rounds=args.rounds, pool=args.tip_pool
        )
        q_ours = np.array([r.value for r in ours.quality])
        q_dfc = np.array([r.value for r in dfc.quality])
        q_picked = max(r.value for r in picked.quality)
        row = [
            obj.name,
            str(fingers),
            f"{np.median(q_ours):.4f} / {q_ours.max():.4f} / {int((q_ours > 0).sum())}",
            f"{np.median(q_dfc):.4f} / {q_dfc.max():.4f} / {int((q_dfc > 0).sum())}",
            f"{q_ours.max() / max(q_dfc.max(), 1e-300):.2f}",
            f"{ours.seconds:.1f}",
            f"{q_picked:.4f} in {picked.seconds:.1f} s",
        ]
        for n in (args.small, args.large):
            values, t = random_tips(obj, fingers, n, args.seed + 1)
            row += [
                f"{values.max():.4f} in {t:.1f} s",
                f"{q_ours.max() / best_prefix(values, t, ours.seconds):.2f}",
                f"{q_picked / best_prefix(values, t, picked.seconds):.2f}",
            ]
        print(" | ".join(row), flush=True)
        rows.append(row)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--meshes", default=None, help="comma-separated file names (default all)")
    parser.add_argument(
        "--jaw-meshes", default=None, help="the meshes of the jaw table (default all)"
    )
    parser.add_argument("--size", type=float, default=0.15)
    parser.add_argument("--small", type=int, default=1000)
    parser.add_argument("--large", type=int, default=10_000)
    parser.add_argument("--pool", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--tip-pool", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", choices=("jaws", "fingertips"), default=None)
    args = parser.parse_args()
    names = args.meshes.split(",") if args.meshes else sorted(p.name for p in MESHES.iterdir())
    names = [n for n in names if n != "README.md"]
    jaw_names = args.jaw_meshes.split(",") if args.jaw_meshes else names
    objects = {n: scaled(MESHES / n, args.size) for n in names}
    graspopt.quality(graspopt.examples.sphere_tetrahedron())  # (imports and the kernel, once)
    if args.only != "jaws":
        tips: list[list[str]] = []
        for name in names:
            tips += tip_rows(objects[name], args)
        head = [
            "mesh",
            "n",
            "Q1 ascent: median / best / FC of 20",
            "Q1 of DFC surrogate: median / best / FC",
            "best ratio",
            "ascent s",
            f"best Q1, ascent from the top 20 of {args.tip_pool:,}",
        ]
        for n in (args.small, args.large):
            head += [f"best of {n:,} random", "ratio at same time", "top-seeded ratio"]
        print("\n### Fingertips\n\n" + markdown_table(head, tips))
    if args.only != "fingertips":
        jaws: list[list[str]] = []
        for name in jaw_names:
            jaws += jaw_rows(objects[name], args)
        head = ["mesh", "Q1 ascent (20 seeds)", "ascent s"]
        for n in (args.small, args.large):
            head += [f"best of {n:,} random", "Q ratio", "time ratio", "Q ratio at same time"]
        print("\n### Jaws\n\n" + markdown_table(head, jaws))


if __name__ == "__main__":
    main()
