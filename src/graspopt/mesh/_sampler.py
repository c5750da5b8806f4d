r"""An antipodal grasp sampler on meshes (Dex-Net's idea, vectorised, with reasons for rejects).

Each round, for a batch of candidates:

1. a surface point :math:`p` with probability proportional to its triangle's area (uniform on the
   surface), with the triangle's inward normal :math:`n`;
2. a closing axis :math:`a` in the cone of half-angle :math:`\arctan\mu` about :math:`n`, uniform
   in solid angle (``flush_fraction`` of the axes are :math:`n` itself, so that pads can lie flush
   on flat faces);
3. the line :math:`p + t a` is followed through the object to where it leaves (the ray excludes
   the triangle it starts on, so neither engine can find that one); the grasp centre is the
   middle of that chord;
4. the jaws are closed on the mesh from the maximum opening (:func:`close_jaws`) and the contacts
   must be antipodal: each inward normal within :math:`\arctan\mu` of its jaw's closing direction;
5. ``approach_angles`` approach angles :math:`\theta_0 + 2\pi j/k` (random :math:`\theta_0`) about
   each axis; each pose is kept if the open gripper does not collide with the object;
6. a pose closer than ``min_distance`` to one kept already is dropped, with the distance
   :math:`d = \|c - c'\| + r\,\angle(R, R')`, :math:`\angle` the rotation angle between the gripper
   frames up to the jaw swap and :math:`r` half the maximum opening.

Everything is drawn from one ``numpy.random.Generator`` seeded by ``seed``: the same seed gives
the same grasps, with either ray engine. The work runs in the object's frame centred on its
centre of mass, so the object's position changes nothing but the frame of the poses returned.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core._arrays import real_number, unit_rows, whole_number
from ..errors import InvalidGraspError
from ._checks import MAX_ROWS, fraction, friction, instance, same_mesh, seed_number
from ._closing import OK, REASONS, contacts_in_object_frame
from ._gripper import CollisionChecker, ParallelJawGripper
from ._objects import MeshObject
from ._poses import GraspPoses, frame_angle, grasp_frames
from ._raycast import RayCaster

NOT_ANTIPODAL = "not_antipodal"
TOO_WIDE = "too_wide"
COLLISION = "collision"
DUPLICATE = "duplicate"
NOT_NEEDED = "not_needed"
REJECT_REASONS = {
    **{k: v for k, v in REASONS.items() if k != OK},
    TOO_WIDE: "the line through the sampled point does not leave the object within the maximum "
    "opening (the object is wider there, or the line leaves through a hole)",
    NOT_ANTIPODAL: "a contact normal lies outside its friction cone about the closing axis",
    COLLISION: "the open gripper collides with the object",
    DUPLICATE: "closer than min_distance to a grasp kept already",
    NOT_NEEDED: "sampled in the last round, after n grasps were kept",
}
"""Why candidate poses were not kept. Every count is of poses (a closing axis tried stands for
its ``approach_angles`` poses), so the kept grasps and the rejects add up to the candidates."""

MAX_GRASPS = 10**6
"""The most grasps one call samples (``n``)."""
MAX_APPROACH_ANGLES = 360
"""The most approach angles tried about one axis."""
MAX_ROUNDS = 10**4
"""The most sampling rounds."""
START_INSIDE = 1e-9
"""The exit ray starts this fraction of the object's size inside the surface."""


@dataclass
class SampleResult:
    """The kept grasp poses, their contacts, and the count of rejects by reason.

    ``candidates`` counts poses: ``len(poses) + sum(rejects.values()) == candidates``.

    Attributes
    ----------
    poses : GraspPoses
        The kept grasps, in the order they were kept.
    width : ndarray, shape (m,)
        The distance between the two contacts of each kept grasp, in metres.
    rejects : collections.Counter
        The number of candidate poses rejected for each reason, a key of :data:`REJECT_REASONS`
        (``"too_wide"``, ``"no_contact"``, ``"back_face"``, ``"too_narrow"``,
        ``"not_antipodal"``, ``"collision"``, ``"duplicate"``, ``"not_needed"``).
    candidates : int
        The number of candidate poses: each closing axis tried counts its approach angles.
    seconds : float
        The wall time of the sampling.
    """

    poses: GraspPoses
    width: np.ndarray
    rejects: Counter[str] = field(default_factory=Counter)
    candidates: int = 0
    seconds: float = 0.0

    def __repr__(self) -> str:
        rejects = ", ".join(f"{n} {reason}" for reason, n in self.rejects.most_common())
        return (
            f"SampleResult({len(self.poses)} grasps kept of {self.candidates} candidates; "
            f"rejects: {rejects or 'none'}; {self.seconds:.3g} s)"
        )


def _cone_directions(
    rng: np.random.Generator, normals: np.ndarray, mu: float, flush: np.ndarray
) -> np.ndarray:
    n = len(normals)
    cos_max = 1.0 / np.sqrt(1.0 + mu**2) if np.isfinite(mu**2) else 0.0
    cos_a = 1.0 - rng.random(n) * (1.0 - cos_max)
    cos_a[flush] = 1.0
    sin_a = np.sqrt(np.maximum(0.0, 1.0 - cos_a**2))
    phi = 2 * np.pi * rng.random(n)
    helper = np.where(
        np.abs(normals[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]])
    )
    t1 = np.cross(normals, helper)
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(normals, t1)
    return cos_a[:, None] * normals + sin_a[:, None] * (
        np.cos(phi)[:, None] * t1 + np.sin(phi)[:, None] * t2
    )


@dataclass(frozen=True)
class _Settings:
    """The checked arguments of one :func:`sample_grasps` call."""

    n: int
    seed: int
    mu: float
    approach_angles: int
    flush_fraction: float
    min_distance: float
    max_rounds: int
    batch: int | None


def _checked_settings(
    gripper: ParallelJawGripper,
    n: Any,
    seed: Any,
    mu: Any,
    approach_angles: Any,
    flush_fraction: Any,
    min_distance: Any,
    max_rounds: Any,
    batch: Any,
) -> _Settings:
    return _Settings(
        n=whole_number(n, "n", minimum=0, maximum=MAX_GRASPS),
        seed=seed_number(seed),
        mu=gripper.mu if mu is None else friction(mu),
        approach_angles=whole_number(
            approach_angles, "approach_angles", minimum=1, maximum=MAX_APPROACH_ANGLES
        ),
        flush_fraction=fraction(flush_fraction, "flush_fraction"),
        min_distance=0.05 * gripper.max_opening
        if min_distance is None
        else real_number(min_distance, "min_distance", minimum=0.0),
        max_rounds=whole_number(max_rounds, "max_rounds", minimum=1, maximum=MAX_ROUNDS),
        batch=None if batch is None else whole_number(batch, "batch", minimum=1, maximum=MAX_ROWS),
    )


def ray_tools(
    obj: MeshObject, gripper: ParallelJawGripper, caster: Any, checker: Any
) -> tuple[RayCaster, CollisionChecker]:
    """The caster and checker given, checked to be of ``obj`` (and ``gripper``), or new ones."""
    if caster is None:
        caster = RayCaster(obj.vertices, obj.faces)
    same_mesh(instance(caster, RayCaster, "caster"), obj, "caster")
    if checker is None:
        checker = CollisionChecker(obj.vertices, obj.faces, gripper)
    same_mesh(instance(checker, CollisionChecker, "checker"), obj, "checker")
    if checker.gripper != gripper:
        raise InvalidGraspError(
            f"checker was built for another gripper ({checker.gripper}) than {gripper}"
        )
    return caster, checker


def sample_grasps(
    obj: MeshObject,
    gripper: ParallelJawGripper,
    n: int,
    *,
    seed: int = 0,
    mu: float | None = None,
    approach_angles: int = 8,
    flush_fraction: float = 0.2,
    min_distance: float | None = None,
    max_rounds: int = 20,
    batch: int | None = None,
    caster: RayCaster | None = None,
    checker: CollisionChecker | None = None,
) -> SampleResult:
    r"""Sample up to ``n`` collision-free antipodal grasps of ``obj`` (see the module notes).

    The rounds stop when ``n`` grasps are kept or after ``max_rounds`` rounds, so fewer than ``n``
    grasps are returned when the rounds do not find them. The grasps do not depend on the ray
    engine, nor, but for the frame they are returned in, on where the object is.

    Parameters
    ----------
    obj : MeshObject
        The object.
    gripper : ParallelJawGripper
        The gripper: its opening bounds the chords and closes the jaws, its boxes are checked for
        collisions, and its ``mu`` is the default friction.
    n : int
        The number of grasps wanted, a whole number in 0 .. :data:`MAX_GRASPS`.
    seed : int
        The seed of the one random generator (a whole number >= 0); the same seed and arguments
        give the same grasps. Default 0.
    mu : float, optional
        The friction coefficient (finite, >= 0) of the cone the closing axes are drawn from and
        of the antipodal test; default ``gripper.mu``.
    approach_angles : int
        The number k of approach angles tried about each closing axis, evenly spaced from a
        random start (1 .. :data:`MAX_APPROACH_ANGLES`); default 8.
    flush_fraction : float
        The fraction of closing axes taken along the inward normal itself instead of drawn from
        the cone, in [0, 1]; default 0.2.
    min_distance : float, optional
        The pose distance in metres (>= 0), :math:`\|c - c'\| + r\,\angle(R, R')` with ``r``
        half the maximum opening, below which a pose duplicates one kept already; default 5 % of
        ``gripper.max_opening``.
    max_rounds : int
        The largest number of rounds (1 .. :data:`MAX_ROUNDS`); default 20.
    batch : int, optional
        The number of surface points drawn in each round (a positive whole number). Default
        ``max(64, 2 * n // k)`` in the first round, then ``min(max(64, 1.5 * m / y), 50 * n)``:
        ``m`` the grasps still wanted, ``y`` the grasps kept per candidate pose so far.
    caster : RayCaster, optional
        A ray caster built on ``obj``, to reuse (one of another mesh is refused); default a new
        one (engine ``"auto"``).
    checker : CollisionChecker, optional
        A collision checker built on ``obj`` and ``gripper``, to reuse (one of another mesh or
        gripper is refused); default a new one.

    Returns
    -------
    SampleResult
        The kept poses with their widths, the rejects by reason, the number of candidates and
        the time.

    Raises
    ------
    MissingDependencyError
        If python-fcl is not installed and no ``checker`` is given.
    InvalidGraspError
        If an argument has the wrong type or value (all checked before any sampling).

    Examples
    --------
    >>> import trimesh
    >>> from graspopt.mesh import load_object, ParallelJawGripper
    >>> box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]))
    >>> found = sample_grasps(box, ParallelJawGripper(), 5, seed=1)
    >>> len(found.poses), found.candidates == len(found.poses) + sum(found.rejects.values())
    (5, True)
    """
    start = time.perf_counter()
    instance(obj, MeshObject, "obj")
    instance(gripper, ParallelJawGripper, "gripper")
    settings = _checked_settings(
        gripper, n, seed, mu, approach_angles, flush_fraction, min_distance, max_rounds, batch
    )
    caster, checker = ray_tools(obj, gripper, caster, checker)
    sampler = _Sampler(obj, gripper, settings, caster, checker)
    sampler.run()
    return sampler.result(time.perf_counter() - start)


class _Sampler:
    """The rounds of one :func:`sample_grasps` call, in the object's centred frame."""

    def __init__(
        self,
        obj: MeshObject,
        gripper: ParallelJawGripper,
        settings: _Settings,
        caster: RayCaster,
        checker: CollisionChecker,
    ) -> None:
        self.obj, self.gripper, self.s = obj, gripper, settings
        self.caster, self.checker = caster, checker
        self.rng = np.random.default_rng(settings.seed)
        self.cdf = np.cumsum(obj.face_areas / np.max(obj.face_areas))
        self.cdf /= self.cdf[-1]
        self.rejects: Counter[str] = Counter()
        self.kept: list[tuple[np.ndarray, np.ndarray, float, float]] = []
        self.kept_R = np.zeros((0, 3, 3))
        self.kept_centers = np.zeros((0, 3))
        self.total = 0

    def run(self) -> None:
        s = self.s
        size = s.batch or max(64, 2 * s.n // s.approach_angles)
        for _ in range(s.max_rounds):
            if len(self.kept_centers) >= s.n:
                break
            if self.total and s.batch is None:  # size the next round on the yield so far
                per_candidate = max(len(self.kept_centers), 1) / self.total
                left = s.n - len(self.kept_centers)
                size = int(min(max(64, 1.5 * left / per_candidate), 50 * s.n))
            self.round(size)

    def round(self, size: int) -> None:
        obj, s, rng = self.obj, self.s, self.rng
        k = s.approach_angles
        face = np.minimum(np.searchsorted(self.cdf, rng.random(size)), len(self.cdf) - 1)
        u, v = rng.random(size), rng.random(size)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        tri = obj.local_triangles[face]
        p = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
        inward = -obj.face_normals[face]
        axes, _ = unit_rows(
            _cone_directions(rng, inward, s.mu, rng.random(size) < s.flush_fraction)
        )
        self.total += size * k
        # 3. the chord through the object, from just inside p (never its own triangle)
        eps = START_INSIDE * obj.length_scale
        opening = self.gripper.max_opening
        exit_face, exit_t = self.caster.first_hits(
            p + eps * axes, axes, opening - eps, exclude=face, relative_to=obj.center
        )
        narrow = exit_face >= 0
        self.rejects[TOO_WIDE] += k * int(np.sum(~narrow))
        p, axes, exit_t = p[narrow], axes[narrow], exit_t[narrow]
        centers = p + (0.5 * (exit_t + eps))[:, None] * axes
        # 4. close the jaws, antipodal test
        jaws = contacts_in_object_frame(
            obj, self.caster, centers, axes, opening, self.gripper.min_opening
        )
        for reason, count in Counter(jaws.reason[~jaws.ok]).items():
            self.rejects[str(reason)] += k * int(count)
        ok = jaws.ok
        cos_mu = 1.0 / np.sqrt(1.0 + s.mu**2) if np.isfinite(s.mu**2) else 0.0
        c1 = np.einsum("ij,ij->i", np.nan_to_num(jaws.normals[:, 0]), axes)
        c2 = -np.einsum("ij,ij->i", np.nan_to_num(jaws.normals[:, 1]), axes)
        antipodal = ok & (c1 >= cos_mu) & (c2 >= cos_mu)
        self.rejects[NOT_ANTIPODAL] += k * int(np.sum(ok & ~antipodal))
        centers, axes, width = centers[antipodal], axes[antipodal], jaws.width[antipodal]
        # 5. approach angles and collisions
        theta0 = 2 * np.pi * rng.random(len(centers))
        angles = (theta0[:, None] + 2 * np.pi * np.arange(k)[None, :] / k).reshape(-1)
        centers, axes = np.repeat(centers, k, axis=0), np.repeat(axes, k, axis=0)
        width = np.repeat(width, k)
        frames = grasp_frames(axes, angles)
        hit = self.checker.in_collision(centers, frames, relative_to=obj.center)
        self.rejects[COLLISION] += int(hit.sum())
        self.keep(np.flatnonzero(~hit), centers, axes, angles, width, frames)

    def keep(
        self,
        candidates: np.ndarray,
        centers: np.ndarray,
        axes: np.ndarray,
        angles: np.ndarray,
        width: np.ndarray,
        frames: np.ndarray,
    ) -> None:
        """6. de-duplicate against everything kept, in sampling order."""
        r = 0.5 * self.gripper.max_opening
        for done, i in enumerate(candidates):
            if len(self.kept_centers) >= self.s.n:
                self.rejects[NOT_NEEDED] += len(candidates) - done
                break
            if len(self.kept_centers):
                gap = np.linalg.norm(self.kept_centers - centers[i], axis=1)
                near = gap < self.s.min_distance
                if near.any():
                    d = gap[near] + r * frame_angle(self.kept_R[near], frames[i][None])
                    if np.any(d < self.s.min_distance):
                        self.rejects[DUPLICATE] += 1
                        continue
            self.kept_centers = np.vstack([self.kept_centers, centers[i]])
            self.kept_R = np.concatenate([self.kept_R, frames[i][None]])
            self.kept.append((centers[i], axes[i], float(angles[i]), float(width[i])))

    def result(self, seconds: float) -> SampleResult:
        c = np.array([k[0] for k in self.kept]).reshape(-1, 3) + self.obj.center
        a = np.array([k[1] for k in self.kept]).reshape(-1, 3)
        t = np.array([k[2] for k in self.kept])
        w = np.array([k[3] for k in self.kept])
        return SampleResult(GraspPoses(c, a, t), w, self.rejects, self.total, seconds)
