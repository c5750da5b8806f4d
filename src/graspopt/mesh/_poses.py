r"""Poses of parallel-jaw grasps in 3-D: centre, closing axis, approach angle, and their frames.

Grasp frame (Dex-Net's convention): a grasp is a centre :math:`c`, a unit closing axis :math:`a`
(from jaw 1 to jaw 2) and an approach angle :math:`\theta` about it. The approach direction — from
the palm towards the fingertips — is

.. math:: x(\theta) = \cos\theta\, b_0 + \sin\theta\, (a \times b_0),
          \qquad b_0 = \frac{a \times e_z}{\|a \times e_z\|}\ (a \times e_x \text{ when } a \parallel e_z),

and the frame is :math:`R = [x, a, x \times a]`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InvalidGraspError


def reference_directions(axes: np.ndarray) -> np.ndarray:
    """:math:`b_0`, a unit vector orthogonal to each axis (the approach at θ = 0)."""
    ref = np.cross(axes, np.array([0.0, 0.0, 1.0]))
    small = np.linalg.norm(ref, axis=1) < 1e-6
    ref[small] = np.cross(axes[small], np.array([1.0, 0.0, 0.0]))
    return ref / np.linalg.norm(ref, axis=1)[:, None]


def grasp_frames(axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    r"""Rotation matrices (n, 3, 3) with columns approach, axis, approach × axis.

    Parameters
    ----------
    axes : array_like, shape (n, 3)
        The closing axes :math:`a`, of any nonzero length (they are normalised).
    angles : array_like, shape (n,)
        The approach angles :math:`\theta`, in radians.

    Returns
    -------
    ndarray, shape (n, 3, 3)
        :math:`R = [x(\theta), a, x(\theta) \times a]` of each grasp (see :mod:`._poses`).
    """
    a = np.asarray(axes, dtype=float).reshape(-1, 3)
    a = a / np.linalg.norm(a, axis=1)[:, None]
    b0 = reference_directions(a)
    ang = np.asarray(angles, dtype=float).reshape(-1)
    x = np.cos(ang)[:, None] * b0 + np.sin(ang)[:, None] * np.cross(a, b0)
    return np.stack([x, a, np.cross(x, a)], axis=2)


def frame_angle(frames_a: np.ndarray, frames_b: np.ndarray) -> np.ndarray:
    """Rotation angle between gripper frames, up to the jaw swap (π about the approach)."""
    swap = np.diag([1.0, -1.0, -1.0])
    tr = np.einsum("...ji,...ji->...", frames_a, frames_b)
    tr_swapped = np.einsum("...ji,...jk,kk->...", frames_a, frames_b, swap)
    best = np.maximum(tr, tr_swapped)
    return np.arccos(np.clip((best - 1.0) / 2.0, -1.0, 1.0))


UNIT_ROUNDING = 4 * float(np.finfo(float).eps)
"""An axis whose length is 1 within this is unit already, and is not divided by its length
again (which would move it by a unit in the last place, and the contacts found with it)."""


@dataclass(frozen=True, eq=False)
class GraspPoses:
    r"""Poses of ``n`` parallel-jaw grasps: centres, unit closing axes, approach angles.

    Each field is read as rows (``reshape(-1, 3)`` or ``reshape(-1)``), so one pose may be given
    as flat 3-vectors and a scalar angle.

    Attributes
    ----------
    centers : ndarray, shape (n, 3)
        The grasp centres :math:`c`, in metres: the jaws close towards :math:`c` from
        :math:`c \mp \tfrac{W}{2} a` (:func:`close_jaws`).
    axes : ndarray, shape (n, 3)
        The closing axes :math:`a`, from jaw 1 to jaw 2, normalised on input (an axis of unit
        length within :data:`UNIT_ROUNDING` is kept as it is).
    angles : ndarray, shape (n,)
        The approach angles :math:`\theta` about the axes, in radians (see :mod:`._poses`).

    Raises
    ------
    InvalidGraspError
        If the fields do not have one row per grasp, hold NaN or inf, or an axis has zero length.
    """

    centers: np.ndarray
    axes: np.ndarray
    angles: np.ndarray

    def __post_init__(self) -> None:
        c = np.asarray(self.centers, dtype=float).reshape(-1, 3)
        a = np.asarray(self.axes, dtype=float).reshape(-1, 3)
        t = np.asarray(self.angles, dtype=float).reshape(-1)
        if not (len(c) == len(a) == len(t)):
            raise InvalidGraspError(
                f"centers, axes and angles must have one row per grasp: {len(c)}, {len(a)}, {len(t)}"
            )
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(a)) and np.all(np.isfinite(t))):
            raise InvalidGraspError("grasp poses contain NaN or inf")
        length = np.linalg.norm(a, axis=1)
        if np.any(length <= 1e-12):
            raise InvalidGraspError(f"grasp axis {int(np.argmin(length))} has zero length")
        unit = np.abs(length - 1.0) <= UNIT_ROUNDING  # (kept as they are: a table round-trips)
        object.__setattr__(self, "centers", c)
        object.__setattr__(self, "axes", a / np.where(unit, 1.0, length)[:, None])
        object.__setattr__(self, "angles", t)

    def __len__(self) -> int:
        return len(self.centers)

    def __repr__(self) -> str:
        return f"GraspPoses({len(self)} grasps)"

    def frames(self) -> np.ndarray:
        """The grasp frames: columns approach, axis, approach × axis (:func:`grasp_frames`).

        Returns
        -------
        ndarray, shape (n, 3, 3)
            The rotation [x, a, x × a] of each grasp.
        """
        return grasp_frames(self.axes, self.angles)

    def take(self, index: Any) -> GraspPoses:
        """Some of the grasps: those ``index`` selects.

        Parameters
        ----------
        index : int, slice or array_like of int or bool
            A NumPy index into the grasps.

        Returns
        -------
        GraspPoses
            The selected poses, in the order of ``index``.
        """
        return GraspPoses(self.centers[index], self.axes[index], self.angles[index])

    def transformed(self, rotation: Any, translation: Any = None) -> GraspPoses:
        """The same grasps after the rigid motion x -> R x + t of the object they hold.

        Parameters
        ----------
        rotation : array_like, shape (3, 3)
            The rotation R (not checked: pass a proper rotation).
        translation : array_like, shape (3,), optional
            The translation t, in metres; default none.

        Returns
        -------
        GraspPoses
            Centres R c + t, and axes and approach angles of the frames R [x, a, x × a].
        """
        rot = np.asarray(rotation, dtype=float)
        t = np.zeros(3) if translation is None else np.asarray(translation, dtype=float)
        frames = rot[None] @ self.frames()
        axes = frames[:, :, 1]
        b0 = reference_directions(axes)
        x = frames[:, :, 0]
        angles = np.arctan2(
            np.einsum("ij,ij->i", x, np.cross(axes, b0)), np.einsum("ij,ij->i", x, b0)
        )
        return GraspPoses(self.centers @ rot.T + t, axes, angles)
