"""The ``graspopt sample`` and ``graspopt label`` subcommands (parallel-jaw grasps on meshes)."""

from __future__ import annotations

import argparse
import time
from dataclasses import fields

from ..mesh._dataset import read_table, write_table
from ..mesh._gripper import ParallelJawGripper
from ..mesh._labels import label_grasps, poses_frame, poses_from_frame
from ..mesh._objects import load_object
from ..mesh._raycast import ENGINES, RayCaster
from ..mesh._robust import DEXNET, Perturbation, robust_quality
from ..mesh._sampler import REJECT_REASONS, sample_grasps
from ._output import print_table

GRIPPER_OPTIONS = {f.name: f.default for f in fields(ParallelJawGripper)}


def _add_object_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("mesh", help="an OBJ, STL, PLY or GLB file")
    p.add_argument("--scale", type=float, default=1.0, help="to metres (0.001 for millimetres)")
    p.add_argument("--engine", choices=ENGINES, default="auto", help="ray casting engine")


def _add_gripper_options(p: argparse.ArgumentParser, defaults: bool) -> None:
    g = p.add_argument_group("gripper (metres)")
    for name, default in GRIPPER_OPTIONS.items():
        shown = f" (default {default})" if defaults else " (default: the grasp file's)"
        g.add_argument(f"--{name.replace('_', '-')}", type=float, default=None, help=name + shown)


def _gripper_of_args(
    args: argparse.Namespace, base: ParallelJawGripper | None
) -> ParallelJawGripper:
    given = {k: getattr(args, k) for k in GRIPPER_OPTIONS if getattr(args, k) is not None}
    start = {f.name: getattr(base, f.name) for f in fields(ParallelJawGripper)} if base else {}
    return ParallelJawGripper(**{**start, **given})


def _run_sample(args: argparse.Namespace) -> int:
    obj = load_object(args.mesh, scale=args.scale)
    gripper = _gripper_of_args(args, None)
    caster = RayCaster(obj.vertices, obj.faces, args.engine)
    found = sample_grasps(
        obj, gripper, args.n, seed=args.seed, approach_angles=args.approach_angles, caster=caster
    )
    table = poses_frame(found.poses)
    table.insert(0, "grasp_id", range(len(table)))
    table.insert(0, "object", obj.name)
    table["width"] = found.width
    write_table(table, args.out, gripper=gripper, extra={"seed": args.seed, "scale": args.scale})
    print(
        f"{obj!r}: kept {len(table)} of {args.n} asked from {found.candidates} candidates "
        f"in {found.seconds:.2f} s ({caster.engine} rays) -> {args.out}"
    )
    rows = [(k, str(v), REJECT_REASONS.get(k, "")) for k, v in found.rejects.most_common()]
    if rows:
        print_table(("rejected", "count", "why"), rows)
    return 0 if len(table) == args.n else 1


def _run_label(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    grasps, info = read_table(args.grasps)
    scale = args.scale if args.scale != 1.0 else float(info.get("scale", 1.0))
    obj = load_object(args.mesh, scale=scale)
    gripper = _gripper_of_args(args, info.get("gripper"))
    caster = RayCaster(obj.vertices, obj.faces, args.engine)
    poses = poses_from_frame(grasps)
    table = label_grasps(obj, poses, gripper, mu=args.mu_label, cone=args.cone, caster=caster)
    if args.robust:
        import pandas as pd

        perturbation = Perturbation(**{**DEXNET.__dict__, "samples": args.samples})
        robust = robust_quality(
            obj, poses, gripper, perturbation=perturbation, seed=args.seed, caster=caster
        )
        table = pd.concat([table, robust], axis=1)
    write_table(table, args.out, gripper=gripper, extra={"scale": scale})
    seconds = time.perf_counter() - start
    ok = table.status == "ok"
    print(
        f"{obj!r}: labelled {len(table)} grasps in {seconds:.2f} s "
        f"({len(table) / seconds:.0f} grasps/s) -> {args.out}"
    )
    print_table(
        ("contacts found", "force closure", "median Q1", "median Q-inf", "median mu*"),
        [
            (
                f"{int(ok.sum())}/{len(table)}",
                f"{int(table.force_closure.sum())}",
                f"{table.q1[ok].median():.6g}",
                f"{table.qinf[ok].median():.6g}",
                f"{table.mu_star[ok].median():.6g}",
            )
        ],
    )
    if args.plot:
        from ..plot._meshes import plot_mesh_grasps

        plot_mesh_grasps(obj, table, gripper, top=args.top, path=args.plot)
        print(f"figure -> {args.plot}")
    return 0 if bool(ok.all()) else 1


def add_mesh_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``sample`` and ``label``."""
    p = sub.add_parser("sample", help="sample antipodal parallel-jaw grasps on a mesh")
    _add_object_options(p)
    p.add_argument("--n", type=int, default=100, help="grasps to keep (default 100)")
    p.add_argument("--out", required=True, help="grasp table (.parquet or .csv)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--approach-angles", type=int, default=8, help="per closing axis (default 8)")
    _add_gripper_options(p, defaults=True)
    p.set_defaults(run=_run_sample)

    q = sub.add_parser("label", help="label grasps on a mesh: Q1, Q-inf, force closure, mu*")
    _add_object_options(q)
    q.add_argument("grasps", help="a grasp table written by graspopt sample")
    q.add_argument("--out", required=True, help="label table (.parquet or .csv)")
    q.add_argument("--mu-label", type=float, default=None, help="friction (default the gripper's)")
    q.add_argument("--cone", choices=("exact", "pyramid"), default="exact")
    q.add_argument("--robust", action="store_true", help="add the robust quality (Dex-Net preset)")
    q.add_argument("--samples", type=int, default=DEXNET.samples, help="robust samples per grasp")
    q.add_argument("--seed", type=int, default=0, help="seed of the robust samples")
    q.add_argument("--plot", default=None, help="save a figure of the best grasps (PNG)")
    q.add_argument("--top", type=int, default=10, help="grasps in the figure")
    _add_gripper_options(q, defaults=False)
    q.set_defaults(run=_run_label)
