r"""Seeds of the jaw ascent: the sampler's best distinct grasps out of a larger pool.

:func:`top_jaw_seeds` samples ``pool`` grasps (:func:`~._sampler.sample_grasps`, one approach angle
per closing axis: the approach angle moves no contact, it only decides collisions), evaluates the
certified quality of each (its two soft contacts, as :func:`~._jaw_ascent.ascend_jaws` climbs it)
and keeps the ``count`` best whose contacts differ (two poses with the same contacts to
:math:`10^{-6}\rho` count once).
"""

from __future__ import annotations

import numpy as np

from ..core._arrays import check_option, whole_number
from ..methods import quality_many
from ._checks import friction, instance, same_mesh, seed_number
from ._closing import close_jaws
from ._gripper import ParallelJawGripper
from ._jaw_ascent import NORMS, soft_pair
from ._objects import MeshObject
from ._poses import GraspPoses
from ._raycast import RayCaster
from ._sampler import sample_grasps

DISTINCT = 1e-6
"""Contacts closer than this fraction of the object's size are the same."""


def top_jaw_seeds(
    obj: MeshObject,
    gripper: ParallelJawGripper,
    count: int,
    *,
    pool: int | None = None,
    seed: int = 0,
    norm: str = "l1",
    mu: float | None = None,
    edges: int = 8,
    caster: RayCaster | None = None,
) -> tuple[GraspPoses, np.ndarray]:
    """The ``count`` best distinct sampled grasps of ``pool`` (see the module docstring).

    Parameters
    ----------
    obj : MeshObject
    gripper : ParallelJawGripper
    count : int
        The seeds wanted (1 .. 10,000).
    pool : int, optional
        The grasps sampled (``count`` .. 1,000,000); default ``100 * count``.
    seed : int
        The sampler's seed (default 0).
    norm : {"l1", "linf"}
        The quality that ranks them (default ``"l1"``).
    mu : float, optional
        The contacts' friction; default ``gripper.mu``.
    edges : int
        Pyramid generators per contact (default 8).
    caster : RayCaster, optional
        A ray caster built on ``obj``.

    Returns
    -------
    poses : GraspPoses
        The seeds, best first (fewer than ``count`` when the pool holds fewer distinct grasps).
    values : ndarray
        Their certified quality.
    """
    instance(obj, MeshObject, "obj")
    instance(gripper, ParallelJawGripper, "gripper")
    count = whole_number(count, "count", minimum=1, maximum=10_000)
    pool = 100 * count if pool is None else whole_number(pool, "pool", minimum=count, maximum=10**6)
    seed = seed_number(seed)
    check_option("norm", norm, NORMS)
    coefficient = gripper.mu if mu is None else friction(mu)
    edges = whole_number(edges, "edges", minimum=3, maximum=2**16)
    if caster is None:
        caster = RayCaster(obj.vertices, obj.faces)
    same_mesh(instance(caster, RayCaster, "caster"), obj, "caster")
    found = sample_grasps(obj, gripper, pool, seed=seed, approach_angles=1, caster=caster)
    poses = found.poses
    if len(poses) == 0:
        return poses, np.zeros(0)
    jaws = close_jaws(
        obj, caster, poses.centers, poses.axes, gripper.max_opening, gripper.min_opening
    )
    closed = np.flatnonzero(jaws.ok)
    grasps = [soft_pair(obj, gripper, jaws, int(i), coefficient, edges) for i in closed]
    values = np.full(len(poses), -np.inf)
    values[closed] = [r.value for r in quality_many(grasps, norm)]
    key = np.round(jaws.offsets[closed].reshape(len(closed), -1) / (DISTINCT * obj.rho))
    _, first = np.unique(key, axis=0, return_index=True)
    first = closed[first]
    order = first[np.argsort(-values[first], kind="stable")][:count]
    return GraspPoses(poses.centers[order], poses.axes[order], poses.angles[order]), values[order]


__all__ = ["DISTINCT", "top_jaw_seeds"]
