"""The graspopt error hierarchy.

Every error graspopt raises on purpose derives from :class:`GraspOptError`, so a caller can catch the
library's errors in one clause. Errors raised by a backend (numpy, qhull, a solver) are re-raised as
one of these, chained with ``from exc`` so the original stays visible in a debugger but never reaches a
user as a bare traceback.
"""

from __future__ import annotations


class GraspOptError(Exception):
    """Base class of every error graspopt raises."""


class InvalidGraspError(GraspOptError, ValueError):
    """A grasp, a contact, a force set or an option is malformed (the message names the argument)."""


class InvalidGeometryError(GraspOptError, ValueError):
    """A polygon or other object geometry is malformed (too few vertices, zero area, self-intersecting)."""


class SolverError(GraspOptError, RuntimeError):
    """A solver failed, or returned an answer too inaccurate to trust."""


class SolverNotFoundError(GraspOptError, LookupError):
    """The requested solver is unknown or not installed (the message lists what is installed)."""


class ParallelError(GraspOptError, RuntimeError):
    """A process pool or Dask cluster could not run the work (not an error raised by the work)."""


class MissingDependencyError(GraspOptError, ImportError):
    """An optional dependency is missing; the message names the pip extra that installs it."""


class ProblemTooLargeError(GraspOptError):
    """A method refuses a problem past its documented size limit (the message names the alternative)."""


class UnitsWarning(UserWarning):
    """A number whose meaning depends on the unit of length that the call left to a default.

    Issued when a grasp's torque weight is left at its default of 1 while its contacts lie
    farther than :data:`graspopt.core.UNIT_SCALE_RANGE` allows from the centre: Q then depends on
    the unit the contacts are given in. ``lam="auto"`` or an explicit ``lam=`` says which weight
    is meant (``warnings.simplefilter("ignore", UnitsWarning)`` silences it).
    """


__all__ = [
    "GraspOptError",
    "InvalidGeometryError",
    "InvalidGraspError",
    "MissingDependencyError",
    "ParallelError",
    "ProblemTooLargeError",
    "SolverError",
    "SolverNotFoundError",
    "UnitsWarning",
]
