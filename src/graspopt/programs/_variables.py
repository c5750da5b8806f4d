r"""The contact-force variables of every program, and the maps from them to wrenches and forces.

Polyhedral cones (pyramids, planar and frictionless contacts) use the generator weights
:math:`\alpha \ge 0` (:math:`n m` of them, normal force :math:`g_i = \sum_j \alpha_{ij}`); exact
cones use the local forces :math:`x_i = (f_n, f_t[, \tau_n])` of every contact. :math:`M`
(``wrench``) maps the variables to a wrench.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray
from ..core._grasp import Grasp, as_grasp
from ..core._wrench import contact_wrench_basis
from ..errors import ProblemTooLargeError

MAX_DENSE_ENTRIES = 2**25
r"""Largest dense matrix the programs build (``local``: :math:`nk \times nm` entries, 256 MiB);
a grasp past it is refused before anything is allocated."""


@dataclass(frozen=True, eq=False)
class ForceVariables:
    """How the contact-force variables are laid out, and what they map to.

    ``wrench`` (p x N) maps the variables to a wrench, ``normal`` (n x N) to the normal forces,
    ``local`` (n*k x N) to the local force coordinates of every contact.
    """

    wrench: FloatArray
    normal: FloatArray
    local: FloatArray
    polyhedral: bool
    n: int
    k: int

    @classmethod
    def of(cls, grasp: Grasp) -> ForceVariables:
        """The variables of ``grasp`` (any other argument is an error naming its type)."""
        grasp = as_grasp(grasp)
        n, k = grasp.n_contacts, grasp.local_dim
        size = n * (grasp.n_generators if grasp.is_polyhedral else k)
        if n * k * size > MAX_DENSE_ENTRIES:
            raise ProblemTooLargeError(
                f"the programs of a grasp with {n:,} contacts and {size:,} force variables "
                f"need a dense {n * k:,} x {size:,} matrix, more than MAX_DENSE_ENTRIES = "
                f"{MAX_DENSE_ENTRIES:,} entries; use fewer contacts or edges"
            )
        basis = contact_wrench_basis(grasp)  # (n, p, k)
        n, _, k = basis.shape
        if grasp.is_polyhedral:
            gens = grasp.local_generators  # (n, k, m)
            m = gens.shape[2]
            local = sp.block_diag(list(gens)).toarray()  # (n k, n m)
            normal: FloatArray = np.kron(np.eye(n), np.ones((1, m))).astype(float)
        else:
            local = np.eye(n * k)
            normal = np.kron(np.eye(n), np.eye(1, k)).astype(float)
        wrench = np.asarray(np.hstack(list(basis)) @ local, dtype=float)
        return cls(wrench, normal, local, grasp.is_polyhedral, n, k)

    @property
    def size(self) -> int:
        return int(self.wrench.shape[1])
