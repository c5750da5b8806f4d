r"""A parallel-jaw gripper in 3-D: its boxes, its maximum opening, and a collision check (python-fcl).

In the grasp frame :math:`(x, a, x \times a)` of :mod:`._poses`, each finger is a box of
``finger_length`` along :math:`x` (centred on the closing axis), ``finger_thickness`` along :math:`a`
and ``finger_width`` along :math:`x \times a`, its inner face (the pad) at
:math:`c \mp \tfrac{w}{2} a`; the palm is a box behind the fingers, spanning both. A grasp is
collision-free when the gripper, opened to ``max_opening``, touches no triangle of the object
(fcl tests each box as a solid against the object's triangles).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import FloatArray, real_number
from ..errors import InvalidGraspError
from ._checks import (
    frame_stack,
    friction,
    instance,
    opening_floor,
    vector_rows,
)
from ._cleaning import checked_arrays
from ._local_frame import LocalFrame

LENGTH_RANGE = (1e-9, 1e3)
"""Every length of a gripper lies in this range (metres): from a nanometre to a kilometre. Past
it the collision check's numbers (box volumes, its tolerances) stop meaning anything: a gripper
with 1e300 m fingers collided with nothing."""

LENGTHS = ("max_opening", "finger_length", "finger_width", "finger_thickness", "palm_depth")
"""The dimensions of a gripper that must be positive (``min_opening`` and ``torsion`` may be 0)."""


@dataclass(frozen=True)
class ParallelJawGripper:
    r"""Dimensions (metres) and contact properties of a two-finger parallel gripper.

    The defaults are those of a common 85 mm-stroke gripper. ``mu`` is the friction of the pads and
    ``torsion`` the soft fingers' torsional friction coefficient :math:`\gamma` (a length,
    :math:`|\tau_n| \le \gamma f_n`): 2 mm is :math:`\tfrac23 \mu r` for a uniform-pressure
    contact disc of radius r = 6 mm at μ = 0.5.

    Attributes
    ----------
    max_opening : float
        The widest opening W (metres), the distance between the pads of the open gripper: the
        jaws close from it, and the collision check is made with it. Default 0.085.
    min_opening : float
        The narrowest opening (metres): contacts closer than this are rejected as
        ``"too_narrow"``. Default 0; it must be below ``max_opening``.
    finger_length : float
        Each finger's extent (metres) along the approach direction :math:`x`: the pad's length.
        Default 0.04.
    finger_width : float
        Each finger's extent (metres) along :math:`x \times a`: the pad's width. Default 0.02.
    finger_thickness : float
        Each finger's extent (metres) along the closing axis :math:`a`. Default 0.01.
    palm_depth : float
        The palm's extent (metres) along :math:`x`, behind the fingers. Default 0.03.
    mu : float
        The pads' Coulomb friction coefficient. Default 0.5.
    torsion : float
        The soft fingers' torsional friction coefficient :math:`\gamma`, in metres.
        Default 0.002.

    Raises
    ------
    InvalidGraspError
        If a field is not a finite number (text, a bool, NaN or inf included), a length other
        than ``min_opening`` and ``torsion`` is not positive, a length lies outside
        :data:`LENGTH_RANGE` (:math:`10^{-9}` to :math:`10^3` m; ``min_opening`` and
        ``torsion`` may also be 0), ``min_opening >= max_opening``, or ``mu`` is negative.

    Examples
    --------
    >>> ParallelJawGripper().scaled(0.5).max_opening
    0.0425
    """

    max_opening: float = 0.085
    min_opening: float = 0.0
    finger_length: float = 0.04
    finger_width: float = 0.02
    finger_thickness: float = 0.01
    palm_depth: float = 0.03
    mu: float = 0.5
    torsion: float = 0.002

    def __post_init__(self) -> None:
        for name in LENGTHS:
            object.__setattr__(self, name, gripper_length(getattr(self, name), name))
        for name in ("min_opening", "torsion"):
            value = real_number(getattr(self, name), f"gripper {name}", minimum=0.0)
            object.__setattr__(self, name, 0.0 if value == 0 else gripper_length(value, name))
        object.__setattr__(self, "mu", friction(self.mu, "gripper mu"))
        opening_floor(self.min_opening, self.max_opening)

    def scaled(self, factor: float) -> ParallelJawGripper:
        """The same gripper with every length multiplied by ``factor``.

        The lengths are every field but ``mu``: the openings, the boxes and ``torsion``.

        Parameters
        ----------
        factor : float
            The factor, positive and finite.

        Returns
        -------
        ParallelJawGripper
            The scaled gripper, with the same ``mu``.

        Raises
        ------
        InvalidGraspError
            If ``factor`` is not a positive finite number, or a scaled length leaves
            :data:`LENGTH_RANGE`.
        """
        k = real_number(factor, "factor", positive=True)
        lengths = {key: v * k for key, v in asdict(self).items() if key != "mu"}
        return ParallelJawGripper(**{**lengths, "mu": self.mu})

    def boxes(self, opening: float | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
        """(extents, centre) of the two fingers and the palm in the grasp frame (x, a, x × a).

        Parameters
        ----------
        opening : float, optional
            The distance between the pads, in metres; default ``max_opening``.

        Returns
        -------
        list of (ndarray, ndarray)
            Finger 1 (the jaw at :math:`-a`), finger 2 and the palm, each as its side lengths
            along x, a and x × a and its centre relative to the grasp centre, in metres.

        Raises
        ------
        InvalidGraspError
            If ``opening`` is not a positive length in :data:`LENGTH_RANGE`.
        """
        w = self.max_opening if opening is None else gripper_length(opening, "opening")
        t, L, b = self.finger_thickness, self.finger_length, self.finger_width
        finger = np.array([L, t, b])
        palm = np.array([self.palm_depth, w + 2 * t, b])
        return [
            (finger, np.array([0.0, -(w + t) / 2, 0.0])),
            (finger, np.array([0.0, (w + t) / 2, 0.0])),
            (palm, np.array([-(L + self.palm_depth) / 2, 0.0, 0.0])),
        ]

    def mesh(self, opening: float | None = None) -> Any:
        """The gripper's boxes as one trimesh (grasp frame), for figures and cross-checks.

        Parameters
        ----------
        opening : float, optional
            The distance between the pads, in metres; default ``max_opening``.

        Returns
        -------
        trimesh.Trimesh
            The three boxes of :meth:`boxes`, in grasp-frame coordinates (the grasp centre at
            the origin).

        Raises
        ------
        MissingDependencyError
            If trimesh is not installed.
        InvalidGraspError
            If ``opening`` is not a positive length in :data:`LENGTH_RANGE`.
        """
        trimesh = optional_import("trimesh", "the gripper's mesh")
        parts = []
        for extents, centre in self.boxes(opening):
            box = trimesh.creation.box(extents)
            box.apply_translation(centre)
            parts.append(box)
        return trimesh.util.concatenate(parts)


def gripper_length(value: Any, name: str) -> float:
    """A gripper dimension: a positive finite length in :data:`LENGTH_RANGE` (metres)."""
    length = real_number(value, f"gripper {name}", positive=True)
    low, high = LENGTH_RANGE
    if not low <= length <= high:
        raise InvalidGraspError(
            f"gripper {name} = {length:g} m is outside {low:g} .. {high:g} m (LENGTH_RANGE): "
            "lengths are in metres"
        )
    return length


class CollisionChecker:
    """The gripper's boxes against one object's mesh, through python-fcl (one BVH per object).

    The mesh and the boxes are placed in the mesh's local, normalised frame
    (:mod:`._local_frame`), so the check is the same wherever the object is and whatever its
    size.

    Parameters
    ----------
    vertices : array_like, shape (m, 3)
        The object's vertices, in metres (:attr:`MeshObject.vertices`).
    faces : array_like, shape (k, 3)
        The vertex indices of each triangle (:attr:`MeshObject.faces`).
    gripper : ParallelJawGripper
        The gripper, whose boxes at ``max_opening`` are checked.

    Attributes
    ----------
    vertices : ndarray, shape (m, 3)
        The vertices, as floats.
    faces : ndarray, shape (k, 3)
        The triangles, as int64 indices.
    gripper : ParallelJawGripper
        The gripper.
    frame : LocalFrame
        The local, normalised frame of the check.

    Raises
    ------
    MissingDependencyError
        If python-fcl is not installed (``pip install "graspopt[mesh]"``).
    InvalidGraspError
        If ``gripper`` is not a :class:`ParallelJawGripper`.
    InvalidGeometryError
        If the vertices or faces do not have those shapes, a vertex is not finite or a face
        refers to a vertex that does not exist.
    """

    def __init__(self, vertices: Any, faces: Any, gripper: ParallelJawGripper) -> None:
        instance(gripper, ParallelJawGripper, "gripper")
        fcl = optional_import("fcl", "the gripper's collision check")
        v, f = checked_arrays(vertices, faces, "the collision check's mesh")
        self.vertices, self.faces, self.gripper = v, f, gripper
        self._fcl = fcl
        self.frame = LocalFrame.around(v)
        bvh = fcl.BVHModel()
        bvh.beginModel(len(v), len(f))
        bvh.addSubModel(self.frame.to_local(v), f.astype(np.int32))
        bvh.endModel()
        self._object = fcl.CollisionObject(bvh, fcl.Transform())
        k = self.frame.scale
        self._boxes = [
            (fcl.CollisionObject(fcl.Box(*(extents * k)), fcl.Transform()), centre * k)
            for extents, centre in gripper.boxes()
        ]
        self._request = fcl.CollisionRequest()

    def in_collision(self, centers: Any, frames: Any, *, relative_to: Any = None) -> np.ndarray:
        """Whether the open gripper at each pose touches the object.

        Parameters
        ----------
        centers : array_like, shape (n, 3)
            The grasp centres, in metres (world coordinates, or relative to ``relative_to``).
        frames : array_like, shape (n, 3, 3)
            The grasp frames (:meth:`GraspPoses.frames`): proper rotations.
        relative_to : array_like, shape (3,), optional
            The point ``centers`` are given relative to, in metres (default the world origin).

        Returns
        -------
        ndarray, shape (n,)
            ``True`` where a finger or the palm, opened to ``max_opening``, touches a triangle.

        Raises
        ------
        InvalidGraspError
            If an argument does not have its shape or is not finite, or a frame is not a proper
            rotation.
        """
        c = vector_rows(centers, "centers")
        R = frame_stack(frames, "frames", len(c))
        shift = None if relative_to is None else vector_rows(relative_to, "relative_to", n=1)[0]
        local = self.frame.to_local(c, shift)
        return self._collide(local, R)

    def _collide(self, centers: FloatArray, frames: FloatArray) -> np.ndarray:
        fcl = self._fcl
        out = np.zeros(len(centers), dtype=bool)
        for i, (c, R) in enumerate(zip(centers, frames, strict=True)):
            for box, local in self._boxes:
                box.setTransform(fcl.Transform(R, c + R @ local))
                if fcl.collide(self._object, box, self._request, fcl.CollisionResult()):
                    out[i] = True
                    break
        return out
