"""Figures: the paper's Figure 1 (wrench spaces and their largest balls) and Figure 2 (plans).

Every function takes an optional matplotlib ``ax`` and returns what it drew on, so panels compose;
matplotlib is imported inside the functions.
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
