r"""A first optimiser of parallel-jaw grasps: gradient ascent on the certified quality.

From seed poses (e.g. :func:`~._sampler.sample_grasps`), each grasp's pose — centre :math:`c` and
closing axis :math:`a` (the approach angle moves no contact, so it is kept) — climbs the
quality of the two soft-finger contacts its jaws find (pyramids of ``edges`` generators, torsion
``gripper.torsion``): the derivative of Q (of the signed quality while the grasp misses force
closure: :mod:`graspopt.methods.gradient`) with respect to the contacts, carried to the pose by
:func:`~._pose_derivatives.jaw_derivatives`. In the scaled pose :math:`z = (c/\rho, a)` a step
goes along the normalised gradient, of length the grasp's trust radius; it is kept only when the
jaws close on the mesh within the opening, the open gripper is free of the object (python-fcl)
and Q increases — then the radius doubles (up to :data:`MAX_RADIUS`), otherwise it halves, and a
grasp whose radius falls below :data:`MIN_RADIUS` stops. So the infeasible region is never entered
(a step into it is refused, not projected back), Q never decreases, and at a kink of Q (a
nondifferentiable point: the gradient is one subgradient) or a triangle edge (a one-sided
derivative) the shrinking steps find the side that still climbs, or stop.

Every returned grasp is evaluated again at the end, by the exact method with its certified
bracket: the reported Q is that of the returned pose, never the optimiser's estimate.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np

from ..core._arrays import FloatArray, check_option, whole_number
from ..core._grasp import Grasp
from ..errors import InvalidGraspError
from ..methods import QualityBatch, quality_many
from ._checks import flag, friction, instance
from ._closing import JawContacts, close_jaws
from ._gripper import CollisionChecker, ParallelJawGripper
from ._objects import MeshObject
from ._pose_derivatives import jaw_derivatives
from ._poses import GraspPoses
from ._raycast import RayCaster
from ._sampler import ray_tools

START_RADIUS = 0.05
"""The first trust radius of every grasp, in the scaled pose (a move of 5 % of the object's size
:math:`\\rho`, or 0.05 rad of the axis)."""

MAX_RADIUS = 0.5
MIN_RADIUS = 1e-4
"""A grasp stops once its trust radius falls below this."""

NORMS = ("l1", "linf")


@dataclass(frozen=True)
class JawAscent:
    """The optimised poses, their certified quality, and how the ascent went.

    Attributes
    ----------
    poses : GraspPoses
        The returned poses (a seed's own when no step was kept), approach angles as given.
    quality : QualityBatch
        The certified quality of each returned grasp (its two soft contacts), by the exact method.
    seed_quality : QualityBatch
        The same for the seeds.
    steps : ndarray, shape (n,)
        The number of steps each grasp kept.
    iterations : int
        The rounds run (every live grasp tries one step per round).
    seconds : float
        The wall time.
    """

    poses: GraspPoses
    quality: QualityBatch
    seed_quality: QualityBatch
    steps: np.ndarray
    iterations: int
    seconds: float

    def __repr__(self) -> str:
        before = np.array([r.value for r in self.seed_quality])
        after = np.array([r.value for r in self.quality])
        return (
            f"JawAscent({len(after)} grasps, {int((after > before).sum())} improved; median Q "
            f"{np.median(before):.4g} -> {np.median(after):.4g}; {self.iterations} rounds, "
            f"{self.seconds:.3g} s)"
        )


@dataclass
class _Setup:
    """What every evaluation of the ascent shares."""

    obj: MeshObject
    gripper: ParallelJawGripper
    caster: RayCaster
    checker: CollisionChecker
    norm: str
    mu: float
    edges: int

    def grasp(self, jaws: JawContacts, i: int) -> Grasp:
        """Grasp i's two soft-finger contacts (:func:`soft_pair`)."""
        return soft_pair(self.obj, self.gripper, jaws, i, self.mu, self.edges)

    def evaluate(
        self, centers: FloatArray, axes: FloatArray, angles: FloatArray
    ) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray]:
        """Feasible, value (signed), and pose gradients (centre, axis) of each pose."""
        n = len(centers)
        jaws = close_jaws(
            self.obj,
            self.caster,
            centers,
            axes,
            self.gripper.max_opening,
            self.gripper.min_opening,
        )
        feasible = jaws.ok.copy()
        frames = GraspPoses(centers, axes, angles).frames()
        if feasible.any():
            feasible[feasible] = ~self.checker.in_collision(centers[feasible], frames[feasible])
        values = np.full(n, -np.inf)
        d_center, d_axis = np.zeros((n, 3)), np.zeros((n, 3))
        idx = np.flatnonzero(feasible)
        if idx.size == 0:
            return feasible, values, d_center, d_axis
        batch = quality_many(
            [self.grasp(jaws, int(i)) for i in idx], self.norm, gradient=True, errors="record"
        )
        sub = JawContacts(
            jaws.points[idx],
            jaws.normals[idx],
            jaws.faces[idx],
            jaws.width[idx],
            jaws.reason[idx],
            jaws.offsets[idx],
        )
        derivs = jaw_derivatives(self.obj, sub, centers[idx], axes[idx])
        # (a grasp whose derivative failed, e.g. a miss's distance program that the only solver
        # installed could not solve, keeps -inf and a zero gradient: never stepped to, nor from)
        d_points, d_normals = np.zeros((idx.size, 2, 3)), np.zeros((idx.size, 2, 3))
        got = np.zeros(idx.size, dtype=bool)
        for k, r in enumerate(batch):
            g = r.gradient
            if g is not None and np.isfinite(g.value) and np.all(np.isfinite(g.points)):
                got[k] = True
                d_points[k], d_normals[k] = g.points, g.normals
                values[idx[k]] = g.value
        dc, da, _ = derivs.pose_gradient(d_points, d_normals)
        dc[~got], da[~got] = 0.0, 0.0
        d_center[idx], d_axis[idx] = dc, da
        return feasible, values, d_center, d_axis


def ascend_jaws(
    obj: MeshObject,
    gripper: ParallelJawGripper,
    seeds: GraspPoses,
    *,
    norm: str = "l1",
    rounds: int = 30,
    mu: float | None = None,
    edges: int = 8,
    caster: RayCaster | None = None,
    checker: CollisionChecker | None = None,
    progress: bool = False,
) -> JawAscent:
    """Climb Q from each seed pose (see the module docstring).

    Parameters
    ----------
    obj : MeshObject
    gripper : ParallelJawGripper
        Its opening bounds the jaws, its boxes are checked for collisions, its ``mu`` (default)
        and ``torsion`` make the contacts.
    seeds : GraspPoses
        The starting poses; each must close on the mesh, collision-free.
    norm : {"l1", "linf"}
        The quality climbed (default ``"l1"``).
    rounds : int
        The most steps tried per grasp (1 .. 10,000; default 30).
    mu : float, optional
        The friction coefficient of the contacts; default ``gripper.mu``.
    edges : int
        Pyramid generators per contact (default 8).
    caster, checker : optional
        A ray caster and a collision checker built on ``obj`` (made here when not given).
    progress : bool
        Print one line per round on stderr (live grasps, median Q).

    Returns
    -------
    JawAscent

    Raises
    ------
    InvalidGraspError
        For a bad argument, or a seed whose jaws do not close on the mesh collision-free.
    """
    start = time.perf_counter()
    instance(obj, MeshObject, "obj")
    instance(gripper, ParallelJawGripper, "gripper")
    instance(seeds, GraspPoses, "seeds")
    check_option("norm", norm, NORMS)
    rounds = whole_number(rounds, "rounds", minimum=1, maximum=10_000)
    coefficient = gripper.mu if mu is None else friction(mu)
    show = flag(progress, "progress")
    caster, checker = ray_tools(obj, gripper, caster, checker)
    setup = _Setup(
        obj,
        gripper,
        caster,
        checker,
        norm,
        coefficient,
        whole_number(edges, "edges", minimum=3, maximum=2**16),
    )
    centers, axes, angles = seeds.centers.copy(), seeds.axes.copy(), seeds.angles.copy()
    feasible, values, d_center, d_axis = setup.evaluate(centers, axes, angles)
    if not feasible.all():
        bad = int(np.flatnonzero(~feasible)[0])
        raise InvalidGraspError(
            f"seed {bad} does not close on the mesh collision-free within the gripper's opening"
        )
    seed_quality = certified(setup, centers, axes)
    radius = np.full(len(centers), START_RADIUS)
    steps = np.zeros(len(centers), dtype=np.int64)
    rho = obj.rho
    iterations = 0
    for iterations in range(1, rounds + 1):
        live = np.flatnonzero(radius >= MIN_RADIUS)
        if live.size == 0:
            iterations -= 1
            break
        g = np.hstack([rho * d_center[live], d_axis[live]])
        size = np.linalg.norm(g, axis=1)
        moving = size > 0
        radius[live[~moving]] = 0.0  # (a flat point: nothing to climb)
        live, g, size = live[moving], g[moving], size[moving]
        if live.size == 0:
            break
        step = radius[live, None] * g / size[:, None]
        trial_c = centers[live] + rho * step[:, :3]
        trial_a = axes[live] + step[:, 3:]
        trial_a /= np.linalg.norm(trial_a, axis=1)[:, None]
        ok, new_values, new_dc, new_da = setup.evaluate(trial_c, trial_a, angles[live])
        better = ok & (new_values > values[live])
        kept = live[better]
        centers[kept], axes[kept] = trial_c[better], trial_a[better]
        values[kept], d_center[kept], d_axis[kept] = (
            new_values[better],
            new_dc[better],
            new_da[better],
        )
        steps[kept] += 1
        radius[kept] = np.minimum(2.0 * radius[kept], MAX_RADIUS)
        radius[live[~better]] *= 0.5
        if show:
            print(
                f"round {iterations}: {live.size} grasps stepping, {better.sum()} kept, "
                f"median Q {np.median(values):.5g}",
                file=sys.stderr,
            )
    poses = GraspPoses(centers, axes, angles)
    return JawAscent(
        poses,
        certified(setup, centers, axes),
        seed_quality,
        steps,
        iterations,
        time.perf_counter() - start,
    )


def certified(setup: _Setup, centers: FloatArray, axes: FloatArray) -> QualityBatch:
    """The certified quality (exact method) of the grasps the jaws find at these poses."""
    jaws = close_jaws(
        setup.obj,
        setup.caster,
        centers,
        axes,
        setup.gripper.max_opening,
        setup.gripper.min_opening,
    )
    return quality_many([setup.grasp(jaws, i) for i in range(len(centers))], setup.norm)


def soft_pair(
    obj: MeshObject, gripper: ParallelJawGripper, jaws: JawContacts, i: int, mu: float, edges: int
) -> Grasp:
    """The grasp :func:`ascend_jaws` climbs: jaw contact pair i of ``jaws`` as two soft fingers.

    Pyramids of ``edges`` generators, friction ``mu``, torsion ``gripper.torsion``, in the
    object's frame about its centre (torque weight ``obj.lam``).
    """
    return Grasp(
        jaws.offsets[i],
        jaws.normals[i],
        mu,
        contact="soft",
        torsion=gripper.torsion,
        edges=edges,
        lam=obj.lam,
        center=np.zeros(3),
    )


__all__ = ["JawAscent", "ascend_jaws", "soft_pair"]
