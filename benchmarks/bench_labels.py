"""Mesh labels: μ* per grasp, exact cones against pyramids, robust quality against one label.

Run from the repository root::

    .venv/bin/python benchmarks/bench_labels.py            # the benchmarks page's tables
    .venv/bin/python benchmarks/bench_labels.py --quick    # 60 grasps a mesh

On the meshes with face (pad) contacts where labelling was slow (``fuze.obj`` at scale 1,
``featuretype.STL`` at scale 0.01, from ``../shared/meshes`` when it is there, else the ones of
``examples/meshes`` that exist), one core, in one run:

1. μ* of each distinct grasp on its own (``mu_star_of`` of one grasp: the closed form for two
   soft fingers, else the friction-margin program and its certified bracket), the largest and
   the median time. Target: every grasp under 50 ms.
2. ``label_grasps`` with exact cones against the same grasps with 8-edge pyramids
   (``cone="pyramid"``), total wall time. Target: at most 2×.
3. ``robust_quality`` with Dex-Net's preset (25 samples) against one label of the same grasps,
   per grasp. Target: at most 10×.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from graspopt.mesh import (
    ParallelJawGripper,
    RayCaster,
    close_jaws,
    label_grasps,
    load_object,
    mesh_grasps,
    robust_quality,
    sample_grasps,
)
from graspopt.mesh._labels import mu_star_of

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared" / "meshes"
MESHES = (("fuze.obj", 1.0), ("featuretype.STL", 0.01))
TARGET_MU_MS, TARGET_PYRAMID_RATIO, TARGET_ROBUST_RATIO = 50.0, 2.0, 10.0


def mesh_path(name: str) -> Path | None:
    """The mesh from the shared folder, else from the examples, else None."""
    for folder in (SHARED, ROOT / "examples" / "meshes"):
        if (folder / name).exists():
            return folder / name
    return None


def timed(call, *args, **kwargs):  # type: ignore[no-untyped-def]
    """``call``'s result and wall time in seconds."""
    start = time.perf_counter()
    out = call(*args, **kwargs)
    return out, time.perf_counter() - start


def mu_star_times(obj, caster, poses, gripper) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Seconds of μ* of each distinct grasp of ``poses``, one at a time."""
    jaws = close_jaws(obj, caster, poses.centers, poses.axes, gripper.max_opening)
    items = [m for m in mesh_grasps(obj, jaws, poses.frames(), gripper) if m is not None]
    seen: set[bytes] = set()
    times = []
    for m in items:
        key = m.grasp.points.tobytes() + m.grasp.normals.tobytes()
        if key in seen:
            continue
        seen.add(key)
        times.append(timed(mu_star_of, [m], "exact")[1])
    return np.array(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    n = 60 if args.quick else 200
    gripper = ParallelJawGripper()
    rows = []
    for name, scale in MESHES:
        path = mesh_path(name)
        if path is None:
            print(f"({name}: not on this machine, skipped)")
            continue
        obj = load_object(path, scale=scale)
        caster = RayCaster(obj.vertices, obj.faces)
        poses = sample_grasps(obj, gripper, n, seed=1, caster=caster).poses
        mu_times = mu_star_times(obj, caster, poses, gripper)
        exact, t_exact = timed(label_grasps, obj, poses, gripper, caster=caster)
        _, t_pyramid = timed(label_grasps, obj, poses, gripper, caster=caster, cone="pyramid")
        _, t_robust = timed(robust_quality, obj, poses, gripper, caster=caster)
        faces = int((exact.contact1.eq("face") | exact.contact2.eq("face")).sum())
        rows.append((name, scale, len(poses), faces, mu_times, t_exact, t_pyramid, t_robust))
    print(f"1. μ* of each distinct grasp alone; target under {TARGET_MU_MS:.0f} ms")
    print("| mesh | scale | grasps | with a face contact | μ* median | μ* largest |")
    print("|---|---|---|---|---|---|")
    for name, scale, count, faces, mu_times, *_ in rows:
        print(
            f"| {name} | {scale:g} | {count} | {faces} | {np.median(mu_times) * 1e3:.1f} ms | "
            f"{mu_times.max() * 1e3:.1f} ms |"
        )
    print(
        f"\n2. label_grasps, exact cones against 8-edge pyramids; target ≤ {TARGET_PYRAMID_RATIO}×"
    )
    print("| mesh | grasps | exact cones | pyramids | ratio |")
    print("|---|---|---|---|---|")
    for name, _, count, _, _, t_exact, t_pyramid, _ in rows:
        print(
            f"| {name} | {count} | {t_exact:.2f} s | {t_pyramid:.2f} s | {t_exact / t_pyramid:.2f}× |"
        )
    print(
        f"\n3. robust quality (Dex-Net preset, 25 samples) against one label; target ≤ "
        f"{TARGET_ROBUST_RATIO}×"
    )
    print("| mesh | grasps | label, ms per grasp | robust, ms per grasp | ratio |")
    print("|---|---|---|---|---|")
    for name, _, count, _, _, t_exact, _, t_robust in rows:
        print(
            f"| {name} | {count} | {t_exact / count * 1e3:.1f} | {t_robust / count * 1e3:.1f} | "
            f"{t_robust / t_exact:.1f}× |"
        )


if __name__ == "__main__":
    main()
