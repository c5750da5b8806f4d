"""Named tolerances for the test-suite (in the manner of qpbenchmark's tolerance.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tolerance:
    """An absolute plus relative tolerance with a name that says what it is for."""

    name: str
    rtol: float
    atol: float = 0.0

    def close(self, actual: float, expected: float) -> bool:
        return bool(np.isclose(actual, expected, rtol=self.rtol, atol=self.atol))

    def assert_close(self, actual: float, expected: float, what: str = "") -> None:
        assert self.close(actual, expected), (
            f"{what or self.name}: {actual!r} != {expected!r} "
            f"(rtol={self.rtol:g}, atol={self.atol:g}, diff={actual - expected:.3g})"
        )


CLOSED_FORM = Tolerance("hull against a derived closed form", rtol=1e-9, atol=1e-12)
INVARIANCE = Tolerance("same quality after a rigid motion or rescaling", rtol=1e-7, atol=1e-10)
EXACT_VS_HULL = Tolerance("exact method against the hull on polyhedral sets", rtol=1e-9, atol=1e-11)
JOGGLED_HULL = Tolerance(
    "exact method against a hull qhull built from joggled input (QJ), its facets refitted to the "
    "points: a refitted facet that mixes two near-coplanar true facets is still a support plane",
    rtol=1e-8,
    atol=1e-10,
)
ORDERING = 1e-9
"""Slack allowed in inequalities such as Q_inf >= Q1 (relative to the larger value)."""

SOLVER_RTOL = {
    "clarabel": 1e-7,
    "osqp": 1e-8,  # certified proximal solves (was 1e-5 for the bare-LP configuration)
    "highs": 1e-8,
    "cvxpy": 1e-6,
    "cvxpy:CLARABEL": 1e-6,
    "cvxpy:ECOS": 1e-6,
    "cvxpy:HIGHS": 1e-7,
    "cvxpy:OSQP": 1e-3,
    "cvxpy:SCS": 2e-2,
    "cvxpy:SCIPY": 1e-7,
}
"""Relative accuracy expected of each backend on one direction or support program."""


def solver_tolerance(solver: str) -> Tolerance:
    """The named tolerance of a backend (1e-5 for one not listed)."""
    return Tolerance(
        f"{solver} program against the reference", rtol=SOLVER_RTOL.get(solver, 1e-5), atol=1e-8
    )


CONE_BRACKET = 1e-6
"""Relative slack when checking inscribed pyramid <= exact cone <= circumscribed pyramid."""

# planning (tests/test_planning.py)
SYMMETRY = Tolerance("planning candidates related by a symmetry", rtol=1e-7, atol=1e-10)
GEOMETRY = Tolerance("hand-checked contact coordinates and normals", rtol=1e-9, atol=1e-12)
PLANE = 1e-12
"""How far (relative to the largest coordinate) a vertex may sit beyond an inner-polytope facet plane."""

KERNEL_RTOL = 1e-14
"""The compiled polytope step against its NumPy twin: planes equal to rounding (sums in another order)."""

# meshes (tests/test_mesh.py)
MESH_SURFACE_RTOL = 1e-9
"""Contacts lie on the mesh within this fraction of the object's size."""
MESH_EXACT_RTOL = 1e-9
"""A closed form on an analytic object (sphere, cylinder, box) against the code."""
MESH_QUALITY_RTOL = 1e-6
"""The exact method (cones to tol 1e-6) against a reference or a moved copy."""
MU_STAR_BRACKET = 1e-6
"""Force closure at μ*(1 + this), not at μ*(1 − this)."""
CLOSURE_MARGIN_CLOSED = 1e-9
"""The force-closure program's margin t* of a grasp just inside force closure exceeds this ..."""
CLOSURE_MARGIN_OPEN = 1e-10
"""... and that of a grasp just outside stays below this (the solver's accuracy)."""

# tool conventions and validation (tests/test_conventions.py, tests/test_validate.py)
TOOL_WRENCH = Tolerance(
    "a rebuilt tool wrench against the tool's own, element by element", rtol=1e-12
)
TOOL_QUALITY = Tolerance(
    "graspopt's Q of a tool's wrench set against the tool's own (accurate) value",
    rtol=5e-8,
    atol=1e-12,
)

# figures (tests/test_plot.py)
FIGURE_GEOMETRY = Tolerance("a drawn radius or point against Q and the drawn facets", 1e-9, 1e-12)
EDGE_ON = 1e-9
"""|eye . n| of a close-up's view direction against its touching facet's normal."""

# OSQP and the distance to force closure (tests/test_osqp.py, tests/test_nearest_wrench.py)
LP_VALUE = Tolerance(
    "a direction LP against the simplex value (the study's success test)", 1e-6, 1e-9
)
"""What "solved" means for one direction LP (:data:`graspopt.research.study.LP_RTOL`, ``LP_ATOL``)."""
OSQP_LP_SUCCESS = 0.95
"""Fraction of direction LPs OSQP must solve within :data:`LP_VALUE` (the issue-14 target)."""
CERTIFIED = Tolerance(
    "an answer the KKT certificate calls optimal, against the exact one", 1e-8, 1e-9
)
CLOSURE_DISTANCE = Tolerance("distance to force closure against the facet computation", 1e-8, 1e-9)
DISTANCE_BRACKET = 1e-8
"""Largest ``distance - lower`` of a ClosureDistance reported ``"optimal"`` (times the wrench scale)."""

ROUNDING = 1e-14
"""Two computations of one number that differ only in the order of floating-point operations."""
