"""The grasp model: contacts, the grasp, wrenches, force sets and support functions.

Everything else in graspopt is built on these modules; they import nothing from the rest of the
package but :mod:`graspopt.errors`.
"""

from __future__ import annotations

from .arrays import FloatArray, IntArray
from .contacts import Contact, edge_contact, face_contact, tangent_basis
from .forcesets import L1, ForceSet, LInf, Polyhedral, Weighted, as_force_set
from .grasp import Grasp, as_grasp, characteristic_length, torque_weight
from .support_function import SupportOracle, support
from .wrench import contact_wrench_basis, grasp_matrix, primitive_wrenches, wrench_from

__all__ = [
    "L1",
    "Contact",
    "FloatArray",
    "ForceSet",
    "Grasp",
    "IntArray",
    "LInf",
    "Polyhedral",
    "SupportOracle",
    "Weighted",
    "as_force_set",
    "as_grasp",
    "characteristic_length",
    "contact_wrench_basis",
    "edge_contact",
    "face_contact",
    "grasp_matrix",
    "primitive_wrenches",
    "support",
    "tangent_basis",
    "torque_weight",
    "wrench_from",
]
