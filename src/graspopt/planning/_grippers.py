r"""Gripper models: a parallel two-jaw gripper and a three-jaw gripper (paper §5).

Both are flat-jawed grippers described in the object's frame by an **orientation** :math:`\theta`.
Jaw :math:`k` has the outward normal

.. math:: a_k(\theta) = (\cos(\theta + \varphi_k),\ \sin(\theta + \varphi_k)),

pointing from the object towards the jaw; the jaw closes along :math:`-a_k` until it touches the
polygon's supporting feature in direction :math:`a_k` (a vertex, or an edge lying flush), and
every contact it makes has the inward normal :math:`-a_k`. Only the orientation decides which
features touch: the object slides into place as the jaws close.

The geometric rules that make a grasp infeasible are concrete and documented on each class; an
infeasible candidate keeps its quality but is marked with the reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core._arrays import FloatArray, bounded_repr, numeric_array, real_number
from ..core._grasp import MAX_FRICTION
from ..errors import InvalidGraspError

GRIPPER_NAMES = ("two-jaw", "three-jaw")


def _positive_length(name: str, value: float | None) -> float | None:
    """``value`` as a positive finite float, or ``None``."""
    if value is None:
        return None
    try:
        return real_number(value, name, positive=True)
    except InvalidGraspError:
        raise InvalidGraspError(
            f"{name} must be positive and finite (or None), got {bounded_repr(value)}"
        ) from None


def _friction_coefficient(mu: float) -> float:
    if isinstance(mu, (bool, np.bool_)) or not isinstance(
        mu, (int, float, np.floating, np.integer)
    ):
        raise InvalidGraspError(f"mu must be a number, got {bounded_repr(mu)}")
    try:
        value = real_number(mu, "mu", minimum=0.0)
    except InvalidGraspError:
        raise InvalidGraspError(f"mu must be finite and >= 0, got {bounded_repr(mu)}") from None
    if value > MAX_FRICTION:
        raise InvalidGraspError(
            f"mu must be at most MAX_FRICTION = {MAX_FRICTION:g}, got {value:g}"
        )
    return value


@dataclass(frozen=True)
class TwoJawGripper:
    r"""A parallel-jaw gripper (paper §5.1).

    The two jaws face each other: :math:`\varphi = (0, \pi)`, so jaw 0 has outward normal
    :math:`a(\theta)` and jaw 1 :math:`-a(\theta)`. The orientations :math:`\theta` and
    :math:`\theta + \pi` are the same grasp, so the planner searches :math:`[0, \pi)`.

    Parameters
    ----------
    max_opening : float, optional
        Widest opening of the jaws. A grasp whose **opening** — the polygon's width along
        :math:`a`, :math:`h(a) + h(-a)` with :math:`h` the support function — exceeds it is
        infeasible. ``None``: no limit.
    jaw_width : float, optional
        Extent of each jaw along the jaw line. ``None`` (the paper's assumption): the jaws are
        wider than any edge, so an edge contact is the whole edge. A finite width places both jaws
        centred on the line through the object's centroid along :math:`a` and clips an edge contact
        to the jaw's extent :math:`|t^\top(x - c)| \le w/2` (:math:`t` the jaw's direction,
        :math:`c` the centroid); a vertex contact outside that extent makes the grasp infeasible.
    mu : float
        Friction coefficient between jaws and object.

    Examples
    --------
    >>> TwoJawGripper(max_opening=3.0, mu=0.4).name
    'two-jaw'
    """

    max_opening: float | None = None
    jaw_width: float | None = None
    mu: float = 0.5
    name: str = field(default="two-jaw", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_opening", _positive_length("max_opening", self.max_opening))
        object.__setattr__(self, "jaw_width", _positive_length("jaw_width", self.jaw_width))
        object.__setattr__(self, "mu", _friction_coefficient(self.mu))

    @property
    def jaw_angles(self) -> FloatArray:
        r"""Offsets :math:`\varphi_k` (radians) of the jaws' outward normals from :math:`\theta`."""
        return np.array([0.0, math.pi])

    @property
    def period(self) -> float:
        r"""Smallest rotation that maps the gripper onto itself: :math:`\pi`."""
        return math.pi


@dataclass(frozen=True)
class ThreeJawGripper:
    r"""A gripper with three flat jaws on the sides of a triangle (paper §5.2).

    Parameters
    ----------
    jaw_directions : tuple of three floats
        Angles :math:`\varphi_k` in **degrees** of the jaws' outward normals in the gripper's frame
        (default ``(0, 120, 240)``: an equilateral triangle). They must spread so that the jaw lines
        bound a triangle (every gap between consecutive directions below 180°).
    finger_length : float, optional
        Length scale of the jaws; see the collision rule. ``None``: jaws as long as needed that
        never collide (both tests skipped, which the plan notes).
    mu : float
        Friction coefficient between jaws and object.

    Notes
    -----
    **Closing model.** The three jaws close synchronously towards the gripper's centre :math:`g`,
    all at the same distance :math:`r` from it. When all touch the object, the jaw lines
    :math:`a_k^\top x = h_k` (:math:`h_k` the polygon's support values) bound a triangle whose
    incircle has centre :math:`g` and radius :math:`r`, found from
    :math:`a_k^\top g + r = h_k,\ k = 0, 1, 2`.

    **Jaws.** Fully closed, the jaws are the three sides of the triangle :math:`T_0` with these
    side normals, centred on :math:`g`, whose perimeter is ``3 * finger_length`` (for the default
    directions: an equilateral triangle of side ``finger_length``), so its inradius is
    :math:`r_0 = 3L / (2\sum_c \cot(\alpha_c/2))` over its corner angles :math:`\alpha_c`. Jaw
    :math:`k` is the side :math:`k` of :math:`T_0`; opening moves it outwards along :math:`a_k`
    without changing its extent along the jaw.

    **Collision rule** (the paper's test, made concrete). A grasp is infeasible when

    1. :math:`r < r_0`: the object lies entirely inside the triangle the jaws form when fully
       closed, so the jaws close on each other before all three touch it; or
    2. a contact falls outside its jaw: a vertex contact beyond the jaw's extent (an edge contact
       is clipped to the extent, and is infeasible only if nothing of it remains).

    Examples
    --------
    >>> g = ThreeJawGripper(finger_length=2.0)
    >>> round(g.closed_inradius, 4), round(g.period, 4)
    (0.5774, 2.0944)
    """

    jaw_directions: tuple[float, float, float] = (0.0, 120.0, 240.0)
    finger_length: float | None = None
    mu: float = 0.5
    name: str = field(default="three-jaw", init=False)

    def __post_init__(self) -> None:
        angles = numeric_array(self.jaw_directions, "jaw_directions", max_size=3)
        if angles.shape != (3,) or not np.all(np.isfinite(angles)):
            raise InvalidGraspError(
                "jaw_directions must be three finite angles in degrees, "
                f"got {bounded_repr(self.jaw_directions)}"
            )
        dirs = (float(angles[0]), float(angles[1]), float(angles[2]))
        gaps = np.diff(np.sort(np.mod(dirs, 360.0)), append=np.min(np.mod(dirs, 360.0)) + 360.0)
        if np.max(gaps) >= 180.0 - 1e-9 or np.min(gaps) <= 1e-9:
            raise InvalidGraspError(
                f"jaw_directions {dirs} do not bound a triangle: the three directions must be "
                "distinct "
                "and every gap between consecutive directions below 180 degrees"
            )
        object.__setattr__(self, "jaw_directions", dirs)
        object.__setattr__(
            self, "finger_length", _positive_length("finger_length", self.finger_length)
        )
        object.__setattr__(self, "mu", _friction_coefficient(self.mu))

    @property
    def jaw_angles(self) -> FloatArray:
        r"""Offsets :math:`\varphi_k` (radians) of the jaws' outward normals from :math:`\theta`."""
        return np.radians(np.asarray(self.jaw_directions, dtype=float))

    @property
    def period(self) -> float:
        r"""Smallest rotation mapping the jaws onto themselves: :math:`2\pi/3` or :math:`2\pi`."""
        phis = np.sort(np.mod(self.jaw_angles, 2 * math.pi))
        shifted = np.sort(np.mod(phis + 2 * math.pi / 3, 2 * math.pi))
        diff = np.abs(np.angle(np.exp(1j * (shifted - phis))))
        return 2 * math.pi / 3 if np.all(diff < 1e-9) else 2 * math.pi

    def closed_triangle(self) -> FloatArray | None:
        """Corners of the closed triangle :math:`T_0` about the origin (``None`` if unlimited).

        Row ``k`` is the corner where side ``k`` (jaw ``k``) ends counter-clockwise; side ``k`` runs
        from corner ``k - 1`` to corner ``k`` in the angular order of the jaws.
        """
        if self.finger_length is None:
            return None
        return closed_corners(self.jaw_angles, self.closed_inradius)

    @property
    def closed_inradius(self) -> float:
        """Inradius :math:`r_0` of the fully closed triangle (0 when ``finger_length`` is None)."""
        if self.finger_length is None:
            return 0.0
        corners = closed_corners(self.jaw_angles, 1.0)
        perimeter = float(np.sum(np.linalg.norm(corners - np.roll(corners, 1, axis=0), axis=1)))
        return 3.0 * self.finger_length / perimeter

    def jaw_extents(self) -> FloatArray | None:
        r"""Extent ``[lo, hi]`` of each jaw along :math:`t_k = R_{90°} a_k`, relative to :math:`g`.

        Shape (3, 2), rows in the order of ``jaw_directions``; ``None`` without ``finger_length``.
        """
        if self.finger_length is None:
            return None
        phis = self.jaw_angles
        corners = closed_corners(phis, self.closed_inradius)
        order = np.argsort(np.mod(phis, 2 * math.pi))
        extents = np.empty((3, 2))
        for pos, k in enumerate(order):
            t = np.array([-math.sin(phis[k]), math.cos(phis[k])])
            ends = np.array([corners[order[pos - 1]] @ t, corners[k] @ t])
            extents[k] = np.sort(ends)
        return extents


def closed_corners(phis: FloatArray, inradius: float) -> FloatArray:
    """Corners of the triangle with side normals at angles ``phis`` and incircle (0, inradius).

    Row ``k`` is the intersection of side ``k`` with the next side counter-clockwise.
    """
    order = np.argsort(np.mod(phis, 2 * math.pi))
    corners = np.empty((3, 2))
    for pos, k in enumerate(order):
        nxt = order[(pos + 1) % 3]
        a = np.array(
            [[math.cos(phis[k]), math.sin(phis[k])], [math.cos(phis[nxt]), math.sin(phis[nxt])]]
        )
        corners[k] = np.linalg.solve(a, [inradius, inradius])
    return corners


Gripper = TwoJawGripper | ThreeJawGripper


def as_gripper(gripper: str | Gripper, mu: float | None = None) -> Gripper:
    """A gripper from ``"two-jaw"``, ``"three-jaw"`` or an instance; ``mu`` overrides friction."""
    if isinstance(gripper, (TwoJawGripper, ThreeJawGripper)):
        obj = gripper
    elif isinstance(gripper, str) and gripper == "two-jaw":
        obj = TwoJawGripper()
    elif isinstance(gripper, str) and gripper == "three-jaw":
        obj = ThreeJawGripper()
    else:
        raise InvalidGraspError(
            f"gripper={bounded_repr(gripper)} is not valid; use 'two-jaw', 'three-jaw', a TwoJawGripper "
            "or a ThreeJawGripper"
        )
    if mu is None:
        return obj
    if isinstance(obj, TwoJawGripper):
        return TwoJawGripper(obj.max_opening, obj.jaw_width, mu)
    return ThreeJawGripper(obj.jaw_directions, obj.finger_length, mu)


def scaled_gripper(gripper: Gripper, factor: float) -> Gripper:
    """The same gripper with every length multiplied by ``factor`` (for the local frame)."""

    def scale(length: float | None) -> float | None:
        return None if length is None else length * factor

    if isinstance(gripper, TwoJawGripper):
        return TwoJawGripper(scale(gripper.max_opening), scale(gripper.jaw_width), gripper.mu)
    return ThreeJawGripper(gripper.jaw_directions, scale(gripper.finger_length), gripper.mu)


__all__ = [
    "GRIPPER_NAMES",
    "Gripper",
    "ThreeJawGripper",
    "TwoJawGripper",
    "as_gripper",
    "closed_corners",
    "scaled_gripper",
]
