# The names of graspopt.planning, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from .grippers import ThreeJawGripper as ThreeJawGripper
from .grippers import TwoJawGripper as TwoJawGripper
from .grippers import as_gripper as as_gripper
from .jaws import JawContact as JawContact
from .model import Candidate as Candidate
from .planner import SEARCHES as SEARCHES
from .planner import Plan as Plan
from .planner import plan as plan
from .planner import sweep_orientations as sweep_orientations
from .polygon import PlanarObject as PlanarObject
from .polygon import as_planar_object as as_planar_object
