"""Type stub of the compiled exact method (``kernel/*.c``).

The contracts are in ``_step`` (``step``) and ``_compiled`` (``solve``, ``wrenches``,
``workspace``).
"""

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

OK: int
NOT_SEEN: int
TORN: int
FULL: int
TOO_MANY_VERTICES: int
MAX_DIMENSION: int
FLAT_RTOL: float
ROUNDING: float
PLANE_RTOL: float
SOLVE_RTOL: float
METRIC_LOW: float
METRIC_HIGH: float
SOLVE_OPTIMAL: int
SOLVE_NOT_FORCE_CLOSURE: int
SOLVE_DEGENERATE: int
SOLVE_MAX_ITERATIONS: int
SOLVE_TIME_LIMIT: int
SOLVE_FALLBACK: int
SOLVE_NO_MEMORY: int
SOLVE_CLOSURE_CHECK: int
SET_L1: int
SET_LINF: int
SET_WEIGHTED: int
CONTACT_FRICTIONLESS: int
CONTACT_HARD: int
CONTACT_SOFT: int

def step(
    vertices: NDArray[np.float64],
    facets: NDArray[np.int64],
    neighbors: NDArray[np.int64],
    normals: NDArray[np.float64],
    offsets: NDArray[np.float64],
    distances: NDArray[np.float64],
    errors: NDArray[np.float64],
    interior: NDArray[np.float64],
    metric: NDArray[np.float64],
    n_slots: int,
    index: int,
    seed: int,
    eps: float,
    scale: float,
    /,
) -> tuple[int, int, int, int]: ...

class _Settings(Protocol):
    tol: float
    time_limit: float
    max_iterations: int
    rank_rtol: float
    visible_rtol: float
    noise_rtol: float
    retry_factor: float
    retries: int
    initial_rows: int
    closure_check_after: int

class _Outputs(Protocol):
    status: NDArray[np.int64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    direction: NDArray[np.float64]
    iterations: NDArray[np.int64]
    vertices: NDArray[np.int64]
    facets: NDArray[np.int64]
    seconds: NDArray[np.float64]
    scaled_lower: NDArray[np.float64]
    scaled_upper: NDArray[np.float64]

class Workspace: ...

SOLVE_STATUSES: tuple[str, ...]

def solve(
    wrenches: NDArray[np.float64],
    n: int,
    m: int,
    kind: int,
    limits: NDArray[np.float64] | None,
    metric: NDArray[np.float64],
    tau: NDArray[np.float64],
    settings: _Settings,
    out: _Outputs,
    workspace: Workspace | None = None,
    *,
    basis: NDArray[np.float64] | None = None,
    mu: NDArray[np.float64] | None = None,
    torsion: NDArray[np.float64] | None = None,
    vertices: NDArray[np.float64] | None = None,
) -> None: ...
def workspace() -> Workspace: ...
def wrenches(
    arms: NDArray[np.float64],
    normals: NDArray[np.float64],
    tangents: NDArray[np.float64] | None,
    mu: NDArray[np.float64],
    torsion: NDArray[np.float64] | None,
    lam: NDArray[np.float64],
    cos_sin: NDArray[np.float64],
    n: int,
    contact: int,
    edges: int,
    wrenches: NDArray[np.float64],
    metric: NDArray[np.float64],
    basis: NDArray[np.float64] | None = None,
    /,
) -> None: ...
def vertex_limit(p: int, /) -> int: ...
