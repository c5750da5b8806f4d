"""A derivative being made: what :mod:`._driver` carries from a result to its gradient."""

from __future__ import annotations

from dataclasses import dataclass, field

from ...core._arrays import FloatArray
from ...core._grasp import Grasp
from ...core._wrench_derivatives import ActiveForces
from ._faces import Face
from ._uniqueness import Touch


@dataclass
class Pending:
    """A grasp's derivative being made: its value, direction, face and (for a tie check) touch."""

    grasp: Grasp
    value: float
    direction: FloatArray
    face: Face | None
    status: str = ""
    reason: str = ""
    touch: Touch | None = None
    tied_faces: list[Face] = field(default_factory=list)
    tied_directions: list[FloatArray] = field(default_factory=list)
    margin: float = 0.0
    complete: bool = True
    forces: ActiveForces | None = None
    """The active forces of a curved set's face (pyramids: from the face's weights)."""


__all__ = ["Pending"]
