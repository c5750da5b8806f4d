"""Planning optimal grasps of polygons with two-jaw and three-jaw grippers (the paper's §5).

>>> import graspopt
>>> p = graspopt.plan("POLYGON ((0 0, 3 0, 3 1, 0 1, 0 0))", "two-jaw", method="hull")
>>> p.best.kind
'edge-edge'
"""

from __future__ import annotations

from .grippers import ThreeJawGripper, TwoJawGripper, as_gripper
from .jaws import JawContact
from .model import Candidate
from .planner import SEARCHES, Plan, plan, sweep_orientations
from .polygon import PlanarObject, as_planar_object

__all__ = [
    "SEARCHES",
    "Candidate",
    "JawContact",
    "Plan",
    "PlanarObject",
    "ThreeJawGripper",
    "TwoJawGripper",
    "as_gripper",
    "as_planar_object",
    "plan",
    "sweep_orientations",
]
