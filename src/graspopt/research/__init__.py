"""Research workflow on top of the methods: other tools' conventions, validating their numbers,
solver-comparison studies, and a solver-free reference for the distance to a hull
(:mod:`.hull_reference`). Nothing here is imported by ``import graspopt``."""

from __future__ import annotations

from . import conventions, hull_reference, study, validation

__all__ = ["conventions", "hull_reference", "study", "validation"]
