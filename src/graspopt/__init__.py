"""graspopt: grasp quality by linear and conic programming (Ferrari & Canny, "Planning Optimal Grasps").

>>> import graspopt
>>> g = graspopt.Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5)
>>> graspopt.quality(g, "l1", method="hull").force_closure
True
"""

from __future__ import annotations

from . import conventions, examples, plot, study, validate
from .closure import force_closure
from .contacts import Contact, edge_contact, face_contact, tangent_basis
from .conventions import CONVENTIONS, Convention
from .errors import (
    GraspOptError,
    InvalidGeometryError,
    InvalidGraspError,
    MissingDependencyError,
    ParallelError,
    ProblemTooLargeError,
    SolverError,
    SolverNotFoundError,
)
from .forcesets import L1, ForceSet, LInf, Polyhedral, Weighted, as_force_set
from .grasp import Grasp, characteristic_length, torque_weight
from .parallel import parallel_map
from .planning import Plan, ThreeJawGripper, TwoJawGripper, plan
from .programs import DirectionProgram, DirectionResult, SupportProgram, local_quality
from .quality import DEFAULT_METHOD, HULL_POINT_LIMIT, METHODS, QualityBatch, quality, quality_many
from .resist import ResistResult, resist
from .results import QualityResult
from .solvers import available_solvers
from .study import Suite, run_study, suite, summarize
from .support import SupportOracle, support
from .wrench import contact_wrench_basis, grasp_matrix, primitive_wrenches, wrench_from

__version__ = "0.1.0"

__all__ = [
    "CONVENTIONS",
    "DEFAULT_METHOD",
    "HULL_POINT_LIMIT",
    "L1",
    "METHODS",
    "Contact",
    "Convention",
    "DirectionProgram",
    "DirectionResult",
    "ForceSet",
    "Grasp",
    "GraspOptError",
    "InvalidGeometryError",
    "InvalidGraspError",
    "LInf",
    "MissingDependencyError",
    "ParallelError",
    "Plan",
    "Polyhedral",
    "ProblemTooLargeError",
    "QualityBatch",
    "QualityResult",
    "ResistResult",
    "SolverError",
    "SolverNotFoundError",
    "Suite",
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
    "conventions",
    "edge_contact",
    "examples",
    "face_contact",
    "force_closure",
    "grasp_matrix",
    "local_quality",
    "parallel_map",
    "plan",
    "plot",
    "primitive_wrenches",
    "quality",
    "quality_many",
    "resist",
    "run_study",
    "study",
    "suite",
    "summarize",
    "support",
    "tangent_basis",
    "torque_weight",
    "validate",
    "wrench_from",
]
