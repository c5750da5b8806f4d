"""The grasp model: contacts, the grasp, wrenches, force sets and support functions.

Everything else in graspopt is built on these modules; they import nothing from the rest of the
package but :mod:`graspopt.errors`.
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
