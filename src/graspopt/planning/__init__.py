"""Planning optimal grasps of polygons with two-jaw and three-jaw grippers (the paper's §5).

>>> import graspopt
>>> p = graspopt.plan("POLYGON ((0 0, 3 0, 3 1, 0 1, 0 0))", "two-jaw", method="hull")
>>> p.best.kind
'edge-edge'
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
