"""Meshes: sample and label 1,000 grasps on the bunny; robust quality; GraspNet's μ-grid labels.

Run from the repository root::

    .venv/bin/python benchmarks/bench_mesh.py            # the README tables
    .venv/bin/python benchmarks/bench_mesh.py --quick    # 200 grasps

It measures, in one run and on one core:

1. ``load_object`` + ``sample_grasps`` + ``label_grasps`` (Q1, Q∞, μ*) of 1,000 grasps on
   ``examples/meshes/bunny.ply`` (16,301 faces, an open scan), with each ray engine installed
   (Embree, NumPy), and where the time goes. Target: under 10 s.
2. ``robust_quality`` with Dex-Net's preset (25 samples). Target: under 50 ms a grasp.
3. GraspNet-1Billion's label — the smallest μ in {0.2, 0.4, …, 1.2} at which Dex-Net's
   two-contact force-closure test passes, the contacts found again for each μ — re-implemented
   from its description, against graspopt's μ* computed once and rounded up to the same grid, on
   the same grasps: time ratio and agreement of the rounded labels. The antipodal μ (Dex-Net's test
   in closed form) rounded the same way checks the re-implementation; μ* can be lower than it
   (soft fingers resist part of the load by torsion), so some labels differ by design.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from graspopt.mesh import (
    ParallelJawGripper,
    RayCaster,
    antipodal_mu,
    close_jaws,
    embree_available,
    label_grasps,
    load_object,
    robust_quality,
    sample_grasps,
)

BUNNY = Path(__file__).resolve().parent.parent / "examples" / "meshes" / "bunny.ply"
GRID = np.round(np.arange(0.2, 1.21, 0.2), 10)
TARGET_S, TARGET_ROBUST_MS = 10.0, 50.0


def pipeline(n: int, engine: str) -> dict[str, float]:
    """Wall time of load + sample + label of ``n`` grasps, and its parts."""
    start = time.perf_counter()
    obj = load_object(BUNNY)
    gripper = ParallelJawGripper()
    caster = RayCaster(obj.vertices, obj.faces, engine)
    t_load = time.perf_counter() - start
    found = sample_grasps(obj, gripper, n, seed=0, caster=caster)
    table = label_grasps(obj, found.poses, gripper, caster=caster)
    total = time.perf_counter() - start
    return {
        "grasps": len(table),
        "total": total,
        "load": t_load,
        "sample": found.seconds,
        "contacts": table.t_contacts.sum(),
        "q1": table.t_q1.sum(),
        "qinf": table.t_qinf.sum(),
        "mu_star": table.t_mu_star.sum(),
        "candidates": found.candidates,
        "table": table,  # type: ignore[dict-item]
    }


def dexnet_force_closure(points: np.ndarray, normals: np.ndarray, mu: float) -> bool:
    """Dex-Net's two-contact test: the line between the contacts inside both friction cones."""
    if np.allclose(points[0], points[1]):
        return False
    for k, other in ((0, 1), (1, 0)):
        diff = points[other] - points[k]
        proj = abs(normals[k] @ diff) / np.linalg.norm(normals[k])
        if np.arccos(min(1.0, proj / np.linalg.norm(diff))) > np.arctan(mu):
            return False
    return True


def graspnet_labels(obj, caster, table, gripper) -> tuple[np.ndarray, float]:  # type: ignore[no-untyped-def]
    """GraspNet's μ-grid label, one grasp and one μ at a time; inf where no μ passes."""
    start = time.perf_counter()
    centers = table[["cx", "cy", "cz"]].to_numpy()
    axes = table[["ax", "ay", "az"]].to_numpy()
    out = np.full(len(table), np.inf)
    for i in range(len(table)):
        for mu in GRID:
            jaws = close_jaws(obj, caster, centers[i : i + 1], axes[i : i + 1], gripper.max_opening)
            if jaws.ok[0] and dexnet_force_closure(jaws.points[0], jaws.normals[0], mu):
                out[i] = mu
                break
    return out, time.perf_counter() - start


def program_grid_labels(obj, caster, table, gripper) -> tuple[np.ndarray, float]:  # type: ignore[no-untyped-def]
    """The same grid, with the soft-finger contacts and the force-closure program at each μ."""
    from graspopt.mesh import mesh_grasps, poses_from_frame
    from graspopt.programs._closure import CLOSURE_LP_TOL, closure_margin

    start = time.perf_counter()
    poses = poses_from_frame(table)
    out = np.full(len(table), np.inf)
    for i in range(len(table)):
        for mu in GRID:
            p = poses.take(slice(i, i + 1))
            jaws = close_jaws(obj, caster, p.centers, p.axes, gripper.max_opening)
            (item,) = mesh_grasps(obj, jaws, p.frames(), gripper, mu=mu)
            if item is not None and closure_margin(item.grasp) > CLOSURE_LP_TOL:
                out[i] = mu
                break
    return out, time.perf_counter() - start


def round_up(mu: np.ndarray) -> np.ndarray:
    """The smallest grid value at which a grasp with this μ* is force closure (μ > μ*)."""
    idx = np.searchsorted(GRID, mu, side="right")
    return np.where(idx < len(GRID), GRID[np.minimum(idx, len(GRID) - 1)], np.inf)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    n = 200 if args.quick else 1000
    engines = (["embree"] if embree_available() else []) + ["numpy"]
    print(
        f"1. sample + label {n} grasps on the bunny (16,301 faces), one core; target {TARGET_S} s"
    )
    print(
        "| ray engine | grasps | total s | load | sample | contacts | Q1 | Q∞ | μ* | candidates |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    runs = {}
    for engine in engines:
        r = pipeline(n, engine)
        runs[engine] = r
        print(
            f"| {engine} | {r['grasps']} | {r['total']:.2f} | {r['load']:.2f} | {r['sample']:.2f} | "
            f"{r['contacts']:.2f} | {r['q1']:.2f} | {r['qinf']:.2f} | {r['mu_star']:.3f} | "
            f"{r['candidates']} |"
        )
    table = runs[engines[0]]["table"]
    obj = load_object(BUNNY)
    gripper = ParallelJawGripper()
    caster = RayCaster(obj.vertices, obj.faces, engines[0])
    print()
    m = 100 if args.quick else 200
    poses = table.head(m)
    from graspopt.mesh import poses_from_frame

    start = time.perf_counter()
    robust = robust_quality(obj, poses_from_frame(poses), gripper, caster=caster)
    per = (time.perf_counter() - start) / m * 1e3
    print(
        f"2. robust quality, Dex-Net preset (25 samples), {m} grasps; target {TARGET_ROBUST_MS} ms"
    )
    print("| ms per grasp | mean P(force closure) | mean robust Q1 / Q1 |")
    print("|---|---|---|")
    ratio = float(np.mean(robust.robust_mean / poses.q1))
    print(f"| {per:.1f} | {robust.robust_p_fc.mean():.3f} | {ratio:.3f} |")
    print()
    grid, t_grid = graspnet_labels(obj, caster, table, gripper)
    program, t_program = program_grid_labels(obj, caster, table, gripper)
    start = time.perf_counter()
    again = label_grasps(obj, poses_from_frame(table), gripper, caster=caster)
    t_ours = time.perf_counter() - start
    ours_mu_only = again.t_contacts.sum() + again.t_mu_star.sum()
    mine = round_up(again.mu_star.to_numpy())
    anti = round_up(
        antipodal_mu(
            again[[f"p{k}_{c}" for k in (1, 2) for c in "xyz"]].to_numpy().reshape(-1, 2, 3),
            again[[f"n{k}_{c}" for k in (1, 2) for c in "xyz"]].to_numpy().reshape(-1, 2, 3),
        )
    )
    print(f"3. GraspNet's μ-grid labels against μ* rounded up to the grid, {len(table)} grasps")
    print("| method | seconds | ratio | agreement with the grid labels |")
    print("|---|---|---|---|")
    print(
        f"| GraspNet grid (6 closings + Dex-Net test per μ) | {t_grid:.2f} | 1.0x (baseline) | — |"
    )
    print(
        f"| graspopt μ* (one batched closing, closed form) | {ours_mu_only:.3f} | "
        f"{t_grid / ours_mu_only:.0f}x faster | {np.mean(mine == grid):.3f} |"
    )
    print(
        f"| grid with soft fingers and the force-closure program | {t_program:.2f} | "
        f"{t_program / t_grid:.1f}x the grid's time | μ* rounded agrees: "
        f"{np.mean(mine == program):.3f} |"
    )
    print(
        f"| graspopt full labels (Q1, Q∞, μ*) | {t_ours:.2f} | {t_ours / t_grid:.1f}x the grid's "
        "time (it also computes Q1 and Q∞) | — |"
    )
    print(
        f"| antipodal μ rounded (the re-implementation's check) | — | — | {np.mean(anti == grid):.3f} |"
    )
    lower = np.mean(mine < grid)
    print(
        f"\nμ* rounds to a lower grid value than GraspNet's label for {lower:.1%} of the grasps "
        "(torsion of the soft fingers); never higher: "
        f"{bool(np.all(mine <= grid))}"
    )


if __name__ == "__main__":
    main()
