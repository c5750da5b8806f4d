"""``graspopt label --format``: label the grasps of another dataset's file where they are.

``--format graspnet|acronym|dexnet|isaac`` reads the grasps from the dataset's own file (a
GraspNet ``GraspGroup`` ``.npy``, an ACRONYM HDF5 file, a Dex-Net grasps group, an
``isaac_grasp`` YAML file; frames as :mod:`graspopt.mesh._dataset_poses` converts them). The
labels go to graspopt's table (``--out`` ``.csv`` / ``.parquet``) or, for ACRONYM, into a copy of
its file (``--out`` ``.h5``): every dataset it had, plus one dataset per label column under
``grasps/qualities/graspopt/``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidGraspError
from ..io import check_output_path
from ..io._paths import check_writable
from ..mesh._dataset_poses import DATASET_FORMATS
from ._arguments import _checked

TABLE = "table"
"""``--format table``: a grasp table written by ``graspopt sample`` (the default)."""

HDF5_SUFFIXES = (".h5", ".hdf5")
QUALITIES = "grasps/qualities/graspopt"
"""Where the labels go in an ACRONYM file."""


def _label_output(text: str) -> str:
    if text.lower().endswith(HDF5_SUFFIXES):
        check_writable(text)
        return text
    if check_output_path(text) not in ("csv", "parquet"):
        raise InvalidGraspError(
            f"{text}: labels are written as .parquet or .csv (or .h5 for --format acronym)"
        )
    return text


label_output = _checked(_label_output)
"""The label output: a table (.parquet, .csv), or an ACRONYM file (.h5) for ``--format acronym``."""


def add_format_option(p: argparse.ArgumentParser) -> None:
    """Add ``--format`` to ``label``."""
    p.add_argument(
        "--format",
        choices=(TABLE, *DATASET_FORMATS),
        default=TABLE,
        help="the grasps file's format: a table of graspopt sample (default), a GraspNet "
        "GraspGroup .npy, an ACRONYM .h5 (its object/scale is the default --scale; --out .h5 "
        "writes a copy with the labels under grasps/qualities/graspopt/), a Dex-Net grasps "
        "group (.hdf5) or an isaac_grasp .yaml",
    )


def check_format_output(args: argparse.Namespace) -> None:
    """An ``.h5`` output needs ``--format acronym``."""
    if str(args.out).lower().endswith(HDF5_SUFFIXES) and args.format != "acronym":
        raise InvalidGraspError(
            f"--out {args.out}: an .h5 output is an ACRONYM file: it needs --format acronym"
        )


def read_format_grasps(args: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    """The poses of ``args.grasps`` in ``args.format``, and the metadata label uses."""
    from ..mesh._dataset_poses import read_dataset_poses

    poses, info = read_dataset_poses(args.format, args.grasps)
    metadata: dict[str, Any] = {"gripper": None, "source": info["source"]}
    if "scale" in info:
        metadata["scale"] = info["scale"]
    return poses, metadata


def write_acronym_labels(source: Any, table: Any, path: str | Path) -> Path:
    """A copy of the ACRONYM file ``source`` with the label columns under :data:`QUALITIES`."""
    from dataclasses import replace

    from ..io import write_acronym

    extra = dict(source.extra)
    for column in table.columns:
        values = table[column].to_numpy()
        if values.dtype.kind in "biuf":
            extra[f"{QUALITIES}/{column}"] = values
        else:
            extra[f"{QUALITIES}/{column}"] = np.array([str(v) for v in values], dtype=object)
    return write_acronym(replace(source, extra=extra), path)


__all__ = [
    "QUALITIES",
    "TABLE",
    "add_format_option",
    "check_format_output",
    "label_output",
    "read_format_grasps",
    "write_acronym_labels",
]
