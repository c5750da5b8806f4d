"""The ``graspopt`` command line: one module per command group, the parser in :mod:`.app`."""

from __future__ import annotations

from .app import build_parser, main

__all__ = ["build_parser", "main"]
