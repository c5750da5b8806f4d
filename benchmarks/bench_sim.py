"""Simulated grasps per second per core (graspopt.sim, MuJoCo) on the shared meshes.

Run from the repository root::

    .venv/bin/python benchmarks/bench_sim.py                       # 100 grasps a mesh
    .venv/bin/python benchmarks/bench_sim.py --n 30 --check        # and the timestep check
    .venv/bin/python benchmarks/bench_sim.py --meshes DIR          # another folder of meshes

For each mesh of the folder (default ``../shared/meshes`` beside the repository), scaled so that
its largest extent is 10 cm (the two meshes in metres, ``bunny.ply`` and ``fuze.obj``, as they are),
it samples ``n`` grasps (the default gripper, seed 0), decomposes the object (CoACD, once: the
time is that of the cache when the decomposition was made before) and runs one trial per grasp in
one process. Per core is grasps per CPU second of the trials (``t_cpu``): the machine is shared,
so wall time also counts other processes' turns; the wall-time rate is shown beside it. Target:
at least 20 grasps per second per core on every mesh. ``--check`` also runs the grasps at half
the timestep and reports the fraction of outcomes that change (allowed: 5 %).
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import mujoco
import numpy as np

from graspopt.mesh import ParallelJawGripper, load_object, sample_grasps
from graspopt.sim import Physics, Protocol, convex_parts, simulate_grasps
from graspopt.sim._simulate import CONVERGENCE_FRACTION

ROOT = Path(__file__).resolve().parent.parent
MESHES = ROOT.parent / "shared" / "meshes"
IN_METRES = {"bunny.ply", "fuze.obj"}
SIZE = 0.1
TARGET = 20.0
SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".off")


def scale_of(path: Path) -> float:
    """1 for the meshes in metres, else the factor that makes the largest extent SIZE metres."""
    if path.name in IN_METRES:
        return 1.0
    return SIZE / float(np.max(load_object(path).mesh.extents))


def run(path: Path, n: int, check: bool) -> dict[str, object]:
    scale = scale_of(path)
    obj = load_object(path, scale=scale)
    gripper = ParallelJawGripper()
    start = time.perf_counter()
    parts = convex_parts(obj)
    t_parts = time.perf_counter() - start
    found = sample_grasps(obj, gripper, n, seed=0)
    table = simulate_grasps(obj, found.poses, gripper, parts=parts)
    row: dict[str, object] = {
        "mesh": path.name,
        "scale": scale,
        "parts": len(parts),
        "t_parts": t_parts,
        "grasps": len(table),
        "per_core": len(table) / table.t_cpu.sum() if len(table) else float("nan"),
        "wall": len(table) / table.t_sim.sum() if len(table) else float("nan"),
        "held": table.held.mean() if len(table) else float("nan"),
        "mass": table.attrs["mass"],
    }
    if check and len(table):
        halved = simulate_grasps(obj, found.poses, gripper, parts=parts, physics=Physics().halved())
        row["changed"] = float(np.mean(table.held.to_numpy() != halved.held.to_numpy()))
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100, help="grasps a mesh")
    parser.add_argument("--meshes", type=Path, default=MESHES, help="a folder of meshes")
    parser.add_argument("--check", action="store_true", help="the timestep-halving check too")
    args = parser.parse_args()
    paths = sorted(p for p in args.meshes.iterdir() if p.suffix.lower() in SUFFIXES)
    physics, protocol = Physics(), Protocol()
    print(
        f"graspopt.sim on {len(paths)} meshes of {args.meshes}, {args.n} grasps each, one "
        f"process; MuJoCo {mujoco.__version__}, {platform.machine()}, timestep "
        f"{physics.timestep:g} s, {protocol.duration:.2f} s simulated a trial; target {TARGET:g} "
        "grasps/s per core"
    )
    head = "| mesh | scale | parts | decomposition s | grasps | per core /s | wall /s | held | mass kg |"
    rule = "|---|---|---|---|---|---|---|---|---|"
    if args.check:
        head, rule = head + " changed at dt/2 |", rule + "---|"
    print(head)
    print(rule)
    rows = []
    for path in paths:
        r = run(path, args.n, args.check)
        rows.append(r)
        line = (
            f"| {r['mesh']} | {r['scale']:.4g} | {r['parts']} | {r['t_parts']:.1f} | "
            f"{r['grasps']} | {r['per_core']:.1f} | {r['wall']:.1f} | {r['held']:.2f} | "
            f"{r['mass']:.3g} |"
        )
        if args.check:
            line += f" {r.get('changed', float('nan')):.1%} |"
        print(line, flush=True)
    rates = [float(r["per_core"]) for r in rows if r["grasps"]]
    total = sum(int(r["grasps"]) for r in rows)  # type: ignore[call-overload]
    print()
    print(
        f"slowest {min(rates):.1f}, median {np.median(rates):.1f} grasps/s per core over "
        f"{total} grasps; target {TARGET:g}: {'met' if min(rates) >= TARGET else 'NOT met'}"
    )
    if args.check:
        changed = sum(float(r["changed"]) * int(r["grasps"]) for r in rows if "changed" in r)  # type: ignore[call-overload]
        worst = max(rows, key=lambda r: float(r.get("changed", 0.0)))  # type: ignore[arg-type]
        overall = changed / total if total else float("nan")
        print(
            f"timestep check: {overall:.1%} of all {total} outcomes change at half the step "
            f"(allowed {CONVERGENCE_FRACTION:.0%}: {'passed' if overall <= CONVERGENCE_FRACTION else 'FAILED'}); "
            f"the most on one mesh: {float(worst['changed']):.1%} ({worst['mesh']})"  # type: ignore[arg-type]
        )


if __name__ == "__main__":
    main()
