"""Type stub of the compiled kernel (``_polytope_step.c``); the contract is in ``polytope_step``."""

import numpy as np
from numpy.typing import NDArray

OK: int
NOT_SEEN: int
TORN: int
FULL: int
TOO_MANY_VERTICES: int
MAX_DIMENSION: int
FLAT_RTOL: float

def step(
    vertices: NDArray[np.float64],
    facets: NDArray[np.int64],
    neighbors: NDArray[np.int64],
    normals: NDArray[np.float64],
    offsets: NDArray[np.float64],
    n_slots: int,
    index: int,
    seed: int,
    eps: float,
    /,
) -> tuple[int, int, int, int]: ...
def vertex_limit(p: int, /) -> int: ...
