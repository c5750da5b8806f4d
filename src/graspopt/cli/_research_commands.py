"""The research commands of ``graspopt``: ``compare`` and ``validate``.

``compare`` runs solver studies; ``validate`` is :mod:`graspopt.cli._validate_command`.

:func:`add_research_commands` registers both on the ``graspopt`` parser; errors are
:class:`~graspopt.GraspOptError` and are printed by :func:`graspopt.cli.main` without a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..core._forcesets import as_force_set
from ..errors import InvalidGraspError
from ..io._rows import FORMATS, read_records
from ..methods._sampled import MAX_DIRECTIONS
from ..research.study import (
    MAX_SUITE_COUNT,
    SUCCESS_RTOL,
    SUITE_PATTERNS,
    export,
    format_summary,
    run_study,
    suite,
    summarize,
)
from ._arguments import (
    Number,
    Numbers,
    count_up_to,
    nonnegative_number,
    scheduler_address,
    seed_value,
    study_table,
    worker_count,
)
from ._output import progress_wanted
from ._validate_command import add_validate_command


def _scale_out(args: argparse.Namespace) -> dict[str, Any]:
    return {"client": args.scheduler, "processes": args.processes}


def _run_compare(args: argparse.Namespace) -> int:
    from ..research.study import plan_runs

    if Path(args.suite.strip()).suffix.lower() in FORMATS:
        read_records(args.suite.strip())  # (an unreadable file fails before any work)
    norms = [n.strip() for n in args.norms.split(",")]
    for norm in norms:
        as_force_set(norm)
    the_suite = suite(args.suite, count=args.count, seed=args.seed)
    methods = args.methods.split(",")
    solvers = args.solvers.split(",") if args.solvers else None
    runs = plan_runs(
        the_suite,
        norms=norms,
        methods=methods,
        solvers=solvers or [None],
        tolerances=args.tol or [None],
        directions=args.directions,
    )
    print(
        f"suite {the_suite.name}: {len(the_suite)} grasps, {len(runs)} runs "
        f"({', '.join(methods)} × {', '.join(solvers or ['default solver'])} × {', '.join(norms)})",
        file=sys.stderr,
    )
    table = run_study(
        the_suite,
        norms=norms,
        methods=methods,
        solvers=solvers,
        tolerances=args.tol,
        directions=args.directions,
        reference=args.reference,
        progress=progress_wanted(args.progress, len(runs)),
        **_scale_out(args),
    )
    summary = summarize(table, rtol=args.rtol)
    print(format_summary(summary))
    errors = int((table["status"] == "error").sum())
    if errors:
        first = table.loc[table["status"] == "error", "message"].iloc[0]
        print(f"\n{errors} run(s) failed; first: {first}", file=sys.stderr)
    if args.out:
        print(f"results: {_export(table, args.out)}", file=sys.stderr)
    if args.summary_out:
        print(f"summary: {_export(summary, args.summary_out)}", file=sys.stderr)
    return 1 if errors else 0


def _export(table: Any, path: str) -> Path:
    """:func:`~graspopt.research.study.export`, a failure to write (a full disk) named."""
    try:
        return export(table, path)
    except OSError as exc:
        raise InvalidGraspError(f"{path}: cannot be written ({exc.strerror or exc})") from None


def _add_scale_out(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--processes",
        type=worker_count,
        default=None,
        metavar="N",
        help="local worker processes (-1: all CPUs; default: in-process)",
    )
    parser.add_argument(
        "--scheduler",
        type=scheduler_address,
        default=None,
        metavar="tcp://HOST:8786",
        help='run on this Dask scheduler (pip install "graspopt[dask]")',
    )


def add_compare_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``graspopt compare``."""
    p = subparsers.add_parser(
        "compare",
        help="compare methods and solvers over a suite of grasps; print a summary table",
        description="Run suite × norms × methods × solvers × tolerances and print a "
        "qpbenchmark-style summary (success rate, shifted geometric mean of time normalised to "
        "the best, error percentiles against the exact reference).",
        epilog="exit status: 0 when every run succeeded, 1 when some failed (reported, the "
        "others still), 2 for bad usage or an unreadable suite file.",
    )
    p.add_argument(
        "--suite",
        default="default",
        help=f"suite name or grasp file: {', '.join(SUITE_PATTERNS)} (default: default, seconds)",
    )
    p.add_argument(
        "--count",
        type=count_up_to(MAX_SUITE_COUNT),
        default=None,
        help="grasps per μ in random families",
    )
    p.add_argument("--seed", type=seed_value, default=None, help="override the suite's seed")
    p.add_argument("--methods", default="exact,sampled", help="comma-separated (exact,sampled)")
    p.add_argument(
        "--solvers",
        default=None,
        help="comma-separated, e.g. clarabel,osqp,highs,cvxpy:ECOS (default: each method's own)",
    )
    p.add_argument("--norms", default="l1", help="comma-separated among l1,linf (default l1)")
    p.add_argument(
        "--tol",
        type=Numbers(Number(0.0, 1.0, above=True, below=True)),
        default=None,
        help="exact-method tolerances (relative gaps), e.g. 1e-9,1e-6",
    )
    p.add_argument(
        "--directions",
        type=count_up_to(MAX_DIRECTIONS),
        default=None,
        help="directions of the sampled method",
    )
    p.add_argument(
        "--reference",
        default="exact",
        choices=["exact", "hull"],
        help="how the reference value is computed (default exact)",
    )
    p.add_argument(
        "--rtol",
        type=nonnegative_number,
        default=SUCCESS_RTOL,
        help=f"relative error of a successful run (default {SUCCESS_RTOL:g})",
    )
    p.add_argument(
        "--out", type=study_table, default=None, help="write the results table (.csv or .parquet)"
    )
    p.add_argument(
        "--summary-out",
        type=study_table,
        default=None,
        help="write the summary (.csv or .parquet)",
    )
    bar = p.add_mutually_exclusive_group()
    bar.add_argument(
        "--progress",
        dest="progress",
        action="store_true",
        default=None,
        help="a progress bar on stderr (default: when stderr is a terminal and the run is long)",
    )
    bar.add_argument("--no-progress", dest="progress", action="store_false", help="no bar")
    _add_scale_out(p)
    p.set_defaults(run=_run_compare)
    return p


def add_research_commands(subparsers: Any) -> None:
    """Register ``compare`` and ``validate`` on ``graspopt``'s sub-command parsers."""
    add_compare_command(subparsers)
    add_validate_command(subparsers)


__all__ = ["add_compare_command", "add_research_commands"]
