"""``graspopt plan MESH``: optimised grasps on a 3-D mesh, parallel jaws or fingertips.

A SHAPE that names a mesh file (.obj, .stl, .ply, .glb, .gltf, .off) switches ``graspopt plan``
from polygons to meshes: ``--gripper jaws`` (the default for a mesh) climbs the certified quality
of a parallel-jaw gripper from the sampler's grasps (:func:`graspopt.mesh.ascend_jaws`),
``--fingers N`` places N fingertips on the surface (:func:`graspopt.mesh.ascend_fingertips`).
The mesh modules load SciPy and trimesh, so they are imported when the command runs.
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

from ..errors import InvalidGraspError
from ..mesh._objects import MESH_SUFFIXES
from ._arguments import count_up_to, mesh_table, nonnegative_number, positive_number, seed_value
from ._output import print_table

GRIPPERS_3D = ("jaws",)
"""The ``--gripper`` of a mesh (``--fingers`` chooses fingertips)."""

POLYGON_ONLY = {
    "search": "candidates",
    "method": None,
    "lam": None,
    "jaw_width": None,
    "finger_length": None,
    "plot": None,
    "json": False,
}
"""The polygon options (with their defaults) that a mesh refuses."""

MESH_DEFAULTS: dict[str, Any] = {
    "contact": "hard",
    "seeds": 20,
    "seed": 0,
    "rounds": 30,
    "scale": 1.0,
}
"""The mesh options' defaults (None on the parser, so that a polygon can refuse them)."""

MESH_OPTIONS = ("fingers", "out", "torsion", "pool", "progress", *MESH_DEFAULTS)

MAX_POOL = 1_000_000
POOL_FACTOR = 100
"""The default pool: a hundred samples a seed (certified Q of a sample costs tens of
microseconds; jaw samples cost more, their ray casts and collision checks)."""

MAX_SEEDS = 10_000
MAX_ROUNDS = 10_000


def is_mesh(shape: str) -> bool:
    """Whether SHAPE names a mesh file (by its suffix): a mesh switches plan to 3-D."""
    return os.path.splitext(shape)[1].lower() in MESH_SUFFIXES


def add_mesh_plan_options(cmd: argparse.ArgumentParser) -> None:
    """The options of ``graspopt plan MESH`` (a group of their own)."""
    g = cmd.add_argument_group(
        "3-D planning (SHAPE a mesh file: " + ", ".join(MESH_SUFFIXES) + ")",
        "Optimised grasps, every one re-evaluated and certified: --gripper jaws (the default) "
        "climbs Q from the sampler's parallel-jaw grasps, --fingers N places N fingertips on the "
        "surface. --norm, --mu and --max-opening apply; the polygon's other options do not.",
    )
    g.add_argument(
        "--fingers",
        type=count_up_to(5, minimum=2),
        default=None,
        metavar="N",
        help="fingertips: this many contacts on the surface (default: jaws)",
    )
    g.add_argument(
        "--contact",
        choices=("hard", "soft"),
        default=None,
        help="fingertips: point contacts or soft fingers (default hard; jaws are soft fingers)",
    )
    g.add_argument(
        "--torsion",
        type=nonnegative_number,
        default=None,
        metavar="M",
        help="soft fingers' torsional friction, metres (default: the jaw gripper's, 0.002)",
    )
    g.add_argument(
        "--seeds",
        type=count_up_to(MAX_SEEDS),
        default=None,
        help=f"grasps climbed (default {MESH_DEFAULTS['seeds']})",
    )
    g.add_argument(
        "--pool",
        type=count_up_to(MAX_POOL),
        default=None,
        help="sample this many grasps and climb the best --seeds of them (default 100 x --seeds)",
    )
    g.add_argument(
        "--seed",
        type=seed_value,
        default=None,
        help=f"the random seed (default {MESH_DEFAULTS['seed']})",
    )
    g.add_argument(
        "--rounds",
        type=count_up_to(MAX_ROUNDS),
        default=None,
        help=f"the most steps per grasp (default {MESH_DEFAULTS['rounds']})",
    )
    g.add_argument(
        "--scale",
        type=positive_number,
        default=None,
        help="multiplies the mesh's coordinates into metres (default 1)",
    )
    g.add_argument(
        "--out", type=mesh_table, default=None, help="write the grasps as a table (.parquet, .csv)"
    )
    g.add_argument("--progress", action="store_true", help="show a progress bar on stderr")


def check_polygon_options(args: argparse.Namespace) -> None:
    """A polygon refuses the mesh options (before any work)."""
    for name in MESH_OPTIONS:
        if getattr(args, name) not in (None, False):
            raise InvalidGraspError(f"--{name} is for a mesh SHAPE ({', '.join(MESH_SUFFIXES)})")
    if args.gripper in GRIPPERS_3D:
        raise InvalidGraspError(
            f"--gripper {args.gripper} is for a mesh SHAPE; a polygon takes two-jaw or three-jaw"
        )


def _checked_mesh_args(args: argparse.Namespace) -> None:
    """A mesh refuses the polygon-only options and grippers (before the mesh is read)."""
    if args.gripper not in (None, *GRIPPERS_3D):
        raise InvalidGraspError(
            f"--gripper {args.gripper} is a polygon's; a mesh takes --gripper jaws or --fingers N"
        )
    if args.gripper is not None and args.fingers is not None:
        raise InvalidGraspError("give --gripper jaws or --fingers N, not both")
    for name, default in POLYGON_ONLY.items():
        if getattr(args, name) != default:
            raise InvalidGraspError(f"--{name.replace('_', '-')} is for a polygon SHAPE")
    seeds = MESH_DEFAULTS["seeds"] if args.seeds is None else args.seeds
    if args.pool is not None and args.pool < seeds:
        raise InvalidGraspError(f"--pool {args.pool} must be at least --seeds {seeds}")


def run_mesh_plan(args: argparse.Namespace) -> int:
    """Run ``graspopt plan MESH``; exit 0 when a force-closure grasp was found, else 1."""
    _checked_mesh_args(args)
    for name, default in MESH_DEFAULTS.items():
        if getattr(args, name) is None:
            setattr(args, name, default)
    from ..mesh._gripper import ParallelJawGripper
    from ..mesh._objects import load_object

    gripper_args: dict[str, Any] = {"mu": args.mu}
    if args.max_opening is not None:
        gripper_args["max_opening"] = args.max_opening
    if args.torsion is not None:
        gripper_args["torsion"] = args.torsion
    try:
        gripper = ParallelJawGripper(**gripper_args)
    except InvalidGraspError as exc:
        raise InvalidGraspError(f"the gripper options: {exc}") from exc
    obj = load_object(args.shape, scale=args.scale)
    if args.fingers is None:
        table, quality, seconds, what = _plan_jaws(obj, gripper, args)
    else:
        table, quality, seconds, what = _plan_fingertips(obj, gripper, args)
    values = [r.value for r in quality]
    order = sorted(range(len(values)), key=lambda i: -values[i])
    print(
        f"{obj!r}: {what}, norm={args.norm}, mu={args.mu:g}, {len(values)} grasps from seed "
        f"{args.seed} in {seconds:.2f} s (every Q certified by the exact method)"
    )
    rows = [
        (
            str(rank),
            str(i),
            f"{quality[i].value:.6g}",
            f"[{quality[i].lower:.6g}, {quality[i].upper:.6g}]",
            f"{table['seed_q'].iloc[i]:.6g}",
            str(int(table["steps"].iloc[i])),
        )
        for rank, i in enumerate(order[:10], 1)
    ]
    print_table(("rank", "grasp", "Q", "bracket", "seed Q", "steps"), rows)
    if args.out is not None:
        from ..mesh._dataset import write_table

        write_table(
            table,
            args.out,
            gripper=gripper if args.fingers is None else None,
            extra={"seed": args.seed, "scale": args.scale, "norm": args.norm, "planner": what},
        )
        print(f"{len(table)} grasps -> {args.out}")
    return 0 if max(values) > 0 else 1


def pool_size(args: argparse.Namespace) -> int:
    """``--pool``, else :data:`POOL_FACTOR` times ``--seeds``."""
    return int(args.pool) if args.pool is not None else POOL_FACTOR * args.seeds


def _plan_jaws(obj: Any, gripper: Any, args: argparse.Namespace) -> tuple[Any, Any, float, str]:
    from ..mesh._jaw_ascent import ascend_jaws
    from ..mesh._jaw_seeds import top_jaw_seeds
    from ..mesh._labels import poses_frame

    start = time.perf_counter()
    seeds, _ = top_jaw_seeds(
        obj, gripper, args.seeds, pool=pool_size(args), seed=args.seed, norm=args.norm
    )
    if len(seeds) == 0:
        raise InvalidGraspError(
            f"the sampler found no parallel-jaw grasp of {obj.name} within the opening "
            f"{gripper.max_opening:g} m"
        )
    result = ascend_jaws(
        obj, gripper, seeds, norm=args.norm, rounds=args.rounds, progress=args.progress
    )
    table = poses_frame(result.poses)
    _add_quality(table, result.quality, result.seed_quality, result.steps)
    return table, result.quality, time.perf_counter() - start, "parallel jaws"


def _plan_fingertips(
    obj: Any, gripper: Any, args: argparse.Namespace
) -> tuple[Any, Any, float, str]:
    import pandas as pd

    from ..mesh._fingertips import ascend_fingertips

    result = ascend_fingertips(
        obj,
        args.fingers,
        args.seeds,
        seed=args.seed,
        norm=args.norm,
        contact=args.contact,
        mu=args.mu,
        torsion=gripper.torsion,
        rounds=args.rounds,
        pool=pool_size(args),
        progress=args.progress,
    )
    columns: dict[str, Any] = {}
    for j in range(args.fingers):
        columns[f"face{j + 1}"] = result.faces[:, j]
        for k, axis in enumerate("xyz"):
            columns[f"p{j + 1}_{axis}"] = result.points[:, j, k]
        for k, axis in enumerate("xyz"):
            columns[f"n{j + 1}_{axis}"] = result.normals[:, j, k]
    table = pd.DataFrame(columns)
    _add_quality(table, result.quality, result.seed_quality, result.steps)
    return table, result.quality, result.seconds, f"{args.fingers} {args.contact} fingertips"


def _add_quality(table: Any, quality: Any, seed_quality: Any, steps: Any) -> None:
    table.insert(0, "grasp_id", range(len(table)))
    table["q"] = [r.value for r in quality]
    table["q_lower"] = [r.lower for r in quality]
    table["q_upper"] = [r.upper for r in quality]
    table["force_closure"] = [bool(r.force_closure) for r in quality]
    table["seed_q"] = [r.value for r in seed_quality]
    table["steps"] = steps


__all__ = ["add_mesh_plan_options", "check_polygon_options", "is_mesh", "run_mesh_plan"]
