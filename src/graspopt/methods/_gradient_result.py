"""The derivatives of a quality value, as data (computed by :mod:`graspopt.methods.gradient`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core._arrays import FloatArray

GRADIENT_STATUSES = {
    "differentiable": "a unique nearest facet (or face, for curved sets), its foot point strictly "
    "inside it, every other facet certified farther by more than the bracket: the arrays are the "
    "gradient",
    "nondifferentiable": "several facets are nearest, or the face's weights are not unique (a "
    "non-simplicial facet), or a contact is on the edge of being active: the arrays are one "
    "subgradient and ``subgradients`` lists the gradients of the smooth pieces met here",
    "uncertified": "the arrays are the derivative of the face found, but that it is the only "
    "nearest one could not be shown (a run stopped early, a near tie not resolved, a torque axis "
    "switch of the default tangent frame)",
}
"""Every status of a :class:`QualityGradient`, and what it means."""


@dataclass(frozen=True)
class ContactGradient:
    """One (sub)gradient: derivatives with respect to each contact's point, normal and friction.

    Attributes
    ----------
    points : ndarray, (n, d)
    normals : ndarray, (n, d)
        Tangent to the unit sphere at each normal (a normal's length does not count).
    mu : ndarray, (n,)
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray

    def dot(self, points: Any = 0.0, normals: Any = 0.0, mu: Any = 0.0) -> float:
        """The directional derivative along a change of the points, normals and frictions."""
        return float(
            np.sum(self.points * np.asarray(points, dtype=float))
            + np.sum(self.normals * np.asarray(normals, dtype=float))
            + np.sum(self.mu * np.asarray(mu, dtype=float))
        )


@dataclass(frozen=True)
class QualityGradient:
    r"""The derivatives of a grasp's (signed) quality with respect to its contacts.

    Attributes
    ----------
    value : float
        The value differentiated: Q for a force-closure grasp, :math:`-D` (minus the distance by
        which it misses, :mod:`graspopt.methods._signed`) otherwise.
    points, normals, mu : ndarray
        :math:`\partial/\partial p_i` (n, d), :math:`\partial/\partial n_i` (n, d, tangent to the
        unit sphere) and :math:`\partial/\partial \mu_i` (n,): the gradient where ``status`` is
        ``"differentiable"``, else one element of the (Clarke) subdifferential.
    status : str
        One of :data:`GRADIENT_STATUSES`.
    direction : ndarray, (p,)
        The unit wrench direction :math:`a` of the face differentiated (the foot point is
        ``value * direction``).
    weights : ndarray
        The generator weights :math:`\alpha_{ij}` of the foot point, (n, m) (for exact cones,
        (n, 1): the weight of each contact's support point).
    margin : float
        How much farther than ``|value|`` every other face is certified to be (0 when none is
        certified): a change of the wrenches smaller than this keeps the same face.
    subgradients : tuple of ContactGradient
        For ``"nondifferentiable"``: the gradients of the smooth pieces found (of each nearest
        facet, or of each basic representation of the foot point); their convex hull lies in the
        Clarke subdifferential, and ``complete`` says whether it is all of it.
    complete : bool
        Whether ``subgradients`` spans the whole subdifferential (every nearest facet was found
        and certified to be the only ones).
    reason : str
        Why the status is what it is.
    """

    value: float
    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    status: str
    direction: FloatArray
    weights: FloatArray
    margin: float = 0.0
    subgradients: tuple[ContactGradient, ...] = field(default=(), repr=False)
    complete: bool = True
    reason: str = ""

    @property
    def differentiable(self) -> bool:
        """Whether the arrays are the gradient (``status == "differentiable"``)."""
        return self.status == "differentiable"

    @property
    def contact_gradient(self) -> ContactGradient:
        """The arrays as a :class:`ContactGradient`."""
        return ContactGradient(self.points, self.normals, self.mu)

    def dot(self, points: Any = 0.0, normals: Any = 0.0, mu: Any = 0.0) -> float:
        """The directional derivative along a change of the points, normals and frictions."""
        return self.contact_gradient.dot(points, normals, mu)

    def __repr__(self) -> str:
        entries = np.concatenate([self.points.ravel(), self.normals.ravel(), self.mu.ravel()])
        top = float(np.max(np.abs(entries), initial=0.0))
        norm = top * math.sqrt(float(np.sum((entries / top) ** 2))) if 0 < top < math.inf else top
        extra = f", {len(self.subgradients)} subgradients" if self.subgradients else ""
        return (
            f"QualityGradient(value={self.value:.6g}, status={self.status!r}, "
            f"|grad|={norm:.6g}{extra})"
        )


__all__ = ["GRADIENT_STATUSES", "ContactGradient", "QualityGradient"]
