"""The ``graspopt`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__
from .errors import GraspOptError
from .examples import EXAMPLES, example
from .grasp import Grasp
from .planning.cli import add_demo_arguments, add_plan_command, run_plan_demo
from .quality import METHODS, quality
from .study_cli import add_research_commands

DEMO_METHODS = ["exact", "hull"]
DEMO_HULL_POINTS = 2000
"""The demo skips the hull reference where its point set would be larger than this."""


def _hull_points(grasp: Grasp, norm: str) -> int:
    m = grasp.n_generators
    return grasp.n_contacts * m + 1 if norm == "l1" else (m + 1) ** grasp.n_contacts


def _demo_row(name: str, grasp: Grasp, norm: str, method: str) -> tuple[str, ...]:
    if method == "hull" and _hull_points(grasp, norm) > DEMO_HULL_POINTS:
        points = _hull_points(grasp, norm)
        return (name, norm, method, "skipped", "", f"({points:,} hull points)")
    result = quality(grasp, norm, method=method)
    closure = "yes" if result.force_closure else "no"
    return (name, norm, method, f"{result.value:.6f}", closure, f"{result.seconds * 1e3:.2f}")


def print_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    """A plain left-aligned text table on standard output."""
    widths = [max(len(str(r[k])) for r in [header, *rows]) for k in range(len(header))]
    for row in [header, tuple("-" * w for w in widths), *rows]:
        print("  ".join(str(c).ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())


def _demo(args: argparse.Namespace) -> int:
    rows = [
        _demo_row(name, example(name), norm, method)
        for name in args.examples or ["paper-triangle", "sphere-tetrahedron"]
        for norm in ("l1", "linf")
        for method in args.methods
    ]
    print_table(("grasp", "norm", "method", "Q", "force closure", "ms"), rows)
    run_plan_demo(args)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``graspopt``."""
    parser = argparse.ArgumentParser(prog="graspopt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"graspopt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="evaluate the built-in example grasps and print a table")
    demo.add_argument(
        "examples",
        nargs="*",
        metavar="EXAMPLE",
        help=f"examples to run (default: paper-triangle sphere-tetrahedron); any of {', '.join(EXAMPLES)}",
    )
    demo.add_argument(
        "--methods",
        type=lambda s: s.split(","),
        default=DEMO_METHODS,
        help=f"comma-separated methods among {', '.join(METHODS)} (default: {','.join(DEMO_METHODS)})",
    )
    add_demo_arguments(demo)
    demo.set_defaults(run=_demo)
    add_plan_command(sub)
    add_research_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``graspopt`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args))
    except GraspOptError as exc:
        print(f"graspopt: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
