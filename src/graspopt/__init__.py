"""graspopt: grasp quality by linear and conic programming (Ferrari & Canny, "Planning Optimal Grasps").

>>> import graspopt
>>> g = graspopt.Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
>>> graspopt.quality(g, "l1", method="hull").force_closure
True
"""

from __future__ import annotations

from .closure import force_closure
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
from .programs import DirectionProgram, DirectionResult, SupportProgram, local_quality
from .quality import DEFAULT_METHOD, HULL_POINT_LIMIT, METHODS, QualityBatch, quality, quality_many
from .resist import ResistResult, resist
from .results import QualityResult
from .solvers import available_solvers
from .support import SupportOracle, support
from .wrench import contact_wrench_basis, grasp_matrix, primitive_wrenches, wrench_from

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_METHOD",
    "HULL_POINT_LIMIT",
    "L1",
    "METHODS",
    "Contact",
    "DirectionProgram",
    "DirectionResult",
    "ForceSet",
    "Grasp",
    "GraspOptError",
    "InvalidGeometryError",
    "InvalidGraspError",
    "LInf",
    "Plan",
    "Polyhedral",
    "ProblemTooLargeError",
    "QualityBatch",
    "QualityResult",
    "ResistResult",
    "SolverError",
    "SolverNotFoundError",
    "SupportOracle",
    "SupportProgram",
    "ThreeJawGripper",
    "TwoJawGripper",
    "Weighted",
    "__version__",
    "as_force_set",
    "available_solvers",
    "characteristic_length",
    "contact_wrench_basis",
    "edge_contact",
    "face_contact",
    "force_closure",
    "grasp_matrix",
    "local_quality",
    "plan",
    "primitive_wrenches",
    "quality",
    "quality_many",
    "resist",
    "support",
    "tangent_basis",
    "torque_weight",
    "wrench_from",
]
