"""Solver backends, one module each, behind an import-guarded registry (the qpsolvers layout).

====================  =====================================  ==================  =====================
name                  backend                                programs            re-solve
====================  =====================================  ==================  =====================
``"clarabel"``        Clarabel direct API (default)           LP, QP, SOCP        ``update(b=, q=)``
``"osqp"``            OSQP direct API, certified proximal     LP, QP              ``update(l=, u=, q=)``
                      QP steps (see :mod:`._osqp`)
``"highs"``           HiGHS via ``scipy.optimize.linprog``    LP                  rebuilt every solve
``"cvxpy[:SOLVER]"``  cvxpy with DPP parameters               what SOLVER does    parameter refill
====================  =====================================  ==================  =====================
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable

from ..errors import SolverNotFoundError
from ._base import Backend, Cone, ConicProgram, Session, Solution

DEFAULT_SOLVER = "clarabel"

_INSTALL_HINT = {
    "clarabel": "pip install clarabel",
    "osqp": "pip install osqp",
    "highs": "pip install 'scipy>=1.10'",
    "cvxpy": "pip install cvxpy",
}


def _clarabel_backend() -> Backend:
    from ._clarabel import ClarabelBackend

    return ClarabelBackend()


def _osqp_backend() -> Backend:
    from ._osqp import OSQPBackend

    return OSQPBackend()


def _highs_backend() -> Backend:
    from ._highs import HighsBackend

    return HighsBackend()


def _cvxpy_backend(solver: str | None = None) -> Backend:
    from ._cvxpy import DEFAULT_CVXPY_SOLVER, CvxpyBackend

    return CvxpyBackend(solver or DEFAULT_CVXPY_SOLVER)


_FACTORIES: dict[str, tuple[str, Callable[..., Backend]]] = {
    "clarabel": ("clarabel", _clarabel_backend),
    "osqp": ("osqp", _osqp_backend),
    "highs": ("scipy", _highs_backend),
    "cvxpy": ("cvxpy", _cvxpy_backend),
}


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def cvxpy_solvers() -> list[str]:
    """The solvers cvxpy has installed, as graspopt names ``"cvxpy:<SOLVER>"``."""
    if not _installed("cvxpy"):
        return []
    import cvxpy as cp

    return [f"cvxpy:{name}" for name in cp.installed_solvers()]


def available_solvers(*, include_cvxpy_solvers: bool = True) -> list[str]:
    """Names of the installed backends, e.g. ``['clarabel', 'osqp', 'highs', 'cvxpy', 'cvxpy:ECOS']``."""
    names = [name for name, (module, _) in _FACTORIES.items() if _installed(module)]
    if include_cvxpy_solvers and "cvxpy" in names:
        names += cvxpy_solvers()
    return names


def get_backend(name: str | Backend | None = None) -> Backend:
    """The backend called ``name`` (default :data:`DEFAULT_SOLVER`).

    Raises
    ------
    SolverNotFoundError
        If the name is unknown or its package is not installed; the message lists what is
        installed and the pip command that adds the missing one.
    """
    if isinstance(name, Backend):
        return name
    if name is not None and not isinstance(name, str):
        raise SolverNotFoundError(
            f"a solver is a name such as {DEFAULT_SOLVER!r} or None, got {type(name).__name__}"
        )
    name = DEFAULT_SOLVER if name is None else name
    base, _, sub = name.partition(":")
    base = base.lower()
    if base not in _FACTORIES or (sub and base != "cvxpy"):
        raise SolverNotFoundError(
            f"unknown solver {name!r}; installed: {', '.join(available_solvers())}"
        )
    module, factory = _FACTORIES[base]
    if not _installed(module):
        raise SolverNotFoundError(
            f"solver {name!r} is not installed ({_INSTALL_HINT[base]}); "
            f"installed: {', '.join(available_solvers())}"
        )
    return factory(sub) if sub else factory()


__all__ = [
    "DEFAULT_SOLVER",
    "Backend",
    "Cone",
    "ConicProgram",
    "Session",
    "Solution",
    "available_solvers",
    "get_backend",
]
