"""The ``graspopt`` command: the parser, and the one place that turns errors into exit codes."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from .. import __version__
from ..errors import GraspOptError
from ._demo_command import add_demo_command
from ._mesh_commands import add_mesh_commands
from ._plan_command import add_plan_command
from ._quality_command import add_quality_command
from ._research_commands import add_research_commands


class OneLineErrors(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit status 2).

    The line names the command and points at its ``-h``, instead of the usage block followed by
    the error.
    """

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)} (see '{self.prog} -h')\n")


def one_line(message: str) -> str:
    """A message on one line: line breaks inside it (from a file name, a cell) are escaped."""
    return "".join(c if c.isprintable() or c == " " else repr(c)[1:-1] for c in message)


class HelpFormatter(argparse.HelpFormatter):
    """Help that shows every option's default and keeps the paragraphs of the descriptions.

    A default is shown unless the option's text speaks of it already; the descriptions and the
    epilogues (the exit statuses) keep their paragraph breaks.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "default" in text
            or default is None
            or default is False
            or default == argparse.SUPPRESS
            or (action.option_strings == [] and action.nargs in ("?", "*"))
        ):
            return text
        return f"{text} (default: %(default)s)"

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return "\n".join(
            super(HelpFormatter, self)._fill_text(paragraph, width, indent)
            for paragraph in text.split("\n\n")
        ).replace("\n" + indent + "\n", "\n\n")


EPILOG = """exit status: 0 success; 1 the command ran and found what it reports as a problem;
2 bad usage or input; 3 an internal error (please report it with the --debug traceback); 141
the reader of standard output went away."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``graspopt``."""
    parser: argparse.ArgumentParser = OneLineErrors(
        prog="graspopt",
        description="Grasp quality by linear and conic programming (Ferrari & Canny's Q1 and "
        "Q-infinity), certified; a planner for polygons; grasps on meshes; checks of other "
        "tools' numbers. 'graspopt COMMAND -h' describes each command.",
        epilog=EPILOG,
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"graspopt {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the traceback of an error instead of one line"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    add_demo_command(sub)
    add_quality_command(sub)
    add_plan_command(sub)
    add_research_commands(sub)
    add_mesh_commands(sub)
    for command in sub.choices.values():
        command.formatter_class = HelpFormatter
    return parser


EXIT_OK, EXIT_FINDINGS, EXIT_USAGE, EXIT_INTERNAL, EXIT_BROKEN_PIPE = 0, 1, 2, 3, 141
"""Exit statuses: success; ran, and found what the command reports as a problem (an
unexplained mismatch, no feasible grasp, rows that failed); bad input or usage; a bug in
graspopt (the message asks for ``--debug``); the reader of standard output went away
(``| head``), as a process killed by SIGPIPE would report."""


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``graspopt`` console script (see :data:`EXIT_OK` and the others)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # (a usage error, -h or --version: argparse has said why)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE if exc.code else EXIT_OK
    try:
        return int(args.run(args))
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except GraspOptError as exc:
        if args.debug:
            raise
        print(f"graspopt: error: {one_line(str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:
        if args.debug:
            raise
        print(
            f"graspopt: internal error: {type(exc).__name__}: {one_line(str(exc))} "
            "(run again with --debug for the traceback, and please report it)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


def _silence_stdout() -> None:
    """Point standard output at /dev/null, so flushing it at exit raises nothing more."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
