"""The ``graspopt plan`` subcommand and the planning part of ``graspopt demo``."""

from __future__ import annotations

import argparse
from typing import Any

from ..core._grasp import MAX_FRICTION
from ..methods import METHODS
from ..planning._grippers import Gripper, ThreeJawGripper, TwoJawGripper
from ..planning._planner import SEARCHES, Plan, plan
from ..plot._plans import plot_plan
from ._arguments import Number, figure_path, nonnegative_number, positive_integer, positive_number
from ._output import print_json
from ._plan3d_command import add_mesh_plan_options, check_polygon_options, is_mesh, run_mesh_plan


def _gripper_of_args(args: argparse.Namespace) -> Gripper:
    if args.gripper == "two-jaw":
        return TwoJawGripper(max_opening=args.max_opening, jaw_width=args.jaw_width, mu=args.mu)
    return ThreeJawGripper(finger_length=args.finger_length, mu=args.mu)


def format_plan(result: Plan, top: int | None = None) -> str:
    """A plain-text table of a plan's candidates, best first, with its notes."""
    rows = [("rank", "kind", "theta deg", "Q", "feasible", "source", "reason")]
    shown = result.candidates if top is None else result.candidates[:top]
    for i, c in enumerate(shown, 1):
        rows.append(
            (
                str(i),
                c.kind,
                f"{c.orientation_deg:.3f}",
                f"{c.value:.6f}",
                "yes" if c.feasible else "no",
                c.source,
                c.reason,
            )
        )
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    lines = [
        f"{result.gripper.name} gripper, mu={result.gripper.mu:g}, norm={result.norm}, "
        f"method={result.method}, search={result.search}: {result.object.n}-vertex polygon, "
        f"lam={result.object.lam:.6g}, {len(result.candidates)} candidates "
        f"in {result.seconds * 1e3:.1f} ms"
    ]
    lines += [f"note: {n}" for n in result.notes]
    for row in [rows[0], tuple("-" * w for w in widths), *rows[1:]]:
        lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
    if top is not None and len(result.candidates) > top:
        lines.append(f"... {len(result.candidates) - top} more")
    best = result.best
    lines.append("no feasible grasp" if best is None else f"best: {best!r}")
    return "\n".join(lines)


def _run_plan(args: argparse.Namespace) -> int:
    if is_mesh(args.shape):
        return run_mesh_plan(args)
    check_polygon_options(args)
    args.gripper = args.gripper or "two-jaw"
    result = plan(
        args.shape,
        _gripper_of_args(args),
        norm=args.norm,
        search=args.search,
        method=args.method,
        lam=args.lam,
    )
    if args.plot:
        plot_plan(result, path=args.plot)
    if args.json:
        print_json(result.to_dict(), indent=2)
    else:
        print(format_plan(result, args.top))
        if args.plot:
            print(f"figure written to {args.plot}")
    return 0 if result.best is not None else 1


def add_plan_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``graspopt plan SHAPE ...`` on the ``graspopt`` subparsers."""
    cmd = subparsers.add_parser(
        "plan",
        help="plan grasps of a polygon with a two-jaw or three-jaw gripper (paper §5), or "
        "optimised grasps of a mesh (jaws or fingertips)",
        description="Rank the grasps of a polygon (a JSON, WKT or GeoJSON file) by "
        "Ferrari & Canny's Q: the critical orientations of a rotating-calipers sweep and the "
        "vertex configurations between them (the paper's §5), or the best orientation in each "
        "interval (--search continuous). A SHAPE that is a mesh file plans in 3-D instead "
        "(see the 3-D options below).",
        epilog="exit status: 0 when a grasp is feasible (for a mesh: a force-closure grasp was "
        "found), 1 when none is, 2 for bad usage or a polygon or mesh that cannot be read.",
    )
    cmd.add_argument(
        "shape",
        metavar="SHAPE",
        help="polygon file (.json coordinates or GeoJSON, .wkt, .geojson), or a mesh file",
    )
    cmd.add_argument(
        "--gripper",
        choices=("two-jaw", "three-jaw", "jaws"),
        default=None,
        help="the gripper (default: two-jaw for a polygon; jaws, parallel jaws, for a mesh)",
    )
    cmd.add_argument("--norm", choices=("l1", "linf"), default="l1", help="the force bound")
    cmd.add_argument(
        "--search",
        choices=SEARCHES,
        default="candidates",
        help="the paper's candidates, or the best orientation of each interval",
    )
    cmd.add_argument(
        "--method",
        default=None,
        choices=sorted(METHODS),
        help="quality method (default: the library's default)",
    )
    cmd.add_argument(
        "--mu", type=Number(0.0, MAX_FRICTION), default=0.5, help="friction coefficient"
    )
    cmd.add_argument(
        "--lam",
        type=nonnegative_number,
        default=None,
        help="torque weight (default 1/rho^2)",
    )
    cmd.add_argument(
        "--max-opening",
        type=positive_number,
        default=None,
        help="two-jaw and a mesh's jaws: the widest opening (default: none; jaws 0.085)",
    )
    cmd.add_argument(
        "--jaw-width",
        type=positive_number,
        default=None,
        help="two-jaw: each jaw's extent (default: unbounded)",
    )
    cmd.add_argument(
        "--finger-length",
        type=positive_number,
        default=None,
        help="three-jaw: each jaw's length (default: unbounded)",
    )
    cmd.add_argument(
        "--top",
        type=positive_integer,
        default=None,
        help="show only the best N candidates (default: all)",
    )
    cmd.add_argument(
        "--plot",
        metavar="OUT.png",
        type=figure_path,
        default=None,
        help="draw the best grasp into this file (any format matplotlib saves)",
    )
    cmd.add_argument("--json", action="store_true", help="print the plan as JSON")
    add_mesh_plan_options(cmd)
    cmd.set_defaults(run=_run_plan)
    return cmd


__all__ = ["add_plan_command", "format_plan"]
