r"""The friction-cone constraints, built once for every program.

Every program constrains the contact-force variables x (see :mod:`._variables`) to the friction
cones. In the conic form of :mod:`graspopt.solvers` (:math:`b - A x \in K`, here with
:math:`b = 0`) the rows are

* polyhedral cones: :math:`\alpha \ge 0` (one non-negative row per generator weight);
* exact cones: :math:`f_{n,i} \ge 0`; :math:`(\mu_i f_{n,i}, f_{t,i}) \in \mathcal Q^3` when
  :math:`\mu_i > 0`, else :math:`f_{t,i} = 0`; a soft finger adds
  :math:`|\tau_{n,i}| \le \gamma_i f_{n,i}` when :math:`\gamma_i > 0`, else :math:`\tau_{n,i} = 0`.

The force-closure program asks for forces *strictly* inside the cones, by a margin t:
:math:`\alpha \ge t`, :math:`f_n \ge t`, :math:`(\mu f_n - t, f_t) \in \mathcal Q^3`,
:math:`\gamma f_n - |\tau_n| \ge t`. :attr:`FrictionRows.margin` is the column of t in those rows
(zero in the equality rows of frictionless tangents, which have no interior).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray
from ..core._grasp import Grasp
from ..solvers import Cone
from ._variables import ForceVariables


@dataclass(frozen=True, eq=False)
class FrictionRows:
    r"""Rows :math:`-(A x + \text{margin}\; t) \in K` of the friction cones (``b = 0``)."""

    A: FloatArray
    margin: FloatArray
    cones: tuple[Cone, ...]

    @property
    def size(self) -> int:
        return int(self.A.shape[0])


def friction_rows(grasp: Grasp, variables: ForceVariables) -> FrictionRows:
    """The friction-cone constraints of ``grasp`` on ``variables`` (see the module docstring)."""
    fv = variables
    if fv.polyhedral:
        return FrictionRows(-np.eye(fv.size), np.ones(fv.size), (Cone("nonneg", fv.size),))
    n, k = fv.n, fv.k
    blocks: list[FloatArray] = [-fv.normal]  # f_n >= 0 (the SOC alone does not imply it)
    margins = [np.ones(n)]
    cones = [Cone("nonneg", n)]
    if k == 4:
        assert grasp.torsion is not None
        tau: FloatArray = np.kron(np.eye(n), np.eye(1, k, 3)).astype(float)
        gam = grasp.torsion[:, None] * fv.normal
        twisting = grasp.torsion > 0  # (torsion 0: tau = 0, an equality with no interior)
        blocks += [(tau - gam)[twisting], (-tau - gam)[twisting], tau[~twisting]]
        margins += [np.ones(2 * int(twisting.sum())), np.zeros(int((~twisting).sum()))]
        cones += [Cone("nonneg", 2 * int(twisting.sum())), Cone("zero", int((~twisting).sum()))]
    for i in range(n):
        tangent = np.zeros((2, fv.size))
        tangent[0, i * k + 1] = tangent[1, i * k + 2] = -1.0
        if grasp.mu[i] > 0:  # (mu f_n, f_t) in the Lorentz cone
            head = np.zeros((1, fv.size))
            head[0, i * k] = -grasp.mu[i]
            blocks.append(np.vstack([head, tangent]))
            margins.append(np.array([1.0, 0.0, 0.0]))
            cones.append(Cone("soc", 3))
        else:  # a frictionless contact in an exact-cone grasp: f_t = 0
            blocks.append(tangent)
            margins.append(np.zeros(2))
            cones.append(Cone("zero", 2))
    return FrictionRows(np.vstack(blocks), np.concatenate(margins), tuple(cones))


def merged(cones: list[Cone] | tuple[Cone, ...]) -> tuple[Cone, ...]:
    """Join consecutive non-negative blocks and drop empty ones (fewer, larger cones)."""
    out: list[Cone] = []
    for cone in cones:
        if out and cone.kind == "nonneg" and out[-1].kind == "nonneg":
            out[-1] = Cone("nonneg", out[-1].dim + cone.dim)
        elif cone.dim > 0:
            out.append(cone)
    return tuple(out)
