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
        """The same gripper with every length multiplied by ``factor``."""
        lengths = {k: v * factor for k, v in asdict(self).items() if k != "mu"}
        return ParallelJawGripper(**{**lengths, "mu": self.mu})

    def boxes(self, opening: float | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
        """(extents, centre) of the two fingers and the palm in the grasp frame (x, a, x × a)."""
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
        """The gripper's boxes as one trimesh (grasp frame), for figures and cross-checks."""
        trimesh = optional_import("trimesh", "the gripper's mesh")
        parts = []
        for extents, centre in self.boxes(opening):
            box = trimesh.creation.box(extents)
            box.apply_translation(centre)
            parts.append(box)
        return trimesh.util.concatenate(parts)


class CollisionChecker:
    """The gripper's boxes against one object's mesh, through python-fcl (one BVH per object)."""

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
        """Whether the open gripper at each pose touches the object."""
        fcl = self._fcl
        out = np.zeros(len(centers), dtype=bool)
        for i, (c, R) in enumerate(zip(centers, frames, strict=True)):
            for box, local in self._boxes:
                box.setTransform(fcl.Transform(R, c + R @ local))
                if fcl.collide(self._object, box, self._request, fcl.CollisionResult()):
                    out[i] = True
                    break
        return out
