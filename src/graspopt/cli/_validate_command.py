"""``graspopt validate``: check Q values from hull-based tools and say why they differ.

Exit status: 0 when every row matches or is explained, 1 when a row stays unexplained, cannot be
read or fails (the others are still reported), 2 for bad usage or a file that cannot be read.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from typing import Any

from ..methods import METHODS
from ..methods._hull import HULL_POINT_LIMIT
from ..research.conventions import ATOL, CONVENTIONS, RTOL
from ..research.validation import (
    SECOND_OPINION_POINTS,
    Validation,
    counts,
    format_report,
    read_table,
    validate,
    write_report,
)
from ._arguments import (
    count_up_to,
    nonnegative_number,
    output_table,
    scheduler_address,
    worker_count,
)
from ._output import one_line, print_json, progress_wanted

GRASPNET = "graspnet"
"""``--convention graspnet``: a table of GraspNet-1Billion scores (not Q values)."""


def _is_graspnet_table(path: str) -> bool:
    """Whether every row of the table is a GraspNet row (a ``grasp`` and a ``mesh``, no contacts)."""
    from ..io import read_records

    rows = read_records(path)
    return bool(rows) and all(
        isinstance(r, dict) and "grasp" in r and "mesh" in r and "points" not in r for r in rows
    )


def run_validate(args: argparse.Namespace) -> int:
    """Validate the table and print (and write) the report."""
    if args.convention is None and _is_graspnet_table(args.table):
        args.convention = GRASPNET  # (rows of GraspNet scores: nothing else reads them)
    if args.convention == GRASPNET:
        from ..research.validation import validate_graspnet

        return _print_report(validate_graspnet(args.table), args)
    records = read_table(args.table)
    results = validate(
        records,
        args.convention,
        rtol=args.rtol,
        atol=args.atol,
        method=args.method,
        hypotheses=not args.no_hypotheses,
        pairs=not args.no_pairs,
        second_opinion=args.second_opinion,
        client=args.scheduler,
        processes=args.processes,
        progress=progress_wanted(args.progress, len(records)),
    )
    return _print_report(results, args)


def _print_report(results: list[Validation], args: argparse.Namespace) -> int:
    """Print (and write) the report; the exit status."""
    if args.json:
        print_json([v.row_dict() for v in results])
    else:
        print(format_report([_printable(v) for v in results]))
    if args.out:
        print(f"report: {write_report(results, args.out)}", file=sys.stderr)
    tally = counts(results)
    return 1 if any(tally.get(s) for s in ("unexplained", "unreadable", "error")) else 0


def _printable(validation: Validation) -> Validation:
    """A row whose id and message print on one line (their control characters escaped)."""
    return replace(validation, id=one_line(validation.id), message=one_line(validation.message))


def add_validate_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``graspopt validate``."""
    p = subparsers.add_parser(
        "validate",
        help="check Q values from GraspIt!, Dex-Net or other hull-based tools and explain mismatches",
        description="Read grasps with the Q another tool reported (JSON, CSV or Parquet; the "
        "schema and the tools' field names: graspopt.research.validation._fields) and report, per "
        "row, graspopt's exact Q of the tool's own wrench set, an independent hull where it is "
        "small, and match / explained (with a stable cause id) / unexplained / unreadable.",
        epilog="exit status: 0 when every row matches or is explained, 1 when a row stays "
        "unexplained, cannot be read or fails (the others are still reported), 2 for bad usage "
        "or a table that cannot be read.",
    )
    p.add_argument("table", metavar="TABLE", help="a .json, .csv or .parquet validation table")
    p.add_argument(
        "--convention",
        default=None,
        choices=sorted([*CONVENTIONS, GRASPNET]),
        help="read every row with this tool's preset (default: each row's source, else graspopt); "
        "graspnet: a table of GraspNet-1Billion scores, each row naming its mesh, whose OBJ and "
        "SDF files sit in the folder named like the table without its suffix (--rtol, --atol, "
        "--method, the hypotheses, --processes and --scheduler do not apply to it; a table whose "
        "rows all have a grasp and a mesh and no points is read so by default)",
    )
    p.add_argument("--rtol", type=nonnegative_number, default=RTOL, help="relative match tolerance")
    p.add_argument("--atol", type=nonnegative_number, default=ATOL, help="absolute match tolerance")
    p.add_argument(
        "--method", default="exact", choices=sorted(METHODS), help="graspopt's method for ours"
    )
    p.add_argument(
        "--no-hypotheses",
        action="store_true",
        help="do not try convention hypotheses on rows no tool rule explains",
    )
    p.add_argument("--no-pairs", action="store_true", help="do not try pairs of hypotheses")
    p.add_argument(
        "--second-opinion",
        type=count_up_to(HULL_POINT_LIMIT, minimum=0),
        default=SECOND_OPINION_POINTS,
        metavar="N",
        help="largest independent hull (points) computed on every row; 0: none "
        f"(default {SECOND_OPINION_POINTS})",
    )
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument(
        "--out",
        type=output_table,
        default=None,
        metavar="FILE",
        help="write the report (.csv, .json, .parquet)",
    )
    p.add_argument(
        "--processes", type=worker_count, default=None, metavar="N", help="worker processes"
    )
    p.add_argument(
        "--scheduler",
        type=scheduler_address,
        default=None,
        metavar="tcp://HOST:8786",
        help='run on this Dask scheduler (pip install "graspopt[dask]")',
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: when stderr is a terminal)",
    )
    p.set_defaults(run=run_validate)
    return p


__all__ = ["add_validate_command", "run_validate"]
