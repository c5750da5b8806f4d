r"""Closed-form support functions of the wrench set.

For a unit direction :math:`u` in wrench space, contact i sees the local components
:math:`u_i = B_i^\top u = (u_{n,i}, u_{t,i}[, u_{\tau,i}])` (:math:`B_i` from
:func:`~graspopt.contact_wrench_basis`) and its *score* — the best it can push along :math:`u`
with unit normal force:

* pyramid: :math:`s_i(u) = \max_j u_i^\top e_{ij}`;
* exact cone: :math:`s_i(u) = u_{n,i} + \mu_i\|u_{t,i}\|` (soft finger: :math:`+\,\gamma_i|u_{\tau,i}|`).

The force set turns scores into :math:`h(u)` (see :mod:`graspopt.forcesets`):
:math:`h_{L_1} = \max(0, \max_i s_i)`, :math:`h_{L_\infty} = \sum_i \max(0, s_i)`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .contacts import FloatArray
from .errors import InvalidGraspError
from .forcesets import ForceSet, as_force_set
from .grasp import Grasp
from .wrench import contact_wrench_basis


@dataclass(frozen=True, eq=False)
class SupportOracle:
    """The support function and support points of one grasp's wrench set, set up once.

    Parameters
    ----------
    grasp : Grasp
    force_set : ForceSet

    Examples
    --------
    >>> from graspopt import Grasp, L1
    >>> oracle = SupportOracle.of(Grasp([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.5), L1())
    >>> oracle.support([[0.0, 0.0, 1.0]]).round(3).tolist()
    [0.5]
    """

    basis: FloatArray  # (n, p, k)
    generators: FloatArray | None  # (n, k, m) for polyhedral cones, else None
    mu: FloatArray
    torsion: FloatArray
    force_set: ForceSet
    generator_wrenches: FloatArray | None  # (n, m, p)

    @classmethod
    def of(cls, grasp: Grasp, force_set: ForceSet | str = "l1") -> SupportOracle:
        fs = as_force_set(force_set)
        fs.check(grasp.n_contacts)
        basis = contact_wrench_basis(grasp)
        gens = grasp.local_generators if grasp.is_polyhedral else None
        torsion = grasp.torsion if grasp.torsion is not None else np.zeros(grasp.n_contacts)
        wrenches = np.einsum("ipk,ikm->imp", basis, gens) if gens is not None else None
        return cls(basis, gens, grasp.mu, torsion, fs, wrenches)

    @property
    def wrench_dim(self) -> int:
        return int(self.basis.shape[1])

    def _directions(self, directions: ArrayLike) -> FloatArray:
        U = np.atleast_2d(np.asarray(directions, dtype=float))
        if U.shape[-1] != self.wrench_dim:
            raise InvalidGraspError(
                f"directions must have {self.wrench_dim} components, got shape {U.shape}"
            )
        return U

    def scores(self, directions: ArrayLike) -> FloatArray:
        """Contact scores :math:`s_i(u)`, shape (K, n), for directions of shape (K, p)."""
        U = self._directions(directions)
        if self.generator_wrenches is not None:
            return np.max(np.einsum("kp,imp->kim", U, self.generator_wrenches), axis=2)
        local = np.einsum("kp,ipj->kij", U, self.basis)
        s = local[..., 0] + self.mu * np.linalg.norm(local[..., 1:3], axis=2)
        if local.shape[2] == 4:
            s = s + self.torsion * np.abs(local[..., 3])
        return s

    def support(self, directions: ArrayLike) -> FloatArray:
        """:math:`h(u)` for each row of ``directions`` (shape (K, p)); not normalised."""
        return self.force_set.support(self.scores(directions))

    def support_point(self, direction: ArrayLike) -> FloatArray:
        """A wrench :math:`w^* \\in W` with :math:`u^\\top w^* = h(u)`."""
        u = self._directions(direction)[0]
        local = np.einsum("p,ipj->ij", u, self.basis)  # (n, k)
        if self.generators is not None:
            values = np.einsum("ij,ijm->im", local, self.generators)
            best = np.argmax(values, axis=1)
            forces = self.generators[np.arange(len(best)), :, best]  # (n, k)
            scores = values[np.arange(len(best)), best]
        else:
            forces = np.zeros_like(local)
            forces[:, 0] = 1.0
            tangent = local[:, 1:3]
            length = np.linalg.norm(tangent, axis=1)
            safe = np.where(length > 0, length, 1.0)
            forces[:, 1:3] = (self.mu / safe)[:, None] * tangent * (length > 0)[:, None]
            if local.shape[1] == 4:
                forces[:, 3] = self.torsion * np.sign(local[:, 3])
            scores = np.einsum("ij,ij->i", local, forces)
        weights = self.force_set.maximizer(scores[None, :])[0]
        return np.einsum("i,ipj,ij->p", weights, self.basis, forces)


def support(
    grasp: Grasp, directions: ArrayLike, norm: ForceSet | str = "l1"
) -> FloatArray:
    r"""The support function :math:`h_W(u) = \max_{w \in W} u^\top w` in closed form.

    Parameters
    ----------
    grasp : Grasp
    directions : array_like, shape (K, p) or (p,)
    norm : {"l1", "linf"} or ForceSet

    Returns
    -------
    ndarray, shape (K,)
    """
    return SupportOracle.of(grasp, norm).support(directions)
