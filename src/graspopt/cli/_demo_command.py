"""``graspopt demo``: the main job on the built-in examples (quality, then planning)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..core._grasp import Grasp
from ..examples import EXAMPLES, example
from ..methods._pipeline import METHODS, quality
from ..planning._grippers import ThreeJawGripper
from ..planning._planner import plan
from ..plot._plans import plot_plan
from ._arguments import optional_figure_path
from ._output import print_table
from ._plan_command import format_plan

DEMO_SHAPE = [(0.0, 0.0), (4.0, 0.0), (5.0, 2.0), (2.0, 1.2), (0.5, 3.0)]
"""A non-convex pentagon for the planning part of the demo (planned on its convex hull)."""

DEMO_FIGURE = "graspopt-plan-demo.png"

DEMO_EXAMPLES = ["paper-triangle", "sphere-tetrahedron"]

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


def _methods(text: str) -> list[str]:
    """Comma-separated quality methods, each checked (an argparse type)."""
    names = [m.strip() for m in text.split(",") if m.strip()]
    for name in names or [text]:
        if name not in METHODS:
            raise argparse.ArgumentTypeError(
                f"method {name!r} is unknown; choose among {', '.join(METHODS)}"
            )
    return names


def run_demo(args: argparse.Namespace) -> int:
    """Print the quality table of the examples, then plan a polygon."""
    grasps = {name: example(name) for name in args.examples or DEMO_EXAMPLES}  # (all checked first)
    rows = [
        _demo_row(name, grasp, norm, method)
        for name, grasp in grasps.items()
        for norm in ("l1", "linf")
        for method in args.methods
    ]
    print_table(("grasp", "norm", "method", "Q", "force closure", "ms"), rows)
    _plan_demo(args.plan_figure)
    return 0


def _plan_demo(figure: str) -> None:
    """The planning example of ``graspopt demo``: a non-convex pentagon, two-jaw and three-jaw."""
    print()
    print("planning (paper §5): a non-convex pentagon", DEMO_SHAPE)
    two = plan(DEMO_SHAPE, "two-jaw", norm="l1")
    print(format_plan(two, top=4))
    three = plan(DEMO_SHAPE, ThreeJawGripper(finger_length=6.0), norm="l1")
    print(format_plan(three, top=4))
    if figure:
        plot_plan(two, path=Path(figure))
        print(f"figure of the best two-jaw grasp written to {figure}")


def add_demo_command(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``graspopt demo``."""
    demo = subparsers.add_parser(
        "demo",
        help="evaluate the built-in example grasps and plan one",
        description="The main job on built-in examples: each example grasp's Q1 and Q-infinity "
        "by the exact method and the hull reference, then the plans of a non-convex pentagon "
        "with a two-jaw and a three-jaw gripper, and a figure of the best two-jaw grasp.",
        epilog="exit status: 0 on success, 2 for bad usage.",
    )
    demo.add_argument(
        "examples",
        nargs="*",
        metavar="EXAMPLE",
        help=f"examples to run (default: paper-triangle sphere-tetrahedron); any of {', '.join(EXAMPLES)}",
    )
    demo.add_argument(
        "--methods",
        type=_methods,
        default=DEMO_METHODS,
        help=f"comma-separated methods among {', '.join(METHODS)} (default: {','.join(DEMO_METHODS)})",
    )
    demo.add_argument(
        "--plan-figure",
        type=optional_figure_path,
        default=DEMO_FIGURE,
        metavar="PATH",
        help=f"where the planning example writes its figure (default {DEMO_FIGURE}; '' for none)",
    )
    demo.set_defaults(run=run_demo)
    return demo


__all__ = ["add_demo_command", "run_demo"]
