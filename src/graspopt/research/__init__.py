"""Research workflow on top of the methods: other tools' conventions, validating their numbers,
and solver-comparison studies. Nothing here is imported by ``import graspopt``."""

from __future__ import annotations

from . import conventions, study, validation

__all__ = ["conventions", "study", "validation"]
