r"""Datasets: sample and label the grasps of many objects, as one tidy table, in parallel.

One row per grasp: ``object``, ``grasp_id``, the pose (``cx cy cz``, ``ax ay az``, ``angle``), the
``width``, the contacts (``p1_x`` … ``n2_z``; inward normals), every label, and the times. Tables are
written to Parquet with the gripper, the friction and the object's frame in the file's metadata,
so that :func:`read_table` followed by :func:`~graspopt.mesh._labels.label_grasps` on the same mesh
gives the same numbers.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._optional import optional_import
from ..errors import InvalidGraspError
from ..io._rows import table_format
from ..parallel import parallel_map
from ._gripper import ParallelJawGripper
from ._labels import label_grasps
from ._objects import load_object
from ._raycast import RayCaster
from ._robust import Perturbation, robust_quality
from ._sampler import sample_grasps

if TYPE_CHECKING:
    import pandas as pd

METADATA_KEY = b"graspopt.mesh"


@dataclass(frozen=True)
class LabelJob:
    """What to do with one object (picklable, for process pools and Dask).

    :func:`run_job` does it: load the mesh, sample ``n`` grasps, label them, and add the robust
    quality when ``robust`` is given.

    Attributes
    ----------
    mesh : str
        The path of the mesh file (:func:`load_object`).
    n : int
        The number of grasps to sample (:func:`sample_grasps`).
    gripper : ParallelJawGripper
        The gripper; default ``ParallelJawGripper()``.
    seed : int
        The seed of the sampler and of the perturbations; default 0.
    scale : float
        The factor from the file's units to metres; default 1.
    robust : Perturbation or None
        The perturbations of the robust quality (:func:`robust_quality`); default ``None``, no
        robust quality.
    engine : {"auto", "embree", "numpy"}
        The ray engine (:class:`RayCaster`); default ``"auto"``.
    """

    mesh: str
    n: int
    gripper: ParallelJawGripper = field(default_factory=ParallelJawGripper)
    seed: int = 0
    scale: float = 1.0
    robust: Perturbation | None = None
    engine: str = "auto"


def run_job(job: LabelJob) -> pd.DataFrame:
    """Load, sample and label one object.

    Parameters
    ----------
    job : LabelJob
        The object and what to do with it.

    Returns
    -------
    pandas.DataFrame
        The columns of :func:`label_grasps`, then those of :func:`robust_quality` when
        ``job.robust`` is set, then ``t_sample`` (the sampling's seconds per grasp). Its
        ``attrs`` hold ``rejects`` (the sampler's rejects by reason, a dict) and ``seconds``
        (the wall time).

    Raises
    ------
    InvalidGeometryError
        If the mesh cannot be loaded (:func:`load_object`) or ``job.engine`` is not available.
    MissingDependencyError
        If trimesh or python-fcl is not installed.
    """
    import pandas as pd

    start = time.perf_counter()
    obj = load_object(job.mesh, scale=job.scale)
    caster = RayCaster(obj.vertices, obj.faces, job.engine)
    sampled = sample_grasps(obj, job.gripper, job.n, seed=job.seed, caster=caster)
    table = label_grasps(obj, sampled.poses, job.gripper, caster=caster)
    if job.robust is not None:
        robust = robust_quality(
            obj, sampled.poses, job.gripper, perturbation=job.robust, seed=job.seed, caster=caster
        )
        table = pd.concat([table, robust], axis=1)
    table["t_sample"] = sampled.seconds / max(len(table), 1)
    table.attrs["rejects"] = dict(sampled.rejects)
    table.attrs["seconds"] = time.perf_counter() - start
    return table


def label_objects(
    meshes: list[str],
    n: int,
    *,
    gripper: ParallelJawGripper | None = None,
    seed: int = 0,
    scale: float = 1.0,
    robust: Perturbation | None = None,
    processes: int | None = None,
    client: Any = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Sample and label ``n`` grasps on each mesh, objects in parallel (a pool or a Dask client).

    Each mesh is one :class:`LabelJob` run by :func:`run_job`, one object per task of
    :func:`graspopt.parallel.parallel_map`.

    Parameters
    ----------
    meshes : list of str or path-like
        The mesh files.
    n : int
        The number of grasps to sample on each mesh.
    gripper : ParallelJawGripper, optional
        The gripper; default ``ParallelJawGripper()``.
    seed : int
        The seed of the first mesh; the k-th mesh (from 0) is sampled and perturbed with
        ``seed + k``. Default 0.
    scale : float
        The factor from the files' units to metres, the same for every mesh; default 1.
    robust : Perturbation, optional
        Add the robust quality with these perturbations; default none.
    processes : int, optional
        The number of local worker processes (``-1``: every CPU); default in-process. Fewer
        meshes than :data:`graspopt.parallel.SERIAL_BELOW` (8) run in-process whatever it is.
    client : dask.distributed.Client or str, optional
        A Dask client or scheduler address to run on; it takes precedence over ``processes``.
    progress : bool
        Draw a progress bar on stderr; default False.

    Returns
    -------
    pandas.DataFrame
        The tables of :func:`run_job`, one after the other in the order of ``meshes``, with a
        new index. ``table.attrs`` holds ``seconds`` (wall time) and ``throughput`` (grasps per
        second).

    Raises
    ------
    InvalidGeometryError, MissingDependencyError
        As :func:`run_job`; the first error, in the order of ``meshes``, propagates.
    InvalidGraspError
        If ``processes`` is not one :func:`graspopt.parallel.parallel_map` takes (a positive
        whole number, or -1).
    ParallelError
        If the process pool or the Dask cluster cannot run the jobs.
    """
    import pandas as pd

    start = time.perf_counter()
    g = gripper or ParallelJawGripper()
    jobs = [LabelJob(os.fspath(m), n, g, seed + k, scale, robust) for k, m in enumerate(meshes)]
    tables = parallel_map(
        run_job, jobs, processes=processes, client=client, chunksize=1, progress=progress
    )
    out = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    out.attrs["seconds"] = time.perf_counter() - start
    out.attrs["throughput"] = (
        len(out) / out.attrs["seconds"] if out.attrs["seconds"] > 0 else float("inf")
    )
    return out


def _metadata(
    gripper: ParallelJawGripper | None, extra: dict[str, Any] | None
) -> dict[bytes, bytes]:
    info: dict[str, Any] = {"gripper": asdict(gripper) if gripper else None, **(extra or {})}
    return {METADATA_KEY: json.dumps(info).encode()}


def write_table(
    table: pd.DataFrame,
    path: str | Path,
    *,
    gripper: ParallelJawGripper | None = None,
    extra: dict[str, Any] | None = None,
) -> None:
    """Write a grasp table to Parquet (``.parquet``) or CSV (``.csv``), with the gripper.

    A Parquet file keeps ``{"gripper": ..., **extra}`` as JSON in its metadata, which
    :func:`read_table` gives back; a CSV file keeps the table only.

    Parameters
    ----------
    table : pandas.DataFrame
        The table, e.g. of :func:`label_grasps`; its index is not written.
    path : str or pathlib.Path
        The file; its suffix, ``.parquet`` or ``.csv``, chooses the format.
    gripper : ParallelJawGripper, optional
        The gripper the table was made with, stored as its fields (Parquet only); default none.
    extra : dict, optional
        More JSON-serialisable metadata (Parquet only).

    Raises
    ------
    InvalidGraspError
        If the suffix of ``path`` is not ``.parquet`` or ``.csv``.
    MissingDependencyError
        If pyarrow is not installed (for Parquet).
    """
    if _table_kind(path) == "csv":
        table.to_csv(path, index=False)
        return
    pa = optional_import("pyarrow", "writing Parquet")
    pq = optional_import("pyarrow.parquet", "writing Parquet")
    arrow = pa.Table.from_pandas(table, preserve_index=False)
    meta = dict(arrow.schema.metadata or {})
    meta.update(_metadata(gripper, extra))
    pq.write_table(arrow.replace_schema_metadata(meta), path)


def _table_kind(path: str | Path) -> str:
    kind = table_format(path)
    if kind == "json":
        raise InvalidGraspError(f"{path}: a mesh grasp table is .parquet or .csv")
    return kind


def read_table(path: str | Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """A grasp table and its metadata (``{"gripper": ParallelJawGripper or None, ...}``).

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.parquet`` or ``.csv`` file, as :func:`write_table` writes them.

    Returns
    -------
    table : pandas.DataFrame
        The table.
    info : dict
        The metadata :func:`write_table` stored: ``"gripper"`` (a :class:`ParallelJawGripper`,
        or ``None`` if none was stored) and the ``extra`` entries. A CSV file has none:
        ``{"gripper": None}``.

    Raises
    ------
    InvalidGraspError
        If there is no file at ``path``, its suffix is not ``.parquet`` or ``.csv``, or pyarrow
        cannot read it as Parquet.
    MissingDependencyError
        If pyarrow is not installed (for Parquet).
    """
    import pandas as pd

    if not os.path.exists(path):
        raise InvalidGraspError(f"no grasp table at {str(path)!r}")
    if _table_kind(path) == "csv":
        return pd.read_csv(path), {"gripper": None}
    pq = optional_import("pyarrow.parquet", "reading Parquet")
    try:
        arrow = pq.read_table(path)
    except Exception as exc:
        raise InvalidGraspError(f"could not read {str(path)!r} as Parquet: {exc}") from exc
    raw = (arrow.schema.metadata or {}).get(METADATA_KEY)
    info: dict[str, Any] = json.loads(raw) if raw else {"gripper": None}
    if info.get("gripper"):
        info["gripper"] = ParallelJawGripper(**info["gripper"])
    return arrow.to_pandas(), info
