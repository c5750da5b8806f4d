"""Moved to :mod:`graspopt.research.conventions`; this module keeps old imports working."""

from __future__ import annotations

from .research.conventions import *  # noqa: F403
from .research.conventions import __all__  # noqa: F401
