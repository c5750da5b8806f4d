r"""Simulated outcomes of many grasps of one object, and the timestep-halving convergence check.

:func:`simulate_grasps` runs one MuJoCo trial per pose (:mod:`._trial`) and returns a table,
one row per grasp, that joins a label table (:func:`graspopt.mesh.label_grasps`) by position or
by ``grasp_id``. :func:`timestep_check` runs the same trials at half the timestep and says which
fraction of the outcomes changed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core._arrays import id_strings
from ..errors import InvalidGraspError
from ..mesh._checks import friction, instance, optional_instance, seed_number
from ..mesh._gripper import ParallelJawGripper
from ..mesh._objects import MeshObject
from ..mesh._poses import GraspPoses
from ._decomposition import ConvexParts, convex_parts
from ._settings import Physics, Protocol
from ._trial import TrialRunner

if TYPE_CHECKING:
    import pandas as pd

OUTCOME_COLUMNS = ["held", "slip", "slip_angle", "gripped", "width_sim", "initial_contact"]
"""The outcome columns of :func:`simulate_grasps` (``width_sim``: the pads' distance after
closing, in the simulation)."""

CONVERGENCE_FRACTION = 0.05
"""The timestep-halving check passes when at most this fraction of the outcomes change."""


def _check(
    obj: Any,
    poses: Any,
    gripper: Any,
    mu: Any,
    physics: Any,
    protocol: Any,
    seed: Any,
    parts: Any,
) -> tuple[float, Physics, Protocol, int]:
    instance(obj, MeshObject, "obj")
    instance(poses, GraspPoses, "poses")
    instance(gripper, ParallelJawGripper, "gripper")
    mu_value = gripper.mu if mu is None else friction(mu)
    physics = optional_instance(physics, Physics, "physics") or Physics()
    protocol = optional_instance(protocol, Protocol, "protocol") or Protocol()
    optional_instance(parts, ConvexParts, "parts")
    return mu_value, physics, protocol, seed_number(seed)


def _indices(index: Any, n: int) -> np.ndarray:
    """The grasp numbers that seed each trial's shake: 0..n-1, or the integers given."""
    if index is None:
        return np.arange(n)
    values = np.asarray(index)
    if values.shape != (n,) or values.dtype.kind not in "iu":
        raise InvalidGraspError(
            f"index must hold one whole number per grasp ({n}), got {values.dtype} {values.shape}"
        )
    if n and (values.min() < 0 or values.max() >= 2**63):
        raise InvalidGraspError("index must hold whole numbers >= 0 (they seed the shakes)")
    return values.astype(np.int64)


def simulate_grasps(
    obj: MeshObject,
    poses: GraspPoses,
    gripper: ParallelJawGripper,
    *,
    mu: float | None = None,
    physics: Physics | None = None,
    protocol: Protocol | None = None,
    seed: int = 0,
    index: Any = None,
    parts: ConvexParts | None = None,
    cache_dir: Any = None,
    ids: Any = None,
) -> pd.DataFrame:
    """One simulated trial per grasp: held or not, how far the object slipped.

    Parameters
    ----------
    obj : MeshObject
        The object (:func:`graspopt.mesh.load_object`), in metres.
    poses : GraspPoses
        The grasps, in the object's frame (:func:`graspopt.mesh.sample_grasps`).
    gripper : ParallelJawGripper
        The gripper (its boxes are the fingers and the palm).
    mu : float, optional
        The friction coefficient of the contacts; default ``gripper.mu`` (the labels').
    physics : Physics, optional
        MuJoCo's settings; default ``Physics()``.
    protocol : Protocol, optional
        The trial; default ``Protocol()``.
    seed : int
        The seed of the shakes' directions; default 0. Grasp ``i`` draws from
        ``numpy.random.default_rng([seed, index[i]])``.
    index : array_like of int, optional
        Each grasp's number in its table (the ``grasp_id``), which seeds its shake; default
        0, 1, ... A grasp simulated alone or in a batch, in any process, gets the same outcome.
    parts : ConvexParts, optional
        The object's convex parts; default :func:`convex_parts` of ``obj`` (cached).
    cache_dir : str or path-like, optional
        Where :func:`convex_parts` keeps decompositions (when ``parts`` is not given).
    ids : sequence, optional
        Names of the grasps, the table's index; default 0, 1, ...

    Returns
    -------
    pandas.DataFrame
        Columns ``held`` (bool: the object touches both fingers at the end), ``slip`` (metres
        its centre of mass moved in the palm's frame after the closing; NaN when the fingers
        did not grip it), ``slip_angle`` (radians), ``gripped`` (both fingers touched it after
        the closing), ``width_sim`` (metres between the pads then), ``initial_contact`` (the
        open gripper touched it where it was placed), ``t_sim`` (seconds of the trial, wall
        time) and ``t_cpu`` (its CPU time: on a shared machine, what it costs a core). Its
        ``attrs`` hold ``mu``, ``physics``, ``protocol``, ``mass`` (kg), ``mass_source`` and
        ``parts``.

    Raises
    ------
    InvalidGraspError
        If an argument is not of its type or range (before any simulation).
    InvalidGeometryError
        If the object has no volume or cannot be decomposed.
    MissingDependencyError
        If mujoco, trimesh or coacd is not installed (``pip install "graspopt[sim]"``).

    Examples
    --------
    >>> import trimesh
    >>> from graspopt.mesh import load_object, ParallelJawGripper, GraspPoses
    >>> box = load_object(trimesh.creation.box([0.04, 0.05, 0.06]), name="box")
    >>> pose = GraspPoses([0, 0, 0.012], [1, 0, 0], [np.pi / 2])  # from above, across x
    >>> table = simulate_grasps(box, pose, ParallelJawGripper(mu=1.0))  # doctest: +SKIP
    >>> bool(table.held[0])  # doctest: +SKIP
    True
    """
    import pandas as pd

    mu_value, physics, protocol, seed_value = _check(
        obj, poses, gripper, mu, physics, protocol, seed, parts
    )
    numbers = _indices(index, len(poses))
    names = None if ids is None else id_strings(ids, len(poses))
    if parts is None:
        parts = convex_parts(obj, cache_dir=cache_dir)
    runner = TrialRunner(obj, parts, gripper, mu_value, physics, protocol)
    frames = poses.frames()
    rows = []
    for center, frame, number in zip(poses.centers, frames, numbers, strict=True):
        start, cpu = time.perf_counter(), time.process_time()
        out = runner.run(center, frame, np.random.default_rng([seed_value, int(number)]))
        rows.append(
            (
                out.held,
                out.slip,
                out.slip_angle,
                out.gripped,
                out.width,
                out.initial_contact,
                time.perf_counter() - start,
                time.process_time() - cpu,
            )
        )
    table = pd.DataFrame(rows, columns=[*OUTCOME_COLUMNS, "t_sim", "t_cpu"], index=names)
    for column in ("held", "gripped", "initial_contact"):
        table[column] = table[column].astype(bool)
    table.attrs.update(
        mu=mu_value,
        physics=physics.as_dict(),
        protocol=protocol.as_dict(),
        mass=runner.mass.mass,
        mass_source=runner.mass.source,
        parts=len(parts),
    )
    return table


@dataclass(frozen=True)
class ConvergenceCheck:
    """The timestep-halving check: outcomes at the timestep and at half of it.

    Attributes
    ----------
    timestep : float
        The timestep of the first run (seconds).
    changed : float
        The fraction of grasps whose ``held`` differs between the two runs.
    passed : bool
        ``changed <= limit``.
    limit : float
        The fraction allowed (:data:`CONVERGENCE_FRACTION`).
    held : float
        The fraction held at the timestep.
    held_halved : float
        The fraction held at half the timestep.
    """

    timestep: float
    changed: float
    passed: bool
    limit: float
    held: float
    held_halved: float


def timestep_check(
    obj: MeshObject,
    poses: GraspPoses,
    gripper: ParallelJawGripper,
    *,
    physics: Physics | None = None,
    limit: float = CONVERGENCE_FRACTION,
    **options: Any,
) -> ConvergenceCheck:
    """Simulate the grasps at ``physics.timestep`` and at half of it, and compare the outcomes.

    Parameters
    ----------
    obj, poses, gripper
        As :func:`simulate_grasps`.
    physics : Physics, optional
        The settings of the first run; default ``Physics()``. The second is
        :meth:`Physics.halved`.
    limit : float
        The fraction of outcomes that may change, in [0, 1]; default
        :data:`CONVERGENCE_FRACTION`.
    **options
        The other keyword arguments of :func:`simulate_grasps` (``mu``, ``protocol``, ``seed``,
        ``index``, ``parts``, ``cache_dir``).

    Returns
    -------
    ConvergenceCheck
        The fraction changed and whether it is within ``limit``.

    Raises
    ------
    InvalidGraspError
        As :func:`simulate_grasps`, and if ``limit`` is not in [0, 1].
    """
    from ..mesh._checks import fraction

    allowed = fraction(limit, "limit")
    physics = optional_instance(physics, Physics, "physics") or Physics()
    first = simulate_grasps(obj, poses, gripper, physics=physics, **options)
    second = simulate_grasps(obj, poses, gripper, physics=physics.halved(), **options)
    changed = float(np.mean(first.held.to_numpy() != second.held.to_numpy())) if len(poses) else 0.0
    return ConvergenceCheck(
        timestep=physics.timestep,
        changed=changed,
        passed=changed <= allowed,
        limit=allowed,
        held=float(first.held.mean()) if len(poses) else float("nan"),
        held_halved=float(second.held.mean()) if len(poses) else float("nan"),
    )
