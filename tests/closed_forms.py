r"""Closed forms of Q derived by hand for planar grasps (derivations in the docstrings).

All use :math:`s = \sqrt\lambda R`, the torque lever of a unit tangential force at radius R.
"""

from __future__ import annotations

import numpy as np

import graspopt


def antipodal_q1(mu: float, s: float) -> float:
    r"""Two contacts at (±R, 0) pushing inwards.

    The four primitive wrenches are :math:`a, b = (-1, \mp\mu, \mp\mu s)`,
    :math:`c, d = (1, \pm\mu, \mp\mu s)`; :math:`a + b + c + d = 0`, so they span a tetrahedron with
    centroid 0 whose four faces are equidistant from it. The face through a, b, c has normal
    :math:`(b-a)\times(c-a) \propto (-\mu s, s, -1)` and offset :math:`\mu s`:

    .. math:: Q_1 = \frac{\mu s}{\sqrt{1 + s^2 + \mu^2 s^2}}.
    """
    return mu * s / np.sqrt(1.0 + s**2 + mu**2 * s**2)


def antipodal_qinf(mu: float, s: float) -> float:
    r"""Same grasp, L∞: :math:`W = \mathrm{conv}\{0,a,b\} \oplus \mathrm{conv}\{0,c,d\}`.

    Its vertices are a, b, c, d and :math:`a + c = (0,0,-2\mu s)`, :math:`b + d = -(a+c)`,
    :math:`a + d = (0,-2\mu,0)`, :math:`b + c = -(a + d)`. The facet through a, b, a + d, b + d has
    normal :math:`\propto (2\mu s, s, -1)` and offset :math:`2\mu s` (every other vertex lies on
    its inner side); the facet through a, a + c, a + d, normal :math:`(0, s, 1)`, is farther away:

    .. math:: Q_\infty = \frac{2\mu s}{\sqrt{1 + s^2 + 4\mu^2 s^2}}.
    """
    return 2 * mu * s / np.sqrt(1.0 + s**2 + 4 * mu**2 * s**2)


def antipodal_grasp(mu: float, radius: float, lam: float) -> graspopt.Grasp:
    return graspopt.Grasp([[radius, 0], [-radius, 0]], [[-1, 0], [1, 0]], mu, lam=lam)


def disc_three_q1(mu: float, s: float) -> float:
    r"""Three contacts 120° apart on a disc of radius R, normals through the centre.

    A tangential force :math:`\sigma\mu t` (:math:`t` the normal turned by +90°) at :math:`R\hat p`
    has torque :math:`-\sigma\mu R`, so the six wrenches are two equilateral triangles of
    circumradius :math:`\rho = \sqrt{1+\mu^2}` at heights :math:`\mp h`, :math:`h = \mu s`, turned
    by :math:`\pm\beta`, :math:`\beta = \arctan\mu`, from the normals. Their hull is a twisted prism:
    the caps are at distance :math:`h`; a lateral face through two top vertices (angles
    :math:`\beta` and :math:`120° + \beta`) and the bottom vertex at :math:`120° - \beta` has normal
    :math:`(\cos\psi, \sin\psi, b)`, :math:`\psi = 60° + \beta`, with
    :math:`b = \rho(\tfrac12 - c)/(2h)`, :math:`c = \cos(60° - 2\beta)`, at distance
    :math:`\rho(1 + 2c)/(4\sqrt{1 + b^2})`; the other lateral faces are its mirror images:

    .. math:: Q_1 = \min\Bigl(h,\ \frac{\rho(1+2c)}{4\sqrt{1+b^2}}\Bigr).
    """
    h = mu * s
    rho = np.sqrt(1.0 + mu**2)
    beta = np.arctan(mu)
    c = np.cos(np.pi / 3 - 2 * beta)
    b = rho * (0.5 - c) / (2 * h)
    return float(min(h, rho * (1 + 2 * c) / (4 * np.sqrt(1 + b**2))))


def disc_three_grasp(mu: float, radius: float, lam: float) -> graspopt.Grasp:
    phi = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    dirs = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return graspopt.Grasp(radius * dirs, -dirs, mu, lam=lam)
