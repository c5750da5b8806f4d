r"""Datasets: sample and label the grasps of many objects, as one tidy table, in parallel.

One row per grasp: ``object``, ``grasp_id``, the pose (``cx cy cz``, ``ax ay az``, ``angle``), the
``width``, the contacts (``p1_x`` … ``n2_z``; inward normals), every label, and the times. Tables are
written to Parquet or CSV (:func:`graspopt.io.write_frame`: the same columns, dtypes and numbers
read back) with the gripper's dimensions and friction and any ``extra`` metadata in the file (the
command line stores the sampler's seed and the mesh's scale there), so that :func:`read_table`
followed by :func:`~graspopt.mesh._labels.label_grasps` on the same mesh, loaded at the same scale,
gives the same numbers. The object's frame (its centre and ``rho``) is not stored:
:func:`load_object` derives it from the mesh and the scale again, so a ``center=`` or ``rho=``
given to it must be given again.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core._arrays import bounded_repr, real_number
from ..errors import GraspOptError, InvalidGraspError
from ..io import read_frame, write_frame
from ..parallel import parallel_map
from ._gripper import ParallelJawGripper
from ._labels import label_grasps
from ._objects import load_object
from ._raycast import RayCaster
from ._robust import Perturbation, robust_quality
from ._sampler import sample_grasps

if TYPE_CHECKING:
    import pandas as pd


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


GRIPPER_KEY = "gripper"
"""The metadata key of the gripper's fields (the other keys are ``extra``'s)."""


def write_table(
    table: pd.DataFrame,
    path: str | Path,
    *,
    gripper: ParallelJawGripper | None = None,
    extra: Mapping[str, Any] | None = None,
) -> None:
    """Write a grasp table to Parquet (``.parquet``) or CSV (``.csv``), with the gripper.

    Both formats keep ``{"gripper": ..., **extra}`` as JSON metadata, which :func:`read_table`
    gives back (:func:`graspopt.io.write_frame`: Parquet's schema metadata, a CSV file's first
    line), and the columns read back with the same dtypes and numbers.

    Parameters
    ----------
    table : pandas.DataFrame
        The table, e.g. of :func:`label_grasps`: columns of numbers, booleans or text; its index
        is not written.
    path : str or pathlib.Path
        The file; its suffix, ``.parquet`` or ``.csv``, chooses the format.
    gripper : ParallelJawGripper, optional
        The gripper the table was made with, stored as its fields; default none.
    extra : mapping, optional
        More metadata, JSON data keyed by text (NumPy scalars and arrays are fine; NaN is not),
        e.g. ``{"seed": 0, "scale": 0.001}``; it may not use the key ``"gripper"``.

    Raises
    ------
    InvalidGraspError
        Before anything is written: if the suffix of ``path`` is not ``.parquet`` or ``.csv``,
        the file cannot be written (a missing folder, a folder, no permission), ``gripper`` is not
        a :class:`ParallelJawGripper`, ``extra`` is not a mapping of JSON data or names
        ``"gripper"``, or a column cannot be written; and if writing fails (a full disk).
    MissingDependencyError
        If pyarrow is not installed (for Parquet).
    """
    if gripper is not None and not isinstance(gripper, ParallelJawGripper):
        raise InvalidGraspError(
            f"gripper must be a ParallelJawGripper or None, got {type(gripper).__name__}"
        )
    if extra is not None and not isinstance(extra, Mapping):
        raise InvalidGraspError(
            f"extra must be a mapping of metadata names to values, got {type(extra).__name__}"
        )
    if extra and GRIPPER_KEY in extra:
        raise InvalidGraspError(
            "extra may not hold the key 'gripper': the gripper= argument is stored under it"
        )
    metadata = {GRIPPER_KEY: asdict(gripper) if gripper else None, **(extra or {})}
    write_frame(table, path, metadata)


def _stored_gripper(data: Any, path: str | Path) -> ParallelJawGripper | None:
    """The gripper a table's metadata holds (``None`` if none), each field checked."""
    if data is None:
        return None
    where = f"{path} metadata 'gripper'"
    names = [f.name for f in fields(ParallelJawGripper)]
    if not isinstance(data, dict):
        raise InvalidGraspError(
            f"{where}: a JSON object of the gripper's fields, got {bounded_repr(data)}"
        )
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise InvalidGraspError(
            f"{where}: unknown field(s) {', '.join(map(bounded_repr, unknown))}; "
            f"a gripper has {', '.join(names)}"
        )
    values = {k: real_number(v, f"{where} {k}", minimum=0.0) for k, v in data.items()}
    try:
        return ParallelJawGripper(**values)
    except GraspOptError as exc:
        raise InvalidGraspError(f"{where}: {exc}") from exc


def read_table(path: str | Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """A grasp table and its metadata (``{"gripper": ParallelJawGripper or None, ...}``).

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.parquet`` or ``.csv`` file, as :func:`write_table` writes them (a CSV file without
        metadata, written by another program, is read too: :func:`graspopt.io.read_frame`).

    Returns
    -------
    table : pandas.DataFrame
        The table.
    info : dict
        The metadata :func:`write_table` stored: ``"gripper"`` (a :class:`ParallelJawGripper`,
        or ``None`` if none was stored) and the ``extra`` entries. A file without metadata gives
        ``{"gripper": None}``.

    Raises
    ------
    InvalidGraspError
        If there is no file at ``path``, its suffix is not ``.parquet`` or ``.csv``, or it
        cannot be read (empty, binary or not UTF-8, broken Parquet, a header naming a column
        twice, a row of the wrong length, a cell not of its column's type, metadata that is not
        a JSON object or a gripper that is not one); the message names the file, and the column
        and row or the metadata key.
    MissingDependencyError
        If pyarrow is not installed (for Parquet).
    """
    table, metadata = read_frame(path)
    info: dict[str, Any] = {GRIPPER_KEY: None, **metadata}
    info[GRIPPER_KEY] = _stored_gripper(info[GRIPPER_KEY], path)
    return table, info
