# The top level's names, read by type checkers and, at run time, by lazy_loader.attach_stub:
# each is imported from its module on first use, so that `import graspopt` loads none of them.
from .core._contacts import Contact as Contact
from .core._contacts import edge_contact as edge_contact
from .core._contacts import face_contact as face_contact
from .core._forcesets import L1 as L1
from .core._forcesets import LInf as LInf
from .core._forcesets import Polyhedral as Polyhedral
from .core._forcesets import Weighted as Weighted
from .core._grasp import Grasp as Grasp
from .core._grasp import torque_weight as torque_weight
from .core._wrench import wrench_from as wrench_from
from .errors import GraspOptError as GraspOptError
from .errors import InvalidGeometryError as InvalidGeometryError
from .errors import InvalidGraspError as InvalidGraspError
from .errors import MissingDependencyError as MissingDependencyError
from .errors import ParallelError as ParallelError
from .errors import ProblemTooLargeError as ProblemTooLargeError
from .errors import SolverError as SolverError
from .errors import SolverNotFoundError as SolverNotFoundError
from .errors import UnitsWarning as UnitsWarning
from .methods import QualityResult as QualityResult
from .methods import force_closure as force_closure
from .methods import quality as quality
from .methods import quality_many as quality_many
from .planning import ThreeJawGripper as ThreeJawGripper
from .planning import TwoJawGripper as TwoJawGripper
from .planning import plan as plan
from .programs import resist as resist
from .solvers import available_solvers as available_solvers

__version__: str
__all__: list[str]
SUBPACKAGES: tuple[str, ...]
