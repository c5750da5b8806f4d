"""Generator weights turned into each contact's active forces (:class:`ActiveForces`)."""

from __future__ import annotations

import functools

import numpy as np

from ...core._arrays import FloatArray
from ...core._contacts import edge_directions
from ...core._grasp import Grasp
from ...core._wrench_derivatives import ActiveForces


def pyramid_forces(grasp: Grasp, weights: FloatArray) -> ActiveForces:
    r"""The active forces of generator weights :math:`\alpha` (n, m) of a pyramid grasp.

    The generators are those of :func:`~graspopt.core._contacts.local_generators`: a planar
    cone's :math:`n \pm \mu t`, a spatial one's :math:`n + \mu(\cos\theta_j t_1 + \sin\theta_j
    t_2)`, a soft finger's those with torsion :math:`+\gamma` then :math:`-\gamma`.
    """
    n, d = grasp.n_contacts, grasp.dim
    normal = weights.sum(axis=1)
    torsion = np.zeros(n)
    if grasp.contact == "frictionless":
        tangential = np.zeros((n, d - 1))
    elif d == 2:
        tangential = (weights[:, 0] - weights[:, 1])[:, None]
    else:
        directions = edge_directions(grasp.edges)
        m = grasp.edges
        if grasp.contact == "soft":
            tangential = weights[:, :m] @ directions + weights[:, m:] @ directions
            assert grasp.torsion is not None
            torsion = grasp.torsion * (weights[:, :m].sum(axis=1) - weights[:, m:].sum(axis=1))
        else:
            tangential = weights @ directions
    return ActiveForces(normal, tangential, torsion, "grasp")


def generator_units(grasp: Grasp) -> FloatArray:
    r"""Each generator's local force with the friction taken out, (n, m, k) (read-only).

    :math:`(1, \cos\theta_j, \sin\theta_j[, \sigma_j])` (planar :math:`(1, \pm 1)`,
    frictionless :math:`(1)`): the weights' aggregates :class:`ActiveForces` are linear in these,
    so two weight vectors with the same aggregates have the same derivatives (the generators of
    one pyramid are coplanar: many weights give one force).
    """
    return contact_units(grasp.contact, grasp.dim, grasp.edges, grasp.n_contacts)


@functools.lru_cache(maxsize=256)
def contact_units(contact: str, dim: int, edges: int, n: int) -> FloatArray:
    """:func:`unit_table` for each of n contacts, (n, m, k) (a read-only broadcast view)."""
    table = unit_table(contact, dim, edges)
    return np.broadcast_to(table, (n, *table.shape))


@functools.lru_cache(maxsize=64)
def unit_table(contact: str, dim: int, edges: int) -> FloatArray:
    """One contact's generator units (m, k) (see :func:`generator_units`)."""
    if contact == "frictionless":
        table = np.ones((1, 1))
    elif dim == 2:
        table = np.array([[1.0, 1.0], [1.0, -1.0]])
    else:
        table = np.concatenate([np.ones((edges, 1)), edge_directions(edges)], axis=1)
        if contact == "soft":
            plus = np.concatenate([table, np.ones((edges, 1))], axis=1)
            minus = np.concatenate([table, -np.ones((edges, 1))], axis=1)
            table = np.concatenate([plus, minus], axis=0)
    table.setflags(write=False)
    return table


__all__ = ["contact_units", "generator_units", "pyramid_forces", "unit_table"]
