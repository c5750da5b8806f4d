"""The ``graspopt`` command line: one module per command group, the parser in :mod:`._app`."""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
