r"""An antipodal grasp sampler on meshes (Dex-Net's idea, vectorised, with reasons for rejects).

Each round, for a batch of candidates:

1. a surface point :math:`p` with probability proportional to its triangle's area (uniform on the
   surface), with the triangle's inward normal :math:`n`;
2. a closing axis :math:`a` in the cone of half-angle :math:`\arctan\mu` about :math:`n`, uniform
   in solid angle (``flush_fraction`` of the axes are :math:`n` itself, so that pads can lie flush
   on flat faces);
3. the line :math:`p + t a` is followed through the object to where it leaves; the grasp centre is
   the middle of that chord;
4. the jaws are closed on the mesh from the maximum opening (:func:`close_jaws`) and the contacts
   must be antipodal: each inward normal within :math:`\arctan\mu` of its jaw's closing direction;
5. ``approach_angles`` approach angles :math:`\theta_0 + 2\pi j/k` (random :math:`\theta_0`) about
   each axis; each pose is kept if the open gripper does not collide with the object;
6. a pose closer than ``min_distance`` to one kept already is dropped, with the distance
   :math:`d = \|c - c'\| + r\,\angle(R, R')`, :math:`\angle` the rotation angle between the gripper
   frames up to the jaw swap and :math:`r` half the maximum opening.

Everything is drawn from one ``numpy.random.Generator`` seeded by ``seed``: the same seed gives
the same grasps.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ._closing import OK, REASONS, close_jaws
from ._gripper import CollisionChecker, ParallelJawGripper
from ._objects import MeshObject
from ._poses import GraspPoses, frame_angle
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
    cos_max = 1.0 / np.sqrt(1.0 + mu**2)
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
    grasps are returned when the rounds do not find them.

    Parameters
    ----------
    obj : MeshObject
        The object.
    gripper : ParallelJawGripper
        The gripper: its opening bounds the chords and closes the jaws, its boxes are checked for
        collisions, and its ``mu`` is the default friction.
    n : int
        The number of grasps wanted.
    seed : int
        The seed of the one random generator; the same seed and arguments give the same grasps.
        Default 0.
    mu : float, optional
        The friction coefficient of the cone the closing axes are drawn from and of the
        antipodal test; default ``gripper.mu``.
    approach_angles : int
        The number k of approach angles tried about each closing axis, evenly spaced from a
        random start (less than 1 counts as 1); default 8.
    flush_fraction : float
        The fraction of closing axes taken along the inward normal itself instead of drawn from
        the cone; default 0.2.
    min_distance : float, optional
        The pose distance in metres, :math:`\|c - c'\| + r\,\angle(R, R')` with ``r`` half
        the maximum opening, below which a pose duplicates one kept already; default 5 % of
        ``gripper.max_opening``.
    max_rounds : int
        The largest number of rounds; default 20.
    batch : int, optional
        The number of surface points drawn in each round. Default ``max(64, 2 * n // k)`` in
        the first round, then ``min(max(64, 1.5 * m / y), 50 * n)``: ``m`` the grasps still
        wanted, ``y`` the grasps kept per candidate pose so far.
    caster : RayCaster, optional
        A ray caster built on ``obj``, to reuse; default a new one (engine ``"auto"``).
    checker : CollisionChecker, optional
        A collision checker built on ``obj`` and ``gripper``, to reuse; default a new one.

    Returns
    -------
    SampleResult
        The kept poses with their widths, the rejects by reason, the number of candidates and
        the time.

    Raises
    ------
    MissingDependencyError
        If python-fcl is not installed and no ``checker`` is given.
    """
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    mu = gripper.mu if mu is None else float(mu)
    caster = caster or RayCaster(obj.vertices, obj.faces)
    checker = checker or CollisionChecker(obj.vertices, obj.faces, gripper)
    if min_distance is None:
        min_distance = 0.05 * gripper.max_opening
    r = 0.5 * gripper.max_opening
    cdf = np.cumsum(obj.face_areas)
    cdf /= cdf[-1]
    rejects: Counter[str] = Counter()
    kept_c: list[np.ndarray] = []
    kept_a: list[np.ndarray] = []
    kept_t: list[np.ndarray] = []
    kept_w: list[np.ndarray] = []
    kept_R = np.zeros((0, 3, 3))
    kept_centers = np.zeros((0, 3))
    total = 0
    size = batch or max(64, 2 * n // max(approach_angles, 1))
    for _ in range(max_rounds):
        if len(kept_centers) >= n:
            break
        if total and batch is None:  # size the next round on the yield so far
            per_candidate = max(len(kept_centers), 1) / total
            size = int(min(max(64, 1.5 * (n - len(kept_centers)) / per_candidate), 50 * n))
        face = np.minimum(np.searchsorted(cdf, rng.random(size)), len(cdf) - 1)
        u, v = rng.random(size), rng.random(size)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        tri = obj.triangles[face]
        p = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
        inward = -obj.face_normals[face]
        axes = _cone_directions(rng, inward, mu, rng.random(size) < flush_fraction)
        k = max(approach_angles, 1)
        total += size * k
        # 3. the chord through the object, from just inside p
        eps = 1e-9 * obj.length_scale
        exit_face, exit_t = caster.first_hits(p + eps * axes, axes, gripper.max_opening - eps)
        narrow = exit_face >= 0
        rejects[TOO_WIDE] += k * int(np.sum(~narrow))
        p, axes, exit_t = p[narrow], axes[narrow], exit_t[narrow]
        centers = p + (0.5 * (exit_t + eps))[:, None] * axes
        # 4. close the jaws, antipodal test
        jaws = close_jaws(obj, caster, centers, axes, gripper.max_opening, gripper.min_opening)
        for reason, count in Counter(jaws.reason[~jaws.ok]).items():
            rejects[str(reason)] += k * int(count)
        ok = jaws.ok
        cos_mu = 1.0 / np.sqrt(1.0 + mu**2)
        c1 = np.einsum("ij,ij->i", np.nan_to_num(jaws.normals[:, 0]), axes)
        c2 = -np.einsum("ij,ij->i", np.nan_to_num(jaws.normals[:, 1]), axes)
        antipodal = ok & (c1 >= cos_mu) & (c2 >= cos_mu)
        rejects[NOT_ANTIPODAL] += k * int(np.sum(ok & ~antipodal))
        centers, axes, width = centers[antipodal], axes[antipodal], jaws.width[antipodal]
        # 5. approach angles and collisions
        theta0 = 2 * np.pi * rng.random(len(centers))
        angles = (theta0[:, None] + 2 * np.pi * np.arange(k)[None, :] / k).reshape(-1)
        poses = GraspPoses(np.repeat(centers, k, axis=0), np.repeat(axes, k, axis=0), angles)
        width = np.repeat(width, k)
        frames = poses.frames()
        hit = checker.in_collision(poses.centers, frames)
        rejects[COLLISION] += int(hit.sum())
        keep = np.flatnonzero(~hit)
        # 6. de-duplicate against everything kept, in sampling order
        for done, i in enumerate(keep):
            if len(kept_centers) >= n:
                rejects[NOT_NEEDED] += len(keep) - done
                break
            if len(kept_centers):
                near = np.linalg.norm(kept_centers - poses.centers[i], axis=1) < min_distance
                if near.any():
                    d = np.linalg.norm(
                        kept_centers[near] - poses.centers[i], axis=1
                    ) + r * frame_angle(kept_R[near], frames[i][None])
                    if np.any(d < min_distance):
                        rejects[DUPLICATE] += 1
                        continue
            kept_centers = np.vstack([kept_centers, poses.centers[i]])
            kept_R = np.concatenate([kept_R, frames[i][None]])
            kept_c.append(poses.centers[i])
            kept_a.append(poses.axes[i])
            kept_t.append(poses.angles[i])
            kept_w.append(width[i])
    out = GraspPoses(
        np.array(kept_c).reshape(-1, 3), np.array(kept_a).reshape(-1, 3), np.array(kept_t)
    )
    return SampleResult(out, np.array(kept_w), rejects, total, time.perf_counter() - start)
