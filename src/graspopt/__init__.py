"""graspopt: grasp quality by linear and conic programming (Ferrari & Canny, "Planning Optimal Grasps").

>>> import graspopt
>>> g = graspopt.Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
>>> graspopt.quality(g, "l1", method="hull").force_closure
True
"""

from __future__ import annotations

from .contacts import Contact, edge_contact, face_contact, tangent_basis
from .errors import (
    GraspOptError,
    InvalidGeometryError,
    InvalidGraspError,
    ProblemTooLargeError,
    SolverError,
    SolverNotFoundError,
)
from .forcesets import L1, ForceSet, LInf, Polyhedral, Weighted, as_force_set
from .grasp import Grasp, characteristic_length, torque_weight
from .planning import Plan, ThreeJawGripper, TwoJawGripper, plan
from .quality import HULL_POINT_LIMIT, METHODS, quality
from .results import QualityResult
from .wrench import contact_wrench_basis, grasp_matrix, primitive_wrenches, wrench_from

__version__ = "0.1.0"

__all__ = [
    "HULL_POINT_LIMIT",
    "L1",
    "METHODS",
    "Contact",
    "ForceSet",
    "Grasp",
    "GraspOptError",
    "InvalidGeometryError",
    "InvalidGraspError",
    "LInf",
    "Plan",
    "Polyhedral",
    "ProblemTooLargeError",
    "QualityResult",
    "SolverError",
    "SolverNotFoundError",
    "ThreeJawGripper",
    "TwoJawGripper",
    "Weighted",
    "__version__",
    "as_force_set",
    "characteristic_length",
    "contact_wrench_basis",
    "edge_contact",
    "face_contact",
    "grasp_matrix",
    "plan",
    "primitive_wrenches",
    "quality",
    "tangent_basis",
    "torque_weight",
    "wrench_from",
]
