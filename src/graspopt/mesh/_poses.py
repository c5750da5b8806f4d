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

from ..core._arrays import FloatArray, numeric_array
from ..errors import InvalidGraspError
from ._checks import MAX_ROWS, direction_rows, rigid_motion, vector_rows


def reference_directions(axes: np.ndarray) -> np.ndarray:
    """:math:`b_0`, a unit vector orthogonal to each (unit) axis: the approach at θ = 0."""
    ref = np.cross(axes, np.array([0.0, 0.0, 1.0]))
    small = np.linalg.norm(ref, axis=1) < 1e-6
    ref[small] = np.cross(axes[small], np.array([1.0, 0.0, 0.0]))
    return ref / np.linalg.norm(ref, axis=1)[:, None]


def _angle_rows(value: Any, n: int) -> FloatArray:
    """Approach angles: one finite number per grasp (a single number for every grasp)."""
    arr = numeric_array(value, "angles", max_size=MAX_ROWS)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InvalidGraspError(
            f"angles must have one value per grasp ({n}), got shape {arr.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise InvalidGraspError(f"angles has {bad.size} NaN or inf value(s) (grasp {bad[0]})")
    return arr


def _frames_of(axes: FloatArray, angles: FloatArray) -> FloatArray:
    b0 = reference_directions(axes)
    x = np.cos(angles)[:, None] * b0 + np.sin(angles)[:, None] * np.cross(axes, b0)
    return np.stack([x, axes, np.cross(x, axes)], axis=2)


def grasp_frames(axes: Any, angles: Any) -> np.ndarray:
    r"""Rotation matrices (n, 3, 3) with columns approach, axis, approach × axis.

    Parameters
    ----------
    axes : array_like, shape (n, 3)
        The closing axes :math:`a`, of any nonzero finite length (they are normalised, each
        divided by its largest entry first: ``[1e200, 1e200, 0]`` is as good as ``[1, 1, 0]``).
    angles : array_like, shape (n,)
        The approach angles :math:`\theta`, in radians (one number: every grasp's).

    Returns
    -------
    ndarray, shape (n, 3, 3)
        :math:`R = [x(\theta), a, x(\theta) \times a]` of each grasp (see :mod:`._poses`).

    Raises
    ------
    InvalidGraspError
        If an axis is zero, NaN or inf, an angle is not finite, or the counts differ.

    Examples
    --------
    >>> R = grasp_frames([[0.0, 0.0, 2.0]], [0.3])[0]
    >>> R[:, 1].tolist(), bool(np.allclose(R.T @ R, np.eye(3))), bool(np.linalg.det(R) > 0)
    ([0.0, 0.0, 1.0], True, True)
    """
    a = direction_rows(axes, "axes")
    return _frames_of(a, _angle_rows(angles, len(a)))


def frame_angle(frames_a: np.ndarray, frames_b: np.ndarray) -> np.ndarray:
    """Rotation angle between gripper frames, up to the jaw swap (π about the approach)."""
    swap = np.diag([1.0, -1.0, -1.0])
    tr = np.einsum("...ji,...ji->...", frames_a, frames_b)
    tr_swapped = np.einsum("...ji,...jk,kk->...", frames_a, frames_b, swap)
    best = np.maximum(tr, tr_swapped)
    return np.arccos(np.clip((best - 1.0) / 2.0, -1.0, 1.0))


@dataclass(frozen=True, eq=False)
class GraspPoses:
    r"""Poses of ``n`` parallel-jaw grasps: centres, unit closing axes, approach angles.

    ``centers`` and ``axes`` are ``(n, 3)`` arrays (one pose may be given as 3-vectors) and
    ``angles`` has one number per pose (or one for all).

    Attributes
    ----------
    centers : ndarray, shape (n, 3)
        The grasp centres :math:`c`, in metres: the jaws close towards :math:`c` from
        :math:`c \mp \tfrac{W}{2} a` (:func:`close_jaws`).
    axes : ndarray, shape (n, 3)
        The closing axes :math:`a`, from jaw 1 to jaw 2, normalised on input at any magnitude
        (each divided by its largest entry before its length is taken); an axis of unit length
        within 4 ulps is kept as it is, so a table read back gives the same poses bit for bit.
    angles : ndarray, shape (n,)
        The approach angles :math:`\theta` about the axes, in radians (see :mod:`._poses`).

    Raises
    ------
    InvalidGraspError
        If a field is not numeric or does not have its shape, the fields do not have one row
        per grasp, hold NaN or inf, or an axis has zero length.

    Examples
    --------
    >>> poses = GraspPoses([[0, 0, 0]], [[1e200, 1e200, 0]], [0.0])
    >>> poses.axes.round(12).tolist()
    [[0.707106781187, 0.707106781187, 0.0]]
    """

    centers: np.ndarray
    axes: np.ndarray
    angles: np.ndarray

    def __post_init__(self) -> None:
        c = vector_rows(self.centers, "centers")
        a = direction_rows(self.axes, "axes")
        if len(a) != len(c):
            raise InvalidGraspError(
                f"centers, axes and angles must have one row per grasp: {len(c)} centres, "
                f"{len(a)} axes"
            )
        object.__setattr__(self, "centers", c)
        object.__setattr__(self, "axes", a)
        object.__setattr__(self, "angles", _angle_rows(self.angles, len(c)))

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
        return _frames_of(self.axes, self.angles)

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

        Raises
        ------
        InvalidGraspError
            If ``index`` is not an index of the ``n`` grasps.
        """
        try:
            rows = np.arange(len(self))[index]
        except (IndexError, TypeError, ValueError) as exc:
            raise InvalidGraspError(f"index does not select poses of {len(self)}: {exc}") from None
        rows = np.atleast_1d(rows)
        return GraspPoses(self.centers[rows], self.axes[rows], self.angles[rows])

    def transformed(self, rotation: Any, translation: Any = None) -> GraspPoses:
        """The same grasps after the rigid motion x -> R x + t of the object they hold.

        Parameters
        ----------
        rotation : array_like, shape (3, 3)
            The rotation R: orthonormal (to 1e-9) with determinant +1 (a scaling or a
            reflection is not a rigid motion, and is refused).
        translation : array_like, shape (3,), optional
            The translation t, in metres; default none.

        Returns
        -------
        GraspPoses
            Centres R c + t, and axes and approach angles of the frames R [x, a, x × a].

        Raises
        ------
        InvalidGraspError
            If ``rotation`` is not a proper rotation, or ``translation`` not a finite 3-vector.
        """
        rot, t = rigid_motion(rotation, translation)
        frames = rot[None] @ self.frames()
        axes = frames[:, :, 1]
        b0 = reference_directions(axes)
        x = frames[:, :, 0]
        angles = np.arctan2(
            np.einsum("ij,ij->i", x, np.cross(axes, b0)), np.einsum("ij,ij->i", x, b0)
        )
        return GraspPoses(self.centers @ rot.T + t, axes, angles)
