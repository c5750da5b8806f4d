r"""Fingertip grasps on a mesh: n point or soft contacts climbing the certified quality.

The paper's §5 in 3-D: each of ``fingers`` contacts lies on a face of the mesh (as DFC's and
DexGraspNet's initial contact sets do), with the face's inward normal (constant per face). From
seed sets of surface points (area-weighted, drawn by :func:`numpy.random.default_rng`, so the
same ``seed`` gives the same grasps), each grasp climbs its objective by (sub)gradient ascent:

* ``objective="quality"``: the exact certified Q1 or Q∞ (of the signed quality while the grasp
  misses force closure), with :math:`\partial Q/\partial p_i` from
  ``quality_many(..., gradient=True)`` (:mod:`graspopt.methods.gradient`);
* ``objective="surrogate"``: DFC's energy, :math:`-\lVert G\,n\rVert^2`, the sum of the unit
  normal forces' wrenches, :math:`\partial/\partial p_i = -2\sqrt\lambda\, n_i \times S_\tau`
  (:math:`S_\tau` the torque part of the sum). It is the comparison the benchmarks make: the same
  optimiser, the same seeds, both scored by the true certified Q.

The derivative with respect to each point is projected on its face's plane (the normal is
constant on a face, so only the point moves). In the scaled coordinates :math:`p/\rho` a step goes
along the normalised gradient of all the fingers together, of length the grasp's trust radius, and
each finger walks that far along the surface, within its face and across edges to its neighbours
(:mod:`._surface_walk`). A step is kept only when the objective increases; then the radius doubles
(up to :data:`~._jaw_ascent.MAX_RADIUS`), otherwise it halves, and a grasp whose radius falls below
:data:`~._jaw_ascent.MIN_RADIUS` stops. A kink of Q (the gradient is one subgradient) or a face
edge (the normal jumps) is met by the shrinking steps.

Every returned grasp is evaluated again at the end by the exact method with its certified
bracket: the reported Q is that of the returned contacts, never the optimiser's estimate. The
contacts are on the surface by construction (barycentric coordinates on a face).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core._arrays import FloatArray, IntArray, check_option, real_number, whole_number
from ..core._grasp import Grasp
from ..errors import InvalidGeometryError
from ..methods import QualityBatch, quality_many
from ..parallel import progress_bar
from ._checks import flag, friction, instance, seed_number
from ._jaw_ascent import MAX_RADIUS, MIN_RADIUS, NORMS, START_RADIUS
from ._objects import MeshObject
from ._surface_walk import SurfaceGraph, walk

CONTACTS = ("hard", "soft")
OBJECTIVES = ("quality", "surrogate")
MIN_FINGERS, MAX_FINGERS = 2, 5
MAX_GRASPS = 10_000


@dataclass(frozen=True)
class FingertipAscent:
    """The optimised fingertip grasps, their certified quality, and how the ascent went.

    Attributes
    ----------
    faces : ndarray, shape (g, n)
        The face each contact lies on.
    barycentric : ndarray, shape (g, n, 3)
        Each contact's barycentric coordinates on its face.
    points : ndarray, shape (g, n, 3)
        The contacts, in the mesh's frame (metres).
    normals : ndarray, shape (g, n, 3)
        Their inward unit normals (the faces').
    grasps : list of Grasp
        The returned grasps (about the object's centre, torque weight ``obj.lam``).
    quality, seed_quality : QualityBatch
        The certified quality (exact method) of the returned grasps and of the seeds.
    steps : ndarray, shape (g,)
        The number of steps each grasp kept.
    objective : str
        What was climbed (``"quality"`` or ``"surrogate"``).
    iterations : int
        The rounds run.
    seconds : float
        The wall time.
    """

    faces: IntArray
    barycentric: FloatArray
    points: FloatArray
    normals: FloatArray
    grasps: list[Grasp]
    quality: QualityBatch
    seed_quality: QualityBatch
    steps: np.ndarray
    objective: str
    iterations: int
    seconds: float

    @property
    def best(self) -> int:
        """The index of the grasp of highest certified quality."""
        return int(np.argmax([r.value for r in self.quality]))

    def __repr__(self) -> str:
        before = np.array([r.value for r in self.seed_quality])
        after = np.array([r.value for r in self.quality])
        return (
            f"FingertipAscent({len(after)} grasps of {self.faces.shape[1]} fingers, "
            f"{self.objective}: median Q {np.median(before):.4g} -> {np.median(after):.4g}, "
            f"best {np.max(after):.4g}; {self.iterations} rounds, {self.seconds:.3g} s)"
        )


@dataclass
class _Fingers:
    """What every evaluation shares: the surface, the contact model and the objective."""

    obj: MeshObject
    graph: SurfaceGraph
    norm: str
    contact: str
    mu: float
    torsion: float
    edges: int
    objective: str

    def grasp(self, faces: IntArray, bary: FloatArray) -> Grasp:
        """One grasp's contacts (in the object's frame about its centre)."""
        extra: dict[str, Any] = {"torsion": self.torsion} if self.contact == "soft" else {}
        return Grasp(
            self.graph.points(faces, bary),
            -self.graph.normals[faces],
            self.mu,
            contact=self.contact,
            edges=self.edges,
            lam=self.obj.lam,
            center=np.zeros(3),
            **extra,
        )

    def evaluate(self, faces: IntArray, bary: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The objective of each grasp and its derivatives with respect to the points."""
        if self.objective == "surrogate":
            return self._surrogate(faces, bary)
        grasps = [self.grasp(f, b) for f, b in zip(faces, bary, strict=True)]
        batch = quality_many(grasps, self.norm, gradient=True, errors="record")
        return climbing_values(batch, faces.shape[1])

    def _surrogate(self, faces: IntArray, bary: FloatArray) -> tuple[FloatArray, FloatArray]:
        r"""DFC's energy :math:`-\lVert\sum_i (n_i, \sqrt\lambda\, p_i \times n_i)\rVert^2`."""
        points = self.graph.points(faces, bary)
        normals = -self.graph.normals[faces]
        root = math.sqrt(self.obj.lam)
        force = normals.sum(axis=1)
        torque = root * np.cross(points, normals).sum(axis=1)
        values = -(np.sum(force**2, axis=1) + np.sum(torque**2, axis=1))
        d_points = -2.0 * root * np.cross(normals, torque[:, None, :])
        return values, d_points

    def certified(self, faces: IntArray, bary: FloatArray) -> tuple[list[Grasp], QualityBatch]:
        """The grasps and their certified quality (exact method)."""
        grasps = [self.grasp(f, b) for f, b in zip(faces, bary, strict=True)]
        return grasps, quality_many(grasps, self.norm)


def climbing_values(batch: QualityBatch, fingers: int) -> tuple[FloatArray, FloatArray]:
    """The signed quality and its derivatives with respect to the points, of each grasp.

    A grasp whose evaluation failed (``errors="record"``: e.g. a solver that could not solve the
    distance program of a miss) or has no finite derivative gets ``-inf`` and a zero derivative: a
    step to it is never kept, and from it no step is tried.
    """
    values = np.full(len(batch), -np.inf)
    d_points = np.zeros((len(batch), fingers, 3))
    for i, r in enumerate(batch):
        g = r.gradient
        if g is not None and np.isfinite(g.value) and np.all(np.isfinite(g.points)):
            values[i], d_points[i] = g.value, g.points
    return values, d_points


def surface_seeds(
    obj: MeshObject, count: int, fingers: int, rng: np.random.Generator
) -> tuple[IntArray, FloatArray]:
    """``count`` sets of ``fingers`` surface points, uniform on the surface (area-weighted)."""
    areas = obj.face_areas
    faces = rng.choice(len(areas), size=(count, fingers), p=areas / areas.sum())
    r1, r2 = rng.random((2, count, fingers))
    s = np.sqrt(r1)
    bary = np.stack([1.0 - s, s * (1.0 - r2), s * r2], axis=-1)
    return faces.astype(np.int64), bary


def ascend_fingertips(
    obj: MeshObject,
    fingers: int = 3,
    count: int = 20,
    *,
    seed: int = 0,
    norm: str = "l1",
    contact: str = "hard",
    mu: float = 0.5,
    torsion: float = 0.0,
    edges: int = 8,
    rounds: int = 30,
    pool: int | None = None,
    objective: str = "quality",
    progress: bool = False,
) -> FingertipAscent:
    r"""Place ``fingers`` contacts on ``obj``'s surface and climb Q (see the module docstring).

    Parameters
    ----------
    obj : MeshObject
    fingers : int
        The number of contacts per grasp (2 .. 5; default 3).
    count : int
        The number of grasps climbed (1 .. 10,000; default 20).
    seed : int
        The seed of the random surface points (default 0): the same seed, the same result.
    norm : {"l1", "linf"}
        The quality climbed and certified (default ``"l1"``).
    contact : {"hard", "soft"}
        Point contacts with Coulomb friction, or soft fingers (plus torsion; default ``"hard"``).
    mu : float
        The friction coefficient (default 0.5).
    torsion : float
        The soft fingers' torsional friction coefficient :math:`\gamma`, in metres (default 0;
        used with ``contact="soft"``).
    edges : int
        Pyramid generators per contact (default 8).
    rounds : int
        The most steps tried per grasp (1 .. 10,000; default 30).
    pool : int, optional
        Draw this many random sets (at least ``count``) and climb the ``count`` of highest
        certified quality; default ``count`` (every set drawn is climbed).
    objective : {"quality", "surrogate"}
        The certified quality (default) or DFC's surrogate :math:`-\lVert G n\rVert^2`.
    progress : bool
        Show a progress bar on stderr (one tick per round, with the median objective).

    Returns
    -------
    FingertipAscent

    Raises
    ------
    InvalidGraspError
        For a bad argument (before any quality is computed).
    InvalidGeometryError
        For a mesh without a face of positive area.
    """
    start = time.perf_counter()
    setup, fingers, count, rounds, pool, rng, show = _checked(
        obj,
        fingers,
        count,
        seed,
        norm,
        contact,
        mu,
        torsion,
        edges,
        rounds,
        pool,
        objective,
        progress,
    )
    faces, bary = surface_seeds(obj, pool, fingers, rng)
    if pool > count:
        _, first = setup.certified(faces, bary)
        keep = np.argsort([-r.value for r in first], kind="stable")[:count]
        faces, bary = faces[keep], bary[keep]
    _, seed_quality = setup.certified(faces, bary)
    values, d_points = setup.evaluate(faces, bary)
    radius = np.full(count, START_RADIUS)
    steps = np.zeros(count, dtype=np.int64)
    bar = progress_bar(rounds, show, unit="round")
    iterations = 0
    try:
        for _ in range(rounds):
            iterations += 1
            moved = _round(setup, faces, bary, values, d_points, radius, steps)
            if bar is not None:
                bar.set_postfix(stepping=moved, median=f"{np.median(values):.4g}")
                bar.update(1)
            if moved == 0:
                break
    finally:
        if bar is not None:
            bar.close()
    grasps, quality = setup.certified(faces, bary)
    return FingertipAscent(
        faces,
        bary,
        setup.graph.points(faces, bary) + obj.center,
        -setup.graph.normals[faces],
        grasps,
        quality,
        seed_quality,
        steps,
        objective,
        iterations,
        time.perf_counter() - start,
    )


def _checked(
    obj: Any,
    fingers: Any,
    count: Any,
    seed: Any,
    norm: Any,
    contact: Any,
    mu: Any,
    torsion: Any,
    edges: Any,
    rounds: Any,
    pool: Any,
    objective: Any,
    progress: Any,
) -> tuple[_Fingers, int, int, int, int, np.random.Generator, bool]:
    """Every argument checked, in order, and the shared set-up built."""
    instance(obj, MeshObject, "obj")
    fingers = whole_number(fingers, "fingers", minimum=MIN_FINGERS, maximum=MAX_FINGERS)
    count = whole_number(count, "count", minimum=1, maximum=MAX_GRASPS)
    rng = np.random.default_rng(seed_number(seed))
    check_option("norm", norm, NORMS)
    check_option("contact", contact, CONTACTS)
    coefficient = friction(mu)
    gamma = real_number(torsion, "torsion", minimum=0.0)
    edges = whole_number(edges, "edges", minimum=3, maximum=2**16)
    rounds = whole_number(rounds, "rounds", minimum=1, maximum=10_000)
    pool = count if pool is None else whole_number(pool, "pool", minimum=count, maximum=10**6)
    check_option("objective", objective, OBJECTIVES)
    show = flag(progress, "progress")
    if not np.sum(obj.face_areas) > 0:
        raise InvalidGeometryError(f"obj {obj.name!r} has no face of positive area")
    graph = SurfaceGraph.build(obj.local_triangles, obj.faces, obj.face_normals)
    setup = _Fingers(obj, graph, norm, contact, coefficient, gamma, edges, objective)
    return setup, fingers, count, rounds, pool, rng, show


def _walked(
    graph: SurfaceGraph,
    faces: IntArray,
    bary: FloatArray,
    moves: FloatArray,
    *,
    cross: bool = False,
) -> tuple[IntArray, FloatArray]:
    """Every finger of every grasp moved along the surface (:func:`~._surface_walk.walk`)."""
    out_f, out_b = faces.copy(), bary.copy()
    for k in range(len(faces)):
        for j in range(faces.shape[1]):
            out_f[k, j], out_b[k, j] = walk(
                graph, out_f[k, j], out_b[k, j], moves[k, j], cross=cross
            )
    return out_f, out_b


def _round(
    setup: _Fingers,
    faces: IntArray,
    bary: FloatArray,
    values: FloatArray,
    d_points: FloatArray,
    radius: FloatArray,
    steps: np.ndarray,
) -> int:
    """One step of every live grasp, kept where the objective rises; updates in place.

    Returns the number of grasps that tried a step.
    """
    rho = setup.obj.rho
    live = np.flatnonzero(radius >= MIN_RADIUS)
    normals = setup.graph.normals[faces[live]]
    g = d_points[live]
    g = g - np.sum(g * normals, axis=-1, keepdims=True) * normals
    size = np.linalg.norm(g.reshape(len(live), -1), axis=1)
    moving = size > 0
    radius[live[~moving]] = 0.0  # (a flat point: nothing to climb)
    live, g, size = live[moving], g[moving], size[moving]
    if live.size == 0:
        return 0
    moves = (rho * radius[live] / size)[:, None, None] * g
    trial_f, trial_b = _walked(setup.graph, faces[live], bary[live], moves, cross=True)
    new_values, new_d = setup.evaluate(trial_f, trial_b)
    better = new_values > values[live]
    # a step refused where a finger crossed an edge is tried again with every finger on its face
    crossed = np.flatnonzero(~better & np.any(trial_f != faces[live], axis=1))
    if crossed.size:
        f2, b2 = _walked(setup.graph, faces[live[crossed]], bary[live[crossed]], moves[crossed])
        v2, d2 = setup.evaluate(f2, b2)
        up = v2 > values[live[crossed]]
        redo = crossed[up]
        trial_f[redo], trial_b[redo] = f2[up], b2[up]
        new_values[redo], new_d[redo] = v2[up], d2[up]
        better[redo] = True
    kept = live[better]
    faces[kept], bary[kept] = trial_f[better], trial_b[better]
    values[kept], d_points[kept] = new_values[better], new_d[better]
    steps[kept] += 1
    radius[kept] = np.minimum(2.0 * radius[kept], MAX_RADIUS)
    radius[live[~better]] *= 0.5
    return int(live.size)


__all__ = ["CONTACTS", "OBJECTIVES", "FingertipAscent", "ascend_fingertips", "surface_seeds"]
