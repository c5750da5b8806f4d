r"""Provable bounds from a solver's inexact answer to the support program.

A solver returns forces x and multipliers z that satisfy the program's conditions to its own
tolerance, no better. The exact method needs more: every point it adds to its inner polytope must
lie in W, and every support value it takes as an upper bound on Q must be one. Both follow from
the answer by two small repairs, whatever the solver and however inexact it is.

**A point of W** (:func:`feasible_forces`). The forces are moved into the friction cones — a
negative generator weight or normal force to 0, a tangential force longer than :math:`\mu f_n`
shortened to it, a torsion beyond :math:`\gamma f_n` clipped — and then scaled by
:math:`\theta = \min(1, \min_r b_r / (A_g g)_r)` into the force set
:math:`\{g \ge 0 : A_g g \le b_g\}` (which holds 0, since :math:`b_g \ge 0`). The wrench
:math:`M x'` of the repaired forces is in W, so :math:`u^\top M x' \le h_W(u)`.

**An upper bound on** :math:`h_W(u)` (:func:`dual_bound`). For the program
:math:`\max\{u^\top M x : s = b - A x \in K\}`, i.e. :math:`\min c^\top x` with
:math:`c = -M^\top u`, take the multipliers projected onto the dual cone, :math:`z^+ = \Pi_{K^*}(z)`,
and their stationarity residual :math:`r = c + A^\top z^+`. For every feasible x,

.. math::

    u^\top M x = -c^\top x = z^{+\top} (b - s) - r^\top x \le b^\top z^+ + \sum_j |r_j|\, X_j ,

since :math:`z^{+\top} s \ge 0`, with :math:`X_j \ge |x_j|` on the feasible set
(:func:`variable_bounds`: a generator weight or a normal force is at most the contact's largest
normal force :math:`\bar g_i = \max_{g \in P} g_i`, a tangential component at most
:math:`\mu_i \bar g_i`, a torsion at most :math:`\gamma_i \bar g_i`). The bound holds for any z;
it is tight when z is the exact dual.

The two numbers bracket :math:`h_W(u)`, and their difference is the solver's error on this
direction, as a wrench length: the exact method's bracket on Q, built from them, is a theorem.
"""

from __future__ import annotations

import numpy as np

from ..core._arrays import FloatArray
from ..core._forcesets import ForceSet
from ..core._grasp import Grasp
from ..solvers import ConicProgram
from ._variables import ForceVariables


def feasible_forces(
    grasp: Grasp, variables: ForceVariables, force_set: ForceSet, x: FloatArray
) -> FloatArray:
    """The forces ``x`` moved into the friction cones and the force set (see the module docstring)."""
    fv = variables
    x = np.nan_to_num(np.asarray(x, dtype=float), nan=0.0, posinf=0.0, neginf=0.0)
    if fv.polyhedral:
        x = np.maximum(x, 0.0)
    else:
        forces = x.reshape(fv.n, fv.k).copy()
        normal = np.maximum(forces[:, 0], 0.0)
        forces[:, 0] = normal
        tangent = forces[:, 1 : min(fv.k, 3)]
        length = np.linalg.norm(tangent, axis=1)
        reach = grasp.mu * normal
        shrink = np.where(length > reach, reach / np.where(length > 0, length, 1.0), 1.0)
        forces[:, 1 : min(fv.k, 3)] = tangent * shrink[:, None]
        if fv.k == 4:
            assert grasp.torsion is not None
            twist = grasp.torsion * normal
            forces[:, 3] = np.clip(forces[:, 3], -twist, twist)
        x = forces.reshape(-1)
    A_g, b_g = force_set.polyhedron(fv.n)
    load = A_g @ (fv.normal @ x)
    over = load > b_g
    if np.any(over):
        x = x * float(np.min(b_g[over] / load[over]))
    return x


def variable_bounds(grasp: Grasp, variables: ForceVariables, force_set: ForceSet) -> FloatArray:
    r"""Bounds :math:`X_j \ge |x_j|` on the feasible set of the support program."""
    fv = variables
    g_max = np.asarray(force_set.support(np.eye(fv.n)), dtype=float)  # (n,): max g_i over P
    if fv.polyhedral:
        return np.repeat(g_max, fv.size // fv.n)
    per_contact = [np.ones(fv.n), grasp.mu, grasp.mu][: min(fv.k, 3)]
    if fv.k == 4:
        assert grasp.torsion is not None
        per_contact.append(grasp.torsion)
    return (np.column_stack(per_contact) * g_max[:, None]).reshape(-1)


def dual_bound(
    program: ConicProgram, c: FloatArray, duals: FloatArray, bounds: FloatArray
) -> float:
    r"""An upper bound on :math:`-\min c^\top x` from any multipliers (see the module docstring).

    ``duals`` is in the convention of :class:`~graspopt.solvers.Solution` (:math:`z = -`
    ``duals``); a non-finite one gives ``inf``.
    """
    z = _dual_cone_projection(program, -np.asarray(duals, dtype=float))
    with np.errstate(all="ignore"):
        r = c + program.A.T @ z
        bound = float(program.b @ z + np.abs(r) @ bounds)
    return bound if np.isfinite(bound) else float("inf")


def _dual_cone_projection(program: ConicProgram, z: FloatArray) -> FloatArray:
    r""":math:`\Pi_{K^*}(z)`: the zero cone's dual is the whole space; the others are self-dual."""
    out = z.copy()
    start = 0
    for cone in program.cones:
        block = out[start : start + cone.dim]
        if cone.kind == "nonneg":
            np.maximum(block, 0.0, out=block)
        elif cone.kind == "soc":
            block[:] = _soc_projection(block)
        start += cone.dim
    return out


def _soc_projection(v: FloatArray) -> FloatArray:
    r"""The projection of :math:`v = (t, y)` onto :math:`\{(t, y) : \|y\| \le t\}`."""
    t, y = float(v[0]), v[1:]
    length = float(np.linalg.norm(y))
    if length <= t:
        return v
    if length <= -t:
        return np.zeros_like(v)
    half = 0.5 * (t + length)
    return np.concatenate([[half], (half / length) * y])
