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
    """What to do with one object (picklable, for process pools and Dask)."""

    mesh: str
    n: int
    gripper: ParallelJawGripper = field(default_factory=ParallelJawGripper)
    seed: int = 0
    scale: float = 1.0
    robust: Perturbation | None = None
    engine: str = "auto"


def run_job(job: LabelJob) -> pd.DataFrame:
    """Load, sample and label one object."""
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

    ``table.attrs`` holds ``seconds`` (wall time) and ``throughput`` (grasps per second).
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
    """Write a grasp table to Parquet (``.parquet``) or CSV (``.csv``), with the gripper."""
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
    """A grasp table and its metadata (``{"gripper": ParallelJawGripper or None, ...}``)."""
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
