"""The ``graspopt simulate`` subcommand: simulated trials of a grasp table in MuJoCo.

The simulation modules import MuJoCo, trimesh and pandas; they are imported by the command when it
runs, not when the parser is built (``--help`` stays light).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..errors import GraspOptError, InvalidGraspError
from ..sim._settings import MAX_TIMESTEP, Physics, Protocol
from ._arguments import Number, count_up_to, mesh_table, positive_number, seed_value
from ._mesh_commands import (
    SCALE_HELP,
    _add_gripper_options,
    _gripper_of_args,
    _label_scale,
    check_same_object,
    read_grasp_table,
)
from ._output import one_line, print_table, progress_wanted
from ._research_commands import _add_scale_out

MAX_CHUNK = 10_000
"""The most grasps in one task of ``simulate --chunk``."""

SIMULATE_EPILOG = """exit status: 0 when every grasp was simulated (held or not), 1 when
--check-timestep finds that more than the stated fraction of outcomes change at half the
timestep, 2 for bad usage, an unreadable mesh, or a grasp table that cannot be read (empty, not
CSV or Parquet, a pose column missing or holding something other than finite numbers, a grasp_id
that is not a whole number or is repeated: the message names the file, the column and the row),
or whose --scale conflicts with the table's."""


def _trial_settings(args: argparse.Namespace) -> tuple[Physics, Protocol]:
    physics, protocol = Physics(), Protocol()
    try:
        if args.timestep is not None:
            least = max(physics.contact_timeconst, 2 * args.timestep)  # (MuJoCo's floor)
            physics = replace(physics, timestep=args.timestep, contact_timeconst=least)
        changes = {
            k: getattr(args, k)
            for k in ("grip_force", "density", "tugs")
            if getattr(args, k) is not None
        }
        return physics, replace(protocol, **changes)
    except GraspOptError as exc:
        raise InvalidGraspError(f"the simulation options: {exc}") from exc


def _summary(obj_name: str, table: Any, seconds: float, where: str, mu: float) -> None:
    n = len(table)
    busy = float(table.t_cpu.sum())  # (CPU seconds: what the trials cost a core, however shared)
    per_core = n / busy if busy > 0 else float("inf")
    print(
        f"{obj_name}: simulated {n} grasps in {seconds:.2f} s ({n / seconds:.1f} grasps/s on "
        f"{where}; {per_core:.1f} grasps/s per core) "
        f"at mu = {mu:g}, {table.attrs.get('parts', '?')} convex parts, "
        f"mass {table.attrs.get('mass', float('nan')):.4g} kg"
    )
    gripped = table.gripped
    print_table(
        ("held", "gripped after closing", "initial contact", "median slip (mm, held)"),
        [
            (
                f"{int(table.held.sum())}/{n}",
                f"{int(gripped.sum())}/{n}",
                f"{int(table.initial_contact.sum())}",
                f"{1e3 * table.slip[table.held].median():.3g}" if table.held.any() else "-",
            )
        ],
    )


def _run_simulate(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    physics, protocol = _trial_settings(args)
    grasps, _, info = read_grasp_table(args.grasps)
    if os.path.isfile(args.mesh):  # (a missing mesh is the trial's error, named as it is)
        check_same_object(info["objects"], Path(args.mesh).stem, args.grasps)
    scale = _label_scale(args.scale, info, args.grasps)
    gripper = _gripper_of_args(args, info["gripper"])
    from ..mesh._dataset import write_table
    from ..sim._dataset import simulate_table

    processes = args.processes if args.processes != -1 else (os.cpu_count() or 1)
    chunks = -(-len(grasps) // args.chunk)
    try:
        table = simulate_table(
            args.mesh,
            grasps,
            gripper,
            scale=scale,
            physics=physics,
            protocol=protocol,
            seed=args.seed,
            chunk=args.chunk,
            processes=args.processes,
            client=args.scheduler,
            progress=progress_wanted(args.progress, chunks),
            max_parts=args.max_parts,
        )
    except InvalidGraspError as exc:
        raise InvalidGraspError(f"{one_line(args.grasps)}: {exc}") from exc
    extra = {
        "scale": scale,
        "seed": args.seed,
        "mu": gripper.mu,
        "physics": physics.as_dict(),
        "protocol": protocol.as_dict(),
    }
    write_table(table, args.out, gripper=gripper, extra=extra)
    name = str(grasps["object"].iloc[0]) if "object" in grasps.columns else args.mesh
    where = "a Dask cluster" if args.scheduler else f"{processes or 1} process(es)"
    _summary(one_line(name), table, time.perf_counter() - start, where, gripper.mu)
    print(f"-> {args.out} (joins the label table on object, grasp_id)")
    if args.check_timestep:
        return _timestep_check(args, grasps, gripper, scale, physics, protocol, table)
    return 0


def _timestep_check(
    args: argparse.Namespace,
    grasps: Any,
    gripper: Any,
    scale: float,
    physics: Physics,
    protocol: Protocol,
    table: Any,
) -> int:
    """Run the grasps again at half the timestep; status 1 if too many outcomes change."""
    import numpy as np

    from ..sim._dataset import simulate_table
    from ..sim._simulate import CONVERGENCE_FRACTION

    halved = simulate_table(
        args.mesh,
        grasps,
        gripper,
        scale=scale,
        physics=physics.halved(),
        protocol=protocol,
        seed=args.seed,
        chunk=args.chunk,
        processes=args.processes,
        client=args.scheduler,
        max_parts=args.max_parts,
    )
    changed = float(np.mean(table.held.to_numpy() != halved.held.to_numpy()))
    verdict = "passed" if changed <= CONVERGENCE_FRACTION else "FAILED"
    print(
        f"timestep check {verdict}: at {physics.timestep / 2:g} s instead of "
        f"{physics.timestep:g} s, {changed:.1%} of the outcomes change (allowed: "
        f"{CONVERGENCE_FRACTION:.0%}); held {table.held.mean():.1%} -> {halved.held.mean():.1%}"
    )
    return 0 if changed <= CONVERGENCE_FRACTION else 1


def add_sim_command(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``simulate``."""
    p = sub.add_parser(
        "simulate",
        help="simulate grasps in MuJoCo: close, lift, shake; held or not, and the slip",
        description="Simulate each grasp of a table in MuJoCo (pip install 'graspopt[sim]'): "
        "the object as its convex decomposition (CoACD, cached), the table's parallel-jaw gripper "
        "placed open at the pose, closed under a force limit, lifted against gravity and shaken. "
        "Write one row per grasp (held, slip, ...) that joins the label table on object and "
        "grasp_id, and print the throughput. The friction is the table's gripper's (--mu).",
        epilog=SIMULATE_EPILOG,
    )
    p.add_argument("mesh", help="the OBJ, STL, PLY or GLB file the grasps were sampled on")
    p.add_argument("grasps", help="a grasp table written by graspopt sample (or label)")
    p.add_argument(
        "--out", type=mesh_table, required=True, help="the results table (.parquet or .csv)"
    )
    p.add_argument("--scale", type=positive_number, default=None, help=SCALE_HELP["label"])
    p.add_argument("--seed", type=seed_value, default=0, help="the seed of the shakes")
    p.add_argument(
        "--grip-force",
        type=Number(0.0, 1e5, above=True),
        default=None,
        metavar="N",
        help=f"newtons each finger closes with (default {Protocol().grip_force:g})",
    )
    p.add_argument(
        "--density",
        type=Number(0.0, 1e5, above=True),
        default=None,
        metavar="KG_M3",
        help=f"the object's density (default {Protocol().density:g})",
    )
    p.add_argument(
        "--tugs",
        type=count_up_to(100, minimum=0),
        default=None,
        help=f"linear and angular tugs of the shake, each (default {Protocol().tugs})",
    )
    p.add_argument(
        "--timestep",
        type=Number(0.0, MAX_TIMESTEP, above=True),
        default=None,
        metavar="S",
        help=f"MuJoCo's timestep in seconds (default {Physics().timestep:g}; the contacts' time "
        f"constant, {Physics().contact_timeconst:g} s, is raised to twice a longer one)",
    )
    p.add_argument(
        "--check-timestep",
        action="store_true",
        help="simulate again at half the timestep and report the outcomes that change",
    )
    p.add_argument(
        "--max-parts",
        type=count_up_to(64),
        default=12,
        help="the most convex parts of the object's decomposition (1: its convex hull, at once)",
    )
    p.add_argument(
        "--chunk", type=count_up_to(MAX_CHUNK), default=16, help="grasps per parallel task"
    )
    _add_scale_out(p)
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: when stderr is a terminal)",
    )
    _add_gripper_options(p, defaults=False)
    p.set_defaults(run=_run_simulate)
