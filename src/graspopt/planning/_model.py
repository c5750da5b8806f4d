"""The planning model: from an orientation and the touched features to a :class:`Candidate`.

One :class:`Model` binds an object, a gripper, a force set and a quality method, so that the
candidate generator, the continuous search and the orientation sweep all evaluate exactly the same
gripper model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from types import ModuleType
from typing import Any

import numpy as np

from ..core._arrays import FloatArray
from ..core._forcesets import ForceSet
from ..core._grasp import Grasp
from ..methods._result import QualityResult
from . import _three_jaw as three_jaw
from . import _two_jaw as two_jaw
from ._evaluate import evaluate_grasps
from ._grippers import Gripper, TwoJawGripper
from ._jaws import JawContact, Placement, jaw_contacts
from ._polygon import PlanarObject
from ._sweep import Feature, features_at, normalised


@dataclass(frozen=True, eq=False)
class Candidate:
    r"""One grasp configuration of the plan.

    Attributes
    ----------
    kind : str
        The touched features, edges first: ``"edge-vertex"``, ``"edge-edge"``, ``"vertex-vertex"``
        (two jaws); ``"edge-vertex-vertex"``, ..., ``"vertex-vertex-vertex"`` (three jaws).
    orientation : float
        Gripper orientation :math:`\theta` in radians (jaw 0's outward normal is at angle
        :math:`\theta + \varphi_0`), in the object's frame.
    contacts : tuple of JawContact
        Per jaw: feature, contact points (clipped to the jaw), inward normal.
    grasp : Grasp
        The planar grasp evaluated (edge contacts as their two end points).
    quality : QualityResult
    feasible : bool
    reason : str
        Why the gripper cannot make this grasp (``""`` when feasible).
    source : str
        ``"critical"`` (a jaw flush with an edge), ``"interval"`` (the paper's vertex configuration
        rule) or ``"continuous"`` (optimised over the interval).
    details : dict
        Gripper numbers: ``opening`` (two jaws), ``inradius`` and ``gripper_center`` (three jaws).
    """

    kind: str
    orientation: float
    contacts: tuple[JawContact, ...]
    grasp: Grasp
    quality: QualityResult
    feasible: bool
    reason: str
    source: str
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def value(self) -> float:
        """The quality Q."""
        return self.quality.value

    @property
    def orientation_deg(self) -> float:
        """The orientation in degrees, in [0, 360)."""
        return float(np.mod(math.degrees(self.orientation), 360.0))

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form for JSON."""
        return {
            "kind": self.kind,
            "orientation_deg": self.orientation_deg,
            "Q": self.value,
            "force_closure": self.quality.force_closure,
            "feasible": self.feasible,
            "reason": self.reason,
            "source": self.source,
            "contacts": [c.to_dict() for c in self.contacts],
            "details": self.details,
        }

    def __repr__(self) -> str:
        flag = "" if self.feasible else f", infeasible: {self.reason}"
        return f"Candidate({self.kind}, θ={self.orientation_deg:.3f}°, Q={self.value:.6g}{flag})"


def kind_of(features: tuple[Feature, ...]) -> str:
    """``"edge-vertex"`` etc.: the features' kinds, edges first."""
    return "-".join(sorted((f.kind for f in features), key=lambda k: k != "edge"))


def rules(gripper: Gripper) -> ModuleType:
    """The module holding the gripper's placement rules and candidate orientations."""
    return two_jaw if isinstance(gripper, TwoJawGripper) else three_jaw


def grasp_of(contacts: tuple[JawContact, ...], obj: PlanarObject, mu: float | FloatArray) -> Grasp:
    """The planar :class:`Grasp` of the jaws' contacts, torques about the centroid."""
    points = np.vstack([c.points for c in contacts])
    normals = np.vstack([np.repeat(c.normal[None, :], c.points.shape[0], axis=0) for c in contacts])
    return Grasp(points, normals, mu, lam=obj.lam, center=obj.centroid)


def in_user_frame(candidate: Candidate, obj: PlanarObject) -> Candidate:
    """A candidate planned on ``obj.local()``, brought into the user's frame of ``obj``.

    Its contacts, grasp and gripper numbers are given in the user's frame; its quality is
    unchanged (Q does not depend on the frame).
    """
    frame = obj.local().frame
    contacts = tuple(
        JawContact(c.jaw, c.feature, c.index, frame.to_user(c.points), c.normal)
        for c in candidate.contacts
    )
    details: dict[str, Any] = dict(candidate.details)
    for length in ("opening", "inradius"):
        if length in details:
            details[length] = float(details[length]) * frame.scale
    if "gripper_center" in details:
        details["gripper_center"] = frame.to_user(np.asarray([details["gripper_center"]]))[
            0
        ].tolist()
    return replace(
        candidate,
        contacts=contacts,
        grasp=grasp_of(contacts, obj, candidate.grasp.mu),
        details=details,
    )


@dataclass(frozen=True, eq=False)
class Model:
    """An object, a gripper, a force set and a quality method: everything that fixes Q(θ)."""

    obj: PlanarObject
    gripper: Gripper
    norm: str | ForceSet
    method: str
    options: dict[str, Any] = field(default_factory=dict)

    def place(self, theta: float, features: tuple[Feature, ...]) -> Placement:
        """The gripper's contacts at ``theta`` touching ``features``, with feasibility."""
        nominal = jaw_contacts(self.obj, self.gripper.jaw_angles, theta, features)
        placement: Placement = rules(self.gripper).place(self.obj, self.gripper, theta, nominal)
        return placement

    def candidates(
        self, configurations: list[tuple[float, tuple[Feature, ...], str]]
    ) -> list[Candidate]:
        """Evaluate ``(theta, features, source)`` configurations, in one batch.

        Orientations are first brought into [0, period) (see
        :func:`~graspopt.planning._sweep.normalised`).
        """
        angles, period = self.gripper.jaw_angles, self.gripper.period
        configurations = [(*normalised(t, f, angles, period), s) for t, f, s in configurations]
        placements = [self.place(theta, feats) for theta, feats, _ in configurations]
        grasps = [grasp_of(p.contacts, self.obj, self.gripper.mu) for p in placements]
        results = evaluate_grasps(grasps, self.norm, self.method, **self.options)
        return [
            Candidate(
                kind_of(feats), theta, p.contacts, g, q, p.feasible, p.reason, source, p.details
            )
            for (theta, feats, source), p, g, q in zip(
                configurations, placements, grasps, results, strict=True
            )
        ]

    def at(
        self, theta: float, features: tuple[Feature, ...] | None = None, source: str = "sweep"
    ) -> Candidate:
        """The candidate at one orientation (features found directly when not given)."""
        feats = (
            features_at(self.obj, self.gripper.jaw_angles, theta) if features is None else features
        )
        return self.candidates([(theta, feats, source)])[0]


__all__ = ["Candidate", "Model", "grasp_of", "in_user_frame", "kind_of", "rules"]
