"""The ``graspopt`` command: the parser, and the one place that turns errors into exit codes."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import NoReturn, TextIO

from .. import __version__
from ..errors import GraspOptError
from ._demo_command import add_demo_command
from ._mesh_commands import add_mesh_commands
from ._output import GuardedStream, StandardOutputError, one_line
from ._plan_command import add_plan_command
from ._quality_command import add_quality_command
from ._research_commands import add_research_commands
from ._sdf_command import add_sdf_command
from ._sim_command import add_sim_command


class OneLineErrors(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit status 2).

    The line names the command and points at its ``-h``, instead of the usage block followed by
    the error.
    """

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)} (see '{self.prog} -h')\n")


class HelpFormatter(argparse.HelpFormatter):
    """Help that shows every option's range and default, and keeps the paragraphs of the text.

    A numeric option's range comes from its type (:class:`~._arguments.Number`); a default is
    shown unless the option's text speaks of it already; the descriptions and the epilogues (the
    exit statuses) keep their paragraph breaks.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        notes = []
        range_text = getattr(action.type, "range_text", None)
        if callable(range_text):
            notes.append(range_text(action.metavar or action.dest.upper()))
        default = action.default
        if not (
            "default" in text
            or default is None
            or default is False
            or default == argparse.SUPPRESS
            or (action.option_strings == [] and action.nargs in ("?", "*"))
        ):
            notes.append("default: %(default)s")
        if not notes:
            return text
        if text.endswith(")"):  # (one parenthesis: "the opening (default 0.085; a number, ...)")
            return f"{text[:-1]}; {'; '.join(notes)})"
        return f"{text} ({'; '.join(notes)})"

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return "\n".join(
            super(HelpFormatter, self)._fill_text(paragraph, width, indent)
            for paragraph in text.split("\n\n")
        ).replace("\n" + indent + "\n", "\n\n")


EPILOG = """exit status: 0 success; 1 the command ran and found what it reports as a problem;
2 bad usage or input, or an output that cannot be written (a missing folder, a full disk,
standard output included); 3 an internal error (please report it with the --debug traceback); 141
the reader of standard output went away."""

COMMON_STATUSES = """Every command: 2 also for an output that cannot be written (--out, --plot or
standard output: a missing folder, a full disk); 3 an internal error (please report it with the
--debug traceback); 141 the reader of standard output went away."""
"""The statuses every command shares, added to the end of each command's epilogue."""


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
    add_sdf_command(sub)
    add_sim_command(sub)
    for command in sub.choices.values():
        command.formatter_class = HelpFormatter
        command.epilog = f"{command.epilog}\n\n{COMMON_STATUSES}" if command.epilog else None
    return parser


EXIT_OK, EXIT_FINDINGS, EXIT_USAGE, EXIT_INTERNAL, EXIT_BROKEN_PIPE = 0, 1, 2, 3, 141
"""Exit statuses: success; ran, and found what the command reports as a problem (an
unexplained mismatch, no feasible grasp, rows that failed); bad input or usage; a bug in
graspopt (the message asks for ``--debug``); the reader of standard output went away
(``| head``), as a process killed by SIGPIPE would report."""


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``graspopt`` console script (see :data:`EXIT_OK` and the others).

    Standard output is written through :class:`~._output.GuardedStream` for the whole run (and
    flushed before the status is returned), so an unencodable character is escaped and a stream
    that fails is a one-line error with status 2 instead of a traceback.
    """
    stdout = sys.stdout
    guarded = GuardedStream(stdout)
    sys.stdout = guarded
    debug = False
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as exc:  # (a usage error, -h or --version: argparse has said why)
            code = exc.code if isinstance(exc.code, int) else EXIT_USAGE if exc.code else EXIT_OK
        else:
            debug = args.debug
            code = _run(args)
        guarded.flush()
        return code
    except BrokenPipeError:
        _silence_stdout(stdout)
        return EXIT_BROKEN_PIPE
    except StandardOutputError as exc:
        _silence_stdout(stdout)
        if debug:
            raise
        print(f"graspopt: error: cannot write standard output: {exc}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        sys.stdout = stdout


def _run(args: argparse.Namespace) -> int:
    """The command's status; its errors become one line on stderr (tracebacks with --debug)."""
    try:
        return int(args.run(args))
    except (BrokenPipeError, StandardOutputError):
        raise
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


def _silence_stdout(stream: TextIO) -> None:
    """Point standard output at /dev/null, so flushing it at exit raises nothing more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stream.fileno())
    except (OSError, ValueError, AttributeError):  # (no file descriptor: a test's capture)
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
