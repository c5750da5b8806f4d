# The names of graspopt.core, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from .arrays import FloatArray as FloatArray
from .arrays import IntArray as IntArray
from .contacts import Contact as Contact
from .contacts import edge_contact as edge_contact
from .contacts import face_contact as face_contact
from .contacts import tangent_basis as tangent_basis
from .forcesets import L1 as L1
from .forcesets import ForceSet as ForceSet
from .forcesets import LInf as LInf
from .forcesets import Polyhedral as Polyhedral
from .forcesets import Weighted as Weighted
from .forcesets import as_force_set as as_force_set
from .grasp import Grasp as Grasp
from .grasp import as_grasp as as_grasp
from .grasp import characteristic_length as characteristic_length
from .grasp import torque_weight as torque_weight
from .support_function import SupportOracle as SupportOracle
from .support_function import support as support
from .wrench import contact_wrench_basis as contact_wrench_basis
from .wrench import grasp_matrix as grasp_matrix
from .wrench import primitive_wrenches as primitive_wrenches
from .wrench import wrench_from as wrench_from
