r"""The friction margin: how deep inside the friction cones balanced forces can be, as a program in μ.

A grasp whose contact wrench map has rank p is force closure at friction :math:`\mu` exactly when
some balanced contact forces lie strictly inside every friction cone. The *friction margin*

.. math::

    v(\mu) = \max_{x, t}\ t \quad\text{s.t.}\quad \textstyle\sum_i B_i x_i = 0,\quad
    \sum_i f_{n,i} = 1,\quad f_{n,i} \ge 0,\quad f_{n,i} \ge t,\quad
    \text{cone slack}_i(\mu) \ge t ,

in the local forces :math:`x_i = (f_{n,i}, f_{t,i}[, \tau_i])` (:func:`cone_slacks`): the cone
slack is :math:`\mu f_n - \|f_t\|` for an exact cone (a second-order cone constraint),
:math:`\mu\cos(\pi/E)\, f_n - a_j^\top f_t` for each facet of an E-edge pyramid (a planar
contact's two facets :math:`\mu f_n \mp f_t`), and :math:`\gamma f_n - |\tau|` for a soft
finger's torsion. μ enters only as the coefficient of :math:`f_n` in the cone rows, so the program
is built once and re-solved with new entries (:class:`FrictionMargin`). :math:`v` is
non-decreasing in μ (balanced forces feasible at μ stay feasible at any larger μ, since
:math:`f_n \ge 0`), positive exactly where the grasp is force closure and negative where no
balanced forces reach into all the cones; it may be 0 on an interval below the threshold, where
balanced forces can touch some cones without entering them. The multipliers of the balance rows
price wrenches: where :math:`v \le 0` they give a direction that separates W from the origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..core._arrays import FloatArray, IntArray
from ..core._grasp import Grasp
from ..core._wrench import contact_wrench_basis
from ..errors import InvalidGraspError
from ..solvers import Cone, ConicProgram, Session, get_backend
from ..solvers._base import INACCURATE, OPTIMAL


@dataclass(frozen=True)
class MarginAnswer:
    """The friction margin at one μ: its value, the forces and the balance multipliers."""

    mu: float
    value: float
    forces: FloatArray
    balance_duals: FloatArray


class FrictionMargin:
    r"""The friction-margin program of one grasp, re-solved for every μ (see the module docstring).

    Parameters
    ----------
    grasp : Grasp
        A grasp of hard or soft contacts; its own friction is ignored (every contact gets the
        same μ).
    solver : str, optional
        The backend (default ``"clarabel"``).
    """

    def __init__(self, grasp: Grasp, solver: str | None = None) -> None:
        if grasp.contact == "frictionless":
            raise InvalidGraspError("a frictionless grasp has no friction to vary")
        self.grasp = grasp
        self.basis = contact_wrench_basis(grasp)  # (n, p, k)
        n, p, k = self.basis.shape
        self.n, self.p, self.k = n, p, k
        self.program, self.coefficients = _margin_program(grasp, self.basis)
        self.session: Session = get_backend(solver).open(self.program)

    def solve(self, mu: float) -> MarginAnswer | None:
        r""":math:`v(\mu)` and its forces, or ``None`` if the solver gives no usable answer."""
        sol = self.session.solve(a_values=-mu * self.coefficients)
        if sol.status not in (OPTIMAL, INACCURATE):
            return None
        size = self.n * self.k
        return MarginAnswer(mu, float(sol.x[size]), sol.x[:size], sol.duals[: self.p])


def _margin_program(grasp: Grasp, basis: FloatArray) -> tuple[ConicProgram, FloatArray]:
    r"""The margin program in variables ``(x_1 .. x_n, t)``, built at μ = 1.

    Returns the program, whose ``A_updatable`` entries are μ's, and the coefficients c with
    ``A[updatable] = -μ c`` (the rows are :math:`s = b - Ax \in K`).
    """
    n, p, k = basis.shape
    rows = _Rows(n * k + 1)
    t = n * k
    balance = np.hstack(list(basis))  # (p, n k)
    for r in range(p):
        rows.add(range(n * k), balance[r])
    rows.add([i * k for i in range(n)], np.ones(n), b=1.0)  # sum of normal forces = 1
    cones = [Cone("zero", p + 1)]
    first_nonneg = rows.count
    for i in range(n):  # f_n >= 0 and f_n >= t
        rows.add([i * k], [-1.0])
        rows.add([i * k, t], [-1.0, 1.0])
    if grasp.contact == "soft":
        assert grasp.torsion is not None
        for i in range(n):  # gamma f_n -+ tau >= t
            g = float(grasp.torsion[i])
            rows.add([i * k, i * k + 3, t], [-g, 1.0, 1.0])
            rows.add([i * k, i * k + 3, t], [-g, -1.0, 1.0])
    if grasp.dim == 2 or grasp.cone == "pyramid":
        reach = math.cos(math.pi / grasp.edges) if grasp.dim == 3 else 1.0
        for i in range(n):  # mu c f_n - a . f_t >= t
            for a in _facets(grasp):
                tangent = [i * k + 1 + j for j in range(len(a))]
                rows.add_with_mu(i * k, reach, [*tangent, t], [*a, 1.0])
    rows.add([t], [1.0], b=1.0)  # t <= 1
    cones.append(Cone("nonneg", rows.count - first_nonneg))
    if grasp.dim == 3 and grasp.cone == "exact":
        for i in range(n):  # (mu f_n - t, f_t) in the Lorentz cone
            rows.add_with_mu(i * k, 1.0, [t], [1.0])
            rows.add([i * k + 1], [-1.0])
            rows.add([i * k + 2], [-1.0])
            cones.append(Cone("soc", 3))
    A, updatable = rows.matrix()
    c = np.zeros(n * k + 1)
    c[t] = -1.0
    program = ConicProgram(c, A, rows.b(), tuple(cones), A_updatable=updatable)
    return program, rows.mu_coefficients()


class _Rows:
    """The rows of a program, built one at a time, with the entries that μ multiplies."""

    def __init__(self, columns: int) -> None:
        self.columns = columns
        self.entries: list[tuple[int, int, float]] = []
        self.rhs: list[float] = []
        self.mu_entries: list[tuple[int, int, float]] = []

    @property
    def count(self) -> int:
        return len(self.rhs)

    def add(self, cols: Any, vals: Any, b: float = 0.0) -> None:
        row = self.count
        self.entries += [(row, int(c), float(v)) for c, v in zip(cols, vals, strict=True)]
        self.rhs.append(b)

    def add_with_mu(self, col: int, coefficient: float, cols: Any, vals: Any) -> None:
        """A row with ``-mu * coefficient`` at ``col`` besides ``cols``, ``vals``."""
        self.mu_entries.append((self.count, col, coefficient))
        self.entries.append((self.count, col, -coefficient))
        self.add(cols, vals)

    def b(self) -> FloatArray:
        return np.asarray(self.rhs, dtype=float)

    def mu_coefficients(self) -> FloatArray:
        return np.array([coefficient for _, _, coefficient in self.mu_entries])

    def matrix(self) -> tuple[sp.csc_matrix, IntArray]:
        """The matrix (at μ = 1) and the positions in its ``data`` of μ's entries."""
        r, c, v = (np.array(x) for x in zip(*self.entries, strict=True))
        A = sp.csc_matrix((v, (r.astype(int), c.astype(int))), shape=(self.count, self.columns))
        A.sort_indices()
        positions = []
        for row, col, _ in self.mu_entries:
            start, stop = A.indptr[col], A.indptr[col + 1]
            positions.append(start + int(np.searchsorted(A.indices[start:stop], row)))
        return A, np.asarray(positions, dtype=np.int64)


def _facets(grasp: Grasp) -> list[list[float]]:
    r"""The outward normals a of the friction polygon's facets, in tangent coordinates.

    An E-edge pyramid's polygon is the regular E-gon with vertices at angles
    :math:`2\pi j/E`; its facets' normals are at :math:`2\pi j/E + \pi/E`, at distance
    :math:`\mu\cos(\pi/E)`. A planar contact has the two facets :math:`\pm f_t \le \mu f_n`.
    """
    if grasp.dim == 2:
        return [[1.0], [-1.0]]
    angles = 2 * np.pi * np.arange(grasp.edges) / grasp.edges + np.pi / grasp.edges
    return [[float(np.cos(a)), float(np.sin(a))] for a in angles]


def cone_slacks(grasp: Grasp, x: FloatArray, mu: float) -> FloatArray:
    """How far the local forces ``x`` (n, k) lie inside the cones at friction μ.

    The slacks of the normal forces, then of the cones, then of the torsions (soft fingers): the
    margin program's constraints, measured on the forces themselves.
    """
    normal = x[:, 0]
    out = [normal]
    if grasp.dim == 2:
        out.append(mu * normal - np.abs(x[:, 1]))
    elif grasp.cone == "exact":
        out.append(mu * normal - np.linalg.norm(x[:, 1:3], axis=1))
    else:
        facets = np.asarray(_facets(grasp))  # (E, 2)
        reach = math.cos(math.pi / grasp.edges)
        out.append(mu * reach * normal - np.max(x[:, 1:3] @ facets.T, axis=1))
    if grasp.contact == "soft":
        assert grasp.torsion is not None
        out.append(grasp.torsion * normal - np.abs(x[:, 3]))
    return np.concatenate(out)
