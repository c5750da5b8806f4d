r"""From a resolved :class:`~._preset.GraspSpec` to a :class:`~._preset.ToolGrasp`.

One routine serves every preset: the tangent frame (the spec's ``tangent``, else its ``frame``
rule), the cosine factors and the slip check from the closing directions, graspopt's
:class:`~graspopt.Grasp` and force set, and the tool's wrench list

.. math:: w_{ij} = c_i \begin{pmatrix} f_{ij} \\ s\,(p_i - c) \times f_{ij} \end{pmatrix},
          \qquad f_{ij} = n_i + \mu_i(\cos\theta_j t_{1,i} + \sin\theta_j t_{2,i}),

contact-major, followed for Dex-Net's soft fingers by the torsion wrenches
:math:`\pm(0,\ s\,\pi r^2 \mu_i c_i n_i)` (all the + ones, then all the − ones, as its
``grasp_matrix`` appends them).
"""

from __future__ import annotations

import numpy as np

from ...core._arrays import FloatArray
from ...core._grasp import Grasp
from ...core._wrench import primitive_wrenches
from ...errors import InvalidGraspError
from ._closing import COSINE_ZERO, cosine_factors, cosine_force_set, slipping_contacts
from ._frames import frame_tangents
from ._preset import GraspSpec, ToolGrasp


def spec_tangents(spec: GraspSpec) -> FloatArray | None:
    """The first tangent of each contact: the stated ``tangent``, else the ``frame`` rule's.

    It is ``None`` for planar or frictionless contacts and for graspopt's own default.
    """
    if spec.dim != 3 or spec.contact == "frictionless":
        return None
    if spec.tangent is not None:
        return spec.tangent
    if spec.frame == "graspopt":
        return None
    return frame_tangents(spec.frame, spec.normals)


def spec_cosines(spec: GraspSpec) -> FloatArray:
    """The cosine factor of each contact (all 1 unless ``cosine_weighted``)."""
    n = spec.n_contacts
    if not spec.cosine_weighted:
        return np.ones(n)
    if spec.cosine is not None:
        return spec.cosine
    if spec.approach is None:
        raise InvalidGraspError(
            "cosine-weighted edges need the closing directions (approach / in_direction) "
            "or the factors (cosine)"
        )
    return cosine_factors(spec.normals, spec.approach)


def _grasp_of(spec: GraspSpec, keep: np.ndarray, tangents: FloatArray | None) -> Grasp:
    return Grasp(
        spec.points[keep],
        spec.normals[keep],
        spec.mu[keep],
        contact=spec.contact,
        cone=spec.cone,
        edges=spec.edges,
        lam=spec.lam,
        center=spec.center,
        torsion=None if spec.torsion is None else spec.torsion[keep],
        tangent=None if tangents is None else tangents[keep],
    )


def assemble_tool_grasp(spec: GraspSpec, convention: str, notes: tuple[str, ...] = ()) -> ToolGrasp:
    """The :class:`~._preset.ToolGrasp` of a resolved spec (see the module docstring)."""
    n = spec.n_contacts
    tangents = spec_tangents(spec)
    cos = spec_cosines(spec)
    slipping = np.zeros(n, dtype=bool)
    if spec.slip_check and spec.approach is not None:
        if tangents is None:
            raise InvalidGraspError("the slip check needs spatial contacts with friction")
        slipping = slipping_contacts(spec.normals, spec.approach, spec.mu, tangents)
    keep = cos > COSINE_ZERO
    everyone = np.ones(n, dtype=bool)
    full = _grasp_of(spec, everyone, tangents)
    grasp = full if np.all(keep) else (_grasp_of(spec, keep, tangents) if np.any(keep) else None)
    force_set = cosine_force_set(spec.norm, cos[keep] if np.any(keep) else np.ones(1))
    w = primitive_wrenches(full) * cos[:, None, None]  # (n, m, p): the tool's scaled wrenches
    m, p = w.shape[1], w.shape[2]
    blocks = [w.reshape(-1, p)]
    contact_of = [np.repeat(np.arange(n), m)]
    free = [np.zeros(n * m, dtype=bool)]
    if spec.soft_fingers:
        if spec.dim != 3 or spec.finger_radius is None:
            raise InvalidGraspError(
                "Dex-Net's soft fingers need spatial contacts and finger_radius"
            )
        scale = np.sqrt(spec.lam) * np.pi * spec.finger_radius**2 * spec.mu * cos
        torsion = np.hstack([np.zeros((n, 3)), scale[:, None] * full.normals])
        blocks += [torsion, -torsion]
        contact_of += [np.arange(n), np.arange(n)]
        free += [np.ones(n, dtype=bool), np.ones(n, dtype=bool)]
    return ToolGrasp(
        convention=convention,
        spec=spec,
        grasp=grasp,
        force_set=force_set,
        wrenches=np.vstack(blocks),
        contact_of=np.concatenate(contact_of),
        free=np.concatenate(free),
        slipping=slipping,
        notes=notes,
    )


__all__ = ["assemble_tool_grasp", "spec_cosines", "spec_tangents"]
