"""``graspopt quality``: score grasps from a file or from the command line.

Exit status: 0 when every grasp was evaluated, 1 when some could not be read or evaluated (their
rows say ``error`` and why; the others are reported), 2 for bad usage or an unreadable file.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..core._grasp import GRASP_FIELDS
from ..errors import InvalidGraspError
from ..io import read_grasps, write_records
from ..io._grasp_files import GraspTable, grasp_from_record
from ..methods import METHODS, QualityBatch, quality_many
from ..methods._pipeline import failed_result
from ..research.validation._scoring import needs_conventions, score_records
from ..research.validation._tables import read_table
from ._arguments import (
    json_value,
    norm_names,
    output_table,
    relative_gap,
    solver_name,
    worker_count,
)
from ._output import one_line, print_json, print_table, progress_wanted

INLINE_FIELDS = GRASP_FIELDS
"""The grasp fields that can be given inline (``--points '[[1, 0], [-1, 0]]'`` ...): all of them."""


def _inline_grasp(args: argparse.Namespace) -> GraspTable:
    record = {k: getattr(args, k) for k in INLINE_FIELDS if getattr(args, k) is not None}
    return GraspTable([args.id], [grasp_from_record(record, "the command line")], [0])


def _options(args: argparse.Namespace) -> dict[str, Any]:
    options: dict[str, Any] = {}
    if args.solver is not None:
        options["solver"] = args.solver
    if args.tol is not None:
        options["tol"] = args.tol
    return options


def _output_rows(
    table: GraspTable, n_records: int, norm: str, batch: QualityBatch, method: str
) -> list[dict[str, Any]]:
    """One output row per record of the file, in file order (unreadable records included)."""
    by_record = dict(zip(table.rows, zip(table.ids, batch, strict=True), strict=True))
    rows = []
    for k in range(n_records):
        if k in by_record:
            name, result = by_record[k]
        else:
            name = table.error_ids.get(k, str(k))
            result = failed_result(norm, method, table.errors[k])
        rows.append(_row(name, result))
    return rows


def _row(name: str, result: Any) -> dict[str, Any]:
    """One output row; an error row has no verdict (``force_closure`` is ``None``)."""
    row = {"id": name, **result.summary(), "message": result.details.get("error", "")}
    if row["status"] == "error":
        row["force_closure"] = None
    return row


def _grasp_count(table: GraspTable) -> int:
    return len(table.grasps) + len(table.errors)


def run_quality(args: argparse.Namespace) -> int:
    """Evaluate the grasps and print (or write) one row per grasp and norm."""
    if args.file is None and args.points is None:
        raise InvalidGraspError(
            "give a FILE of grasps, or a grasp inline with --points and --normals"
        )
    if args.file is not None:
        records = read_table(args.file, reported_required=False)
        if needs_conventions(records):  # a tool's rows: each in its tool's wrench set
            return _write_output(args, _tool_rows(args, records))
    table = read_grasps(args.file) if args.file is not None else _inline_grasp(args)
    if table.ignored:
        ignored = ", ".join(map(one_line, table.ignored))
        print(f"graspopt: note: fields ignored: {ignored}", file=sys.stderr)
    rows: list[dict[str, Any]] = []
    for norm in args.norm:
        batch = quality_many(
            table.grasps,
            norm,
            args.method,
            ids=table.ids,
            errors="record",
            processes=args.processes,
            progress=progress_wanted(args.progress, len(table.grasps)),
            **_options(args),
        )
        rows += _output_rows(table, _grasp_count(table), norm, batch, args.method)
    return _write_output(args, rows)


def _tool_rows(args: argparse.Namespace, records: list[Any]) -> list[dict[str, Any]]:
    """Rows that state a tool's conventions, scored through their presets (one at a time)."""
    rows = []
    for norm in args.norm:
        for name, result in score_records(records, norm, args.method, **_options(args)):
            rows.append(_row(name, result))
    return rows


def _write_output(args: argparse.Namespace, rows: list[dict[str, Any]]) -> int:
    if args.out:
        write_records(rows, args.out)
        print(f"results: {args.out}", file=sys.stderr)
    elif args.json:
        print_json(rows)
    else:
        _print_rows(rows)
    return 1 if any(r["status"] == "error" for r in rows) else 0


CLOSURE_WORDS = {True: "yes", False: "no", None: "undecided"}
"""How the table prints a force-closure verdict (``None``: a run stopped across the tolerance)."""


def _print_rows(rows: list[dict[str, Any]]) -> None:
    header = ("id", "norm", "Q", "lower", "upper", "force closure", "status", "ms")
    lines = [
        (
            r["id"],
            r["norm"],
            f"{r['value']:.6g}",
            f"{r['lower']:.6g}",
            f"{r['upper']:.6g}",
            "" if r["status"] == "error" else CLOSURE_WORDS[r["force_closure"]],
            r["status"] + (f": {r['message']}" if r["message"] else ""),
            f"{r['seconds'] * 1e3:.2f}",
        )
        for r in rows
    ]
    print_table(header, lines)


def add_quality_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``graspopt quality``."""
    p = subparsers.add_parser(
        "quality",
        help="evaluate grasps from a file (JSON, CSV, Parquet) or given inline",
        description="Score grasps with graspopt's quality measures. A FILE holds one grasp per "
        "record in graspopt.io's schema (points, normals, mu, contact, cone, edges, lam, center, "
        "torsion, tangent, id); rows that name a source or state a tool's conventions (the "
        "validation-table schema) are scored in that tool's wrench set.",
        epilog="exit status: 0 when every grasp was evaluated, 1 when some rows could not be "
        "(reported as errors, the others still; with --json their numbers are null and the "
        "message says why), 2 for bad usage (an unknown --solver or --norm included) or an "
        "unreadable file.",
    )
    p.add_argument("file", nargs="?", default=None, metavar="FILE", help=".json, .csv or .parquet")
    p.add_argument(
        "--norm", type=norm_names, default="l1", help="l1, linf, or both as l1,linf (default l1)"
    )
    p.add_argument("--method", default="exact", choices=sorted(METHODS), help="the method")
    p.add_argument(
        "--solver",
        type=solver_name,
        default=None,
        help="an installed backend for the method's programs (see graspopt.available_solvers())",
    )
    p.add_argument(
        "--tol",
        type=relative_gap,
        default=None,
        help="the exact method's relative gap (default: 1e-10 for pyramids, 1e-6 for cones)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument(
        "--out",
        type=output_table,
        default=None,
        metavar="FILE",
        help="write .csv, .json or .parquet",
    )
    p.add_argument(
        "--processes",
        type=worker_count,
        default=None,
        metavar="N",
        help="local worker processes (-1: all CPUs; default: in-process)",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: when stderr is a terminal)",
    )
    inline = p.add_argument_group("a grasp given inline (JSON values)")
    for name in INLINE_FIELDS:
        inline.add_argument(
            f"--{name}", type=json_value, default=None, metavar="JSON", help=f"the grasp's {name}"
        )
    inline.add_argument("--id", default="grasp", help="the inline grasp's name")
    p.set_defaults(run=run_quality)
    return p


__all__ = ["add_quality_command", "run_quality"]
