"""Research workflow on top of the methods.

It covers other tools' conventions, validating their numbers, solver-comparison studies, and a
solver-free reference for the distance to a hull (:mod:`.hull_reference`). Nothing here is
imported by ``import graspopt``.
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
