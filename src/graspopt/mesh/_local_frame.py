r"""The local, normalised frame in which rays are cast and collisions checked.

World coordinates of an object a long way from the origin carry few significant digits for its
shape: at :math:`10^7` m a double resolves only about :math:`2\cdot10^{-9}` m, far coarser than
the offsets ray casting needs (and Embree, in single precision, resolves 1 m there). Lengths far
from a metre strain the other way: tolerances of the libraries underneath (trimesh, fcl) are
absolute. So every geometric query runs in the object's frame

.. math:: \hat x = k\,(x - o),

with :math:`o` a point at the object (the middle of its bounding box) and :math:`k` the power of
two that brings its largest extent to between 1/2 and 1 (or 1 for a single point). Multiplying by
a power of two is exact in floating point, and the difference of two coordinates near :math:`o`
is exact too (Sterbenz's lemma), so a query gives the same answer wherever the object is and
whatever its size, up to the rounding of the world coordinates themselves.

A caller that already holds coordinates relative to some point :math:`r` near the object (the
mesh code keeps grasps relative to the centre of mass) passes ``relative_to=r``: they are moved
by the small vector :math:`r - o` instead of being made absolute first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray

MAX_EXPONENT = 1000
r"""The scale factor stays within :math:`2^{\pm 1000}` (a finite double at any extent)."""


@dataclass(frozen=True)
class LocalFrame:
    r"""The map :math:`x \mapsto k (x - o)` to an object's local, normalised coordinates.

    Attributes
    ----------
    origin : (3,) ndarray
        The point :math:`o` (world coordinates, metres).
    scale : float
        The factor :math:`k`, a power of two.
    """

    origin: FloatArray
    scale: float

    @classmethod
    def around(cls, points: FloatArray) -> LocalFrame:
        """The frame of the bounding box of ``points`` (finite, shape ``(m, 3)``, ``m >= 1``)."""
        low, high = points.min(axis=0), points.max(axis=0)
        origin = low + 0.5 * (high - low)
        extent = float(np.max(high - low))
        return cls(origin, power_of_two_scale(extent))

    def to_local(self, points: FloatArray, relative_to: FloatArray | None = None) -> FloatArray:
        """Local coordinates of ``points`` (world ones, or relative to ``relative_to``)."""
        shift = -self.origin if relative_to is None else relative_to - self.origin
        with np.errstate(over="ignore", invalid="ignore"):  # (the callers check what is finite)
            return (points + shift) * self.scale

    def to_world(self, local: FloatArray, relative_to: FloatArray | None = None) -> FloatArray:
        """The inverse of :meth:`to_local`."""
        shift = self.origin if relative_to is None else self.origin - relative_to
        return local / self.scale + shift


def power_of_two_scale(extent: float) -> float:
    r"""The power of two :math:`k` with :math:`k \cdot` ``extent`` in ``(1/2, 1]`` (1 for 0).

    Examples
    --------
    >>> power_of_two_scale(0.04), power_of_two_scale(3e-9) == 2.0**28
    (16.0, True)
    """
    if not extent > 0 or not math.isfinite(extent):
        return 1.0
    _, exponent = math.frexp(extent)  # extent = m * 2**exponent, m in [0.5, 1)
    return math.ldexp(1.0, -min(max(exponent, -MAX_EXPONENT), MAX_EXPONENT))
