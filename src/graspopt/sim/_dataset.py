r"""A grasp table simulated in parallel: chunks of grasps on a local pool or a Dask client.

:func:`simulate_table` takes a table of grasps (``graspopt sample``'s, or a label table: the pose
columns ``cx cy cz ax ay az angle`` and ``grasp_id``), decomposes the object once (in the calling
process, cached), and runs :func:`~._simulate.simulate_grasps` on chunks of the grasps through
:func:`graspopt.parallel.parallel_map`, as :func:`graspopt.mesh.label_objects` runs objects. Every
trial is seeded by its ``grasp_id``, so the outcomes do not depend on the chunking, the number of
processes or the order. The result has ``object`` and ``grasp_id`` first, and joins the label table
on them.
"""

from __future__ import annotations

import functools
import os
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core._arrays import whole_number
from ..errors import InvalidGraspError
from ..mesh._checks import friction, instance, optional_instance, seed_number
from ..mesh._gripper import ParallelJawGripper
from ..mesh._labels import poses_from_frame
from ..mesh._objects import MeshObject, load_object
from ..mesh._poses import GraspPoses
from ..parallel import parallel_map
from ._decomposition import DEFAULT_MAX_PARTS, ConvexParts, convex_parts
from ._settings import Physics, Protocol
from ._simulate import simulate_grasps

if TYPE_CHECKING:
    import pandas as pd

DEFAULT_CHUNK = 16
"""Grasps per task: a chunk compiles the scene once (a few milliseconds) and runs its trials."""

MAX_CHUNK = 100_000


@dataclass(frozen=True, eq=False)
class SimJob:
    """One chunk of trials (picklable, for process pools and Dask): :func:`run_sim_job` runs it.

    Attributes
    ----------
    mesh : str
        The mesh file, loaded with :func:`graspopt.mesh.load_object` at ``scale``.
    scale : float
        The factor from the file's units to metres.
    parts : ConvexParts
        The object's convex parts (decomposed once, by the caller).
    poses : GraspPoses
        The chunk's grasps.
    index : ndarray of int
        The ``grasp_id`` of each grasp (it seeds its shake).
    gripper : ParallelJawGripper
        The gripper.
    mu : float
        The contacts' friction.
    physics : Physics
        MuJoCo's settings.
    protocol : Protocol
        The trial.
    seed : int
        The seed of the shakes.
    """

    mesh: str
    scale: float
    parts: ConvexParts
    poses: GraspPoses
    index: np.ndarray
    gripper: ParallelJawGripper
    mu: float
    physics: Physics
    protocol: Protocol
    seed: int


def _stamp(mesh: str) -> tuple[int, int]:
    """The file's size and modification time: a changed file is loaded again."""
    try:
        info = os.stat(mesh)
    except OSError:
        return (-1, -1)
    return (info.st_size, info.st_mtime_ns)


@functools.lru_cache(maxsize=4)
def _loaded(mesh: str, scale: float, stamp: tuple[int, int]) -> MeshObject:
    """The object of a mesh file, loaded once per process (per version of the file)."""
    return load_object(mesh, scale=scale)


def run_sim_job(job: SimJob) -> pd.DataFrame:
    """The outcomes of one chunk (:func:`~._simulate.simulate_grasps`), indexed by position.

    Parameters
    ----------
    job : SimJob
        The chunk.

    Returns
    -------
    pandas.DataFrame
        The table of :func:`~._simulate.simulate_grasps`.
    """
    obj = _loaded(job.mesh, job.scale, _stamp(job.mesh))
    return simulate_grasps(
        obj,
        job.poses,
        job.gripper,
        mu=job.mu,
        physics=job.physics,
        protocol=job.protocol,
        seed=job.seed,
        index=job.index,
        parts=job.parts,
    )


def _grasp_ids(table: pd.DataFrame) -> np.ndarray:
    if "grasp_id" not in table.columns:
        return np.arange(len(table), dtype=np.int64)
    ids = table["grasp_id"]
    if ids.dtype.kind not in "iu" or (len(ids) and int(ids.min()) < 0):
        raise InvalidGraspError(
            "the grasp table's grasp_id column must hold whole numbers >= 0 (they seed the trials)"
        )
    if ids.duplicated().any():
        first = int(ids[ids.duplicated()].iloc[0])
        raise InvalidGraspError(f"the grasp table names grasp_id {first} twice")
    return ids.to_numpy(dtype=np.int64)


def simulate_table(
    mesh: str | os.PathLike[str],
    table: pd.DataFrame,
    gripper: ParallelJawGripper,
    *,
    scale: float = 1.0,
    mu: float | None = None,
    physics: Physics | None = None,
    protocol: Protocol | None = None,
    seed: int = 0,
    chunk: int = DEFAULT_CHUNK,
    processes: int | None = None,
    client: Any = None,
    progress: bool = False,
    cache_dir: Any = None,
    max_parts: int = DEFAULT_MAX_PARTS,
) -> pd.DataFrame:
    """Simulate every grasp of a table on one mesh, in chunks, in parallel.

    Parameters
    ----------
    mesh : str or path-like
        The mesh file the grasps were sampled on.
    table : pandas.DataFrame
        The grasps: the pose columns ``cx cy cz ax ay az angle``, and ``grasp_id`` (whole
        numbers, each once; default the row numbers) and ``object`` if present.
    gripper : ParallelJawGripper
        The gripper.
    scale : float
        The factor from the file's units to metres (the table's); default 1.
    mu, physics, protocol, seed
        As :func:`~._simulate.simulate_grasps` (``mu`` defaults to ``gripper.mu``).
    chunk : int
        Grasps per task; default :data:`DEFAULT_CHUNK`.
    processes : int, optional
        Local worker processes (``-1``: every CPU); default in-process.
    client : dask.distributed.Client or str, optional
        A Dask client or scheduler address; it takes precedence over ``processes``.
    progress : bool
        Draw a progress bar (per chunk) on stderr; default False.
    cache_dir : str or path-like, optional
        Where the decomposition is kept (:func:`~._decomposition.convex_parts`).
    max_parts : int
        The most convex parts of the object (1: its hull, without CoACD); default
        :data:`~._decomposition.DEFAULT_MAX_PARTS`.

    Returns
    -------
    pandas.DataFrame
        ``object`` (when the table has it), ``grasp_id``, then the outcome columns and
        ``t_sim`` of :func:`~._simulate.simulate_grasps`, one row per grasp in the table's
        order. ``attrs`` hold the settings (``mu``, ``physics``, ``protocol``, ``seed``),
        ``mass``, ``mass_source``, ``parts``, ``seconds`` (wall time) and ``throughput``
        (grasps per second).

    Raises
    ------
    InvalidGraspError
        If an argument is not of its type or range, or the table's poses or ids are not valid
        (before the mesh is loaded).
    InvalidGeometryError
        If the mesh cannot be loaded or decomposed.
    MissingDependencyError
        If mujoco, trimesh or coacd is not installed.
    ParallelError
        If the pool or the cluster cannot run the chunks.
    """
    import pandas as pd

    start = time.perf_counter()
    instance(table, pd.DataFrame, "table")
    instance(gripper, ParallelJawGripper, "gripper")
    poses = poses_from_frame(table)
    ids = _grasp_ids(table)
    size = whole_number(chunk, "chunk", minimum=1, maximum=MAX_CHUNK)
    whole_number(max_parts, "max_parts", minimum=1, maximum=64)
    seed_value = seed_number(seed)
    physics = optional_instance(physics, Physics, "physics") or Physics()
    protocol = optional_instance(protocol, Protocol, "protocol") or Protocol()
    mu_value = gripper.mu if mu is None else friction(mu)
    obj = load_object(mesh, scale=scale)
    parts = convex_parts(obj, cache_dir=cache_dir, max_parts=max_parts)
    jobs = [
        SimJob(
            os.fspath(mesh),
            obj.scale,
            parts,
            poses.take(slice(k, k + size)),
            ids[k : k + size],
            gripper,
            mu_value,
            physics,
            protocol,
            seed_value,
        )
        for k in range(0, len(poses), size)
    ]
    tables = parallel_map(
        run_sim_job,
        jobs,
        processes=processes,
        client=client,
        chunksize=1,
        progress=progress,
        min_items=2,
    )
    out = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    out.insert(0, "grasp_id", ids)
    if "object" in table.columns:
        out.insert(0, "object", table["object"].to_numpy())
    first = tables[0].attrs if tables else {}
    seconds = time.perf_counter() - start
    out.attrs.update(
        {k: first[k] for k in ("mu", "physics", "protocol", "mass", "mass_source") if k in first},
        parts=len(parts),
        seed=seed_value,
        seconds=seconds,
        throughput=len(out) / seconds if seconds > 0 else float("inf"),
    )
    return out
