r"""Closed-form support functions of the wrench set.

For a unit direction :math:`u` in wrench space, contact i sees the local components
:math:`u_i = B_i^\top u = (u_{n,i}, u_{t,i}[, u_{\tau,i}])` (:math:`B_i` from
:func:`~graspopt.core.contact_wrench_basis`) and its *score* — the best it can push along :math:`u`
with unit normal force:

* pyramid: :math:`s_i(u) = \max_j u_i^\top e_{ij}`;
* exact cone: :math:`s_i(u) = u_{n,i} + \mu_i\|u_{t,i}\|` (soft finger: :math:`+\,\gamma_i|u_{\tau,i}|`).

The force set turns scores into :math:`h(u)` (see :class:`graspopt.core.ForceSet`):
:math:`h_{L_1} = \max(0, \max_i s_i)`, :math:`h_{L_\infty} = \sum_i \max(0, s_i)`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidGraspError
from ._arrays import FloatArray, numeric_array
from ._forcesets import L1, ForceSet, as_force_set
from ._grasp import Grasp, as_grasp
from ._wrench import contact_wrench_basis

IntArray = np.ndarray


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
    mu: FloatArray
    torsion: FloatArray
    force_set: ForceSet
    generator_wrenches: FloatArray | None  # (n, m, p)
    flat_wrenches: FloatArray | None = field(init=False)  # (n m, p), contact-major
    first_generator: IntArray = field(init=False)  # (n,): index of contact i's first in flat
    scale: float = field(init=False)
    """Largest wrench norm of a unit-normal-force contact force (the size of the problem)."""
    stacked_basis: FloatArray = field(init=False)  # (p, n k): the B_i side by side
    sample_wrenches: FloatArray | None = None
    """Wrenches that show the set's extent in each coordinate (the generators, or an inscribed
    pyramid's for exact cones, each contact's times its force limit for a box set:
    :meth:`~graspopt.core._forcesets.ForceSet.reach`): what the exact method's scaling and
    tolerances are taken from."""

    def __post_init__(self) -> None:
        n, p, k = self.basis.shape
        stacked = np.ascontiguousarray(self.basis.transpose(1, 0, 2).reshape(p, n * k))
        object.__setattr__(self, "stacked_basis", stacked)
        gw = self.generator_wrenches
        if gw is None:
            flat, first = None, np.zeros(self.basis.shape[0], dtype=np.int64)
            scale = np.max(np.linalg.norm(self.basis, axis=1)) * (1.0 + np.max(self.mu))
        else:
            flat = np.ascontiguousarray(gw.reshape(-1, gw.shape[2]))
            first = gw.shape[1] * np.arange(gw.shape[0])
            scale = np.sqrt(np.max(np.einsum("np,np->n", flat, flat)))
        object.__setattr__(self, "flat_wrenches", flat)
        if self.sample_wrenches is None:
            object.__setattr__(self, "sample_wrenches", flat)
        object.__setattr__(self, "first_generator", first)
        object.__setattr__(self, "scale", float(scale))

    @classmethod
    def of(cls, grasp: Grasp, force_set: ForceSet | str = "l1") -> SupportOracle:
        grasp = as_grasp(grasp)
        fs = as_force_set(force_set)
        fs.check(grasp.n_contacts)
        basis = contact_wrench_basis(grasp)
        torsion = grasp.torsion if grasp.torsion is not None else np.zeros(grasp.n_contacts)
        pyramid = np.einsum("ipk,ikm->imp", basis, grasp.local_generators)
        wrenches = pyramid if grasp.is_polyhedral else None
        sample = fs.reach(pyramid).reshape(-1, basis.shape[1])
        return cls(basis, grasp.mu, torsion, fs, wrenches, sample)

    @property
    def wrench_dim(self) -> int:
        return int(self.basis.shape[1])

    def _directions(self, directions: ArrayLike) -> FloatArray:
        if isinstance(directions, np.ndarray) and directions.dtype == np.float64:
            U = np.atleast_2d(directions)  # (the methods' own calls: no copy, no check)
        else:
            U = np.atleast_2d(numeric_array(directions, "directions"))
            if not np.all(np.isfinite(U)):
                raise InvalidGraspError("directions must be finite")
        if U.ndim != 2 or U.shape[-1] != self.wrench_dim:
            raise InvalidGraspError(
                f"directions must have {self.wrench_dim} components, got shape {U.shape}"
            )
        return U

    def scores(self, directions: ArrayLike) -> FloatArray:
        """Contact scores :math:`s_i(u)`, shape (K, n), for directions of shape (K, p)."""
        U = self._directions(directions)
        if self.generator_wrenches is not None:
            return self._best_generators(U)[0]
        return self._cone_scores(self._local(U))[0]

    def support(self, directions: ArrayLike) -> FloatArray:
        """:math:`h(u)` for each row of ``directions`` (shape (K, p)); not normalised."""
        return self.force_set.support(self.scores(directions))

    def support_points(self, directions: ArrayLike) -> FloatArray:
        r"""Wrenches :math:`w^*_k \in W` with :math:`u_k^\top w^*_k = h(u_k)`, shape (K, p)."""
        U = self._directions(directions)
        if self.flat_wrenches is not None:
            scores, best = self._best_generators(U)
            weights = self.force_set.maximizer(scores)  # (K, n)
            return np.einsum("ki,kip->kp", weights, self.flat_wrenches[best])
        # exact cones: each contact's best unit-normal force leans mu along the tangent part
        local = self._local(U)  # (K, n, k)
        scores, tangential = self._cone_scores(local)
        forces = np.empty_like(local)
        forces[..., 0] = 1.0
        # the unit tangential direction first (each component is at most |u_t|: no overflow even
        # when |u_t| is subnormal), then mu along it
        unit = np.divide(
            local[..., 1:3],
            tangential[..., None],
            out=np.zeros_like(local[..., 1:3]),
            where=tangential[..., None] > 0,
        )
        forces[..., 1:3] = unit * self.mu[:, None]
        if local.shape[2] == 4:
            forces[..., 3] = self.torsion * np.sign(local[..., 3])
        weighted = self.force_set.maximizer(scores)[..., None] * forces  # (K, n, k)
        return weighted.reshape(U.shape[0], -1) @ self.stacked_basis.T

    def _cone_scores(self, local: FloatArray) -> tuple[FloatArray, FloatArray]:
        r"""Exact-cone scores :math:`u_n + \mu\|u_t\| (+\gamma|u_\tau|)` and :math:`\|u_t\|`.

        Each is (K, n), from the local components (K, n, k).
        """
        tangential = np.hypot(local[..., 1], local[..., 2])
        scores = local[..., 0] + self.mu * tangential
        if local.shape[2] == 4:
            scores += self.torsion * np.abs(local[..., 3])
        return scores, tangential

    def _local(self, U: FloatArray) -> FloatArray:
        r"""Each contact's local components :math:`B_i^\top u` of each direction: (K, n, k)."""
        return (U @ self.stacked_basis).reshape(U.shape[0], *self.basis.shape[::2])

    def support_point(self, direction: FloatArray) -> FloatArray:
        r"""A wrench :math:`w^* \in W` with :math:`u^\top w^* = h(u)`, for one direction.

        This is the exact method's inner loop: the polyhedral case skips the batch machinery.
        """
        if self.flat_wrenches is None:
            return self.support_points(direction[None, :])[0]
        if isinstance(self.force_set, L1):  # W = conv(0, w_ij): the best primitive wrench
            values = self.flat_wrenches @ direction
            k = int(values.argmax())
            return self.flat_wrenches[k] if values[k] > 0 else np.zeros(self.wrench_dim)
        scores, best = self._best_generators(direction)
        return self.force_set.maximizer(scores) @ self.flat_wrenches[best]

    def _best_generators(self, U: FloatArray) -> tuple[FloatArray, IntArray]:
        """Each contact's best generator along each direction of ``U`` ((K, p) or (p,)).

        The result is the scores (K, n) and the indices of those generators in
        :attr:`flat_wrenches`.
        """
        assert self.flat_wrenches is not None and self.generator_wrenches is not None
        values = (self.flat_wrenches @ U.T).T  # (K, n m) or (n m,)
        shape = (*values.shape[:-1], *self.generator_wrenches.shape[:2])
        best = values.reshape(shape).argmax(axis=-1) + self.first_generator
        if values.ndim == 1:
            return values[best], best
        return values[np.arange(values.shape[0])[:, None], best], best

    def one_contact_subset(self) -> SupportOracle | None:
        r"""The oracle of the one-contact subset :math:`W_1 \subset W`, or ``None``.

        :math:`W_1 = \operatorname{conv}(0, b_i w_{ij}) \subset W` holds the forces that push with
        one contact at a time. The oracle is given for L∞ and weighted sets (per-contact limits
        :math:`b_i`) with pyramids; for L1 :math:`W_1` is W itself, and the result is ``None`` for
        other sets.

        :math:`W_1` has the same linear span as W and, since :math:`0 \in W_1 \subset W`, the
        same tangent cone at the origin, so the same force-closure verdict, from far fewer and
        simpler support points: one generator, against a sum over the contacts. Its support point
        along u is :math:`b_k w_{kj}` for the largest :math:`b_i w_{ij}^\top u` (the first on
        ties), or 0 when none is positive.
        """
        if self.generator_wrenches is None:
            return None
        if isinstance(self.force_set, L1):
            return self
        if self.force_set.contact_limits(self.basis.shape[0]) is None:
            return None
        scaled = self.force_set.reach(self.generator_wrenches)
        return SupportOracle(self.basis, self.mu, self.torsion, L1(), scaled, self.sample_wrenches)

    def span(self) -> FloatArray:
        """Columns spanning the linear hull of the wrench set (each contact's admissible forces)."""
        if self.generator_wrenches is not None:
            return self.generator_wrenches.reshape(-1, self.wrench_dim).T
        cols = [self.basis[:, :, 0]]
        cols.append(
            (self.basis[:, :, 1:3] * (self.mu > 0)[:, None, None])
            .transpose(0, 2, 1)
            .reshape(-1, self.wrench_dim)
        )
        if self.basis.shape[2] == 4:
            cols.append(self.basis[:, :, 3] * (self.torsion > 0)[:, None])
        return np.vstack(cols).T


def support(grasp: Grasp, directions: ArrayLike, norm: ForceSet | str = "l1") -> FloatArray:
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
