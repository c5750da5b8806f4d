# The names of graspopt.planning, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._grippers import ThreeJawGripper as ThreeJawGripper
from ._grippers import TwoJawGripper as TwoJawGripper
from ._grippers import as_gripper as as_gripper
from ._jaws import JawContact as JawContact
from ._model import Candidate as Candidate
from ._planner import SEARCHES as SEARCHES
from ._planner import Plan as Plan
from ._planner import plan as plan
from ._planner import sweep_orientations as sweep_orientations
from ._polygon import PlanarObject as PlanarObject
from ._polygon import as_planar_object as as_planar_object
