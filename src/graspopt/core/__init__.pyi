# The names of graspopt.core, for type checkers and, at run time, lazy_loader.attach_stub:
# each module is imported on first use of one of its names.
from ._arrays import FloatArray as FloatArray
from ._arrays import IntArray as IntArray
from ._contacts import Contact as Contact
from ._contacts import edge_contact as edge_contact
from ._contacts import face_contact as face_contact
from ._contacts import tangent_basis as tangent_basis
from ._forcesets import L1 as L1
from ._forcesets import ForceSet as ForceSet
from ._forcesets import LInf as LInf
from ._forcesets import Polyhedral as Polyhedral
from ._forcesets import Weighted as Weighted
from ._forcesets import as_force_set as as_force_set
from ._grasp import UNIT_SCALE_RANGE as UNIT_SCALE_RANGE
from ._grasp import Grasp as Grasp
from ._grasp import as_grasp as as_grasp
from ._grasp import characteristic_length as characteristic_length
from ._grasp import torque_weight as torque_weight
from ._support_function import SupportOracle as SupportOracle
from ._support_function import support as support
from ._wrench import contact_wrench_basis as contact_wrench_basis
from ._wrench import grasp_matrix as grasp_matrix
from ._wrench import primitive_wrenches as primitive_wrenches
from ._wrench import wrench_from as wrench_from
