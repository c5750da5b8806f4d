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
from ..errors import InvalidGraspError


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
        If a field is negative or not finite, a length other than ``min_opening`` is zero, or
        ``min_opening >= max_opening``.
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
        for name, value in asdict(self).items():
            if not np.isfinite(value) or value < 0:
                raise InvalidGraspError(f"gripper {name} must be finite and >= 0, got {value}")
        for name in (
            "max_opening",
            "finger_length",
            "finger_width",
            "finger_thickness",
            "palm_depth",
        ):
            if getattr(self, name) <= 0:
                raise InvalidGraspError(f"gripper {name} must be positive")
        if self.min_opening >= self.max_opening:
            raise InvalidGraspError(
                f"min_opening {self.min_opening} must be below max_opening {self.max_opening}"
            )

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
            If a scaled length is invalid (``factor`` zero, negative or not finite).
        """
        lengths = {k: v * factor for k, v in asdict(self).items() if k != "mu"}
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
        """
        w = self.max_opening if opening is None else opening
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
        """
        trimesh = optional_import("trimesh", "the gripper's mesh")
        parts = []
        for extents, centre in self.boxes(opening):
            box = trimesh.creation.box(extents)
            box.apply_translation(centre)
            parts.append(box)
        return trimesh.util.concatenate(parts)


class CollisionChecker:
    """The gripper's boxes against one object's mesh, through python-fcl (one BVH per object).

    Parameters
    ----------
    vertices : array_like, shape (m, 3)
        The object's vertices, in metres (:attr:`MeshObject.vertices`).
    faces : array_like, shape (k, 3)
        The vertex indices of each triangle (:attr:`MeshObject.faces`).
    gripper : ParallelJawGripper
        The gripper, whose boxes at ``max_opening`` are checked.

    Raises
    ------
    MissingDependencyError
        If python-fcl is not installed (``pip install "graspopt[mesh]"``).
    """

    def __init__(
        self, vertices: np.ndarray, faces: np.ndarray, gripper: ParallelJawGripper
    ) -> None:
        fcl = optional_import("fcl", "the gripper's collision check")
        self._fcl = fcl
        bvh = fcl.BVHModel()
        bvh.beginModel(len(vertices), len(faces))
        bvh.addSubModel(np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int32))
        bvh.endModel()
        self._object = fcl.CollisionObject(bvh, fcl.Transform())
        self._boxes = [
            (fcl.CollisionObject(fcl.Box(*extents), fcl.Transform()), centre)
            for extents, centre in gripper.boxes()
        ]
        self._request = fcl.CollisionRequest()

    def in_collision(self, centers: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """Whether the open gripper at each pose touches the object.

        Parameters
        ----------
        centers : array_like, shape (n, 3)
            The grasp centres, in metres.
        frames : array_like, shape (n, 3, 3)
            The grasp frames (:meth:`GraspPoses.frames`).

        Returns
        -------
        ndarray, shape (n,)
            ``True`` where a finger or the palm, opened to ``max_opening``, touches a triangle.
        """
        fcl = self._fcl
        out = np.zeros(len(centers), dtype=bool)
        for i, (c, R) in enumerate(zip(centers, frames, strict=True)):
            for box, local in self._boxes:
                box.setTransform(fcl.Transform(R, c + R @ local))
                if fcl.collide(self._object, box, self._request, fcl.CollisionResult()):
                    out[i] = True
                    break
        return out
