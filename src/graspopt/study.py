"""Moved to :mod:`graspopt.research.study`; this module keeps ``import graspopt.study`` working."""

from __future__ import annotations

from .research.study import *  # noqa: F403
from .research.study import __all__  # noqa: F401
