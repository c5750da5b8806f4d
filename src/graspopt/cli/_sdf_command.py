"""``graspopt sdf``: a mesh's signed distance grid as an SDFGen file, in Dex-Net's layout.

GraspNet-1Billion's evaluator (and Dex-Net) read an object's SDF from an SDFGen text file; this
writes one for any mesh, so that GraspNet's scores can be computed on new objects (``graspopt
validate --convention graspnet``, :func:`graspopt.research.conventions.graspnet_scores`).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from ..errors import InvalidGraspError
from ..io._paths import check_writable
from ..mesh._sdf import SDF_BAND, SDF_DIMS, SDF_PADDING
from ._arguments import _checked, count_up_to, positive_number

SDF_SUFFIXES = (".sdf", ".sdf.gz")


def _sdf_file(text: str) -> str:
    if not text.lower().endswith(SDF_SUFFIXES):
        raise InvalidGraspError(f"{text}: an SDF file ends in .sdf or .sdf.gz")
    check_writable(text)
    return text


sdf_file = _checked(_sdf_file)
"""An output SDF file (.sdf, .sdf.gz) that can be written, in an existing folder."""


def run_sdf(args: argparse.Namespace) -> int:
    """Build the grid and write it."""
    from ..io import write_sdf
    from ..mesh._objects import load_object
    from ..mesh._sdf import signed_distance_grid

    start = time.perf_counter()
    obj = load_object(args.mesh, scale=args.scale or 1.0)
    grid = signed_distance_grid(obj, dims=args.dims, padding=args.padding, band=args.band)
    path = write_sdf(grid, args.out)
    inside = float((grid.values < 0).mean())
    print(
        f"{path}: {grid.dims[0]}x{grid.dims[1]}x{grid.dims[2]} cells, dx {grid.dx:.6g} m, "
        f"{inside:.1%} inside{'' if obj.watertight else ' (the mesh is open: signs by ray votes)'}, "
        f"{time.perf_counter() - start:.1f} s",
        file=sys.stderr,
    )
    return 0


def add_sdf_command(sub: Any) -> argparse.ArgumentParser:
    """Register ``graspopt sdf``."""
    p = sub.add_parser(
        "sdf",
        help="write a mesh's signed distance grid as an SDFGen file (Dex-Net's, GraspNet's)",
        description="Sample the mesh's signed distance (metres, negative inside) on Dex-Net's "
        f"grid: {SDF_DIMS} cells a side, {SDF_PADDING} cells of padding around the largest "
        "extent (dx = extent / 90), centred on the bounding box; exact within --band cells of "
        "the surface, the sign by a vote of rays along x, y and z. Written as SDFGen text "
        "(.sdf, or gzip-compressed .sdf.gz), which graspopt.io.read_sdf, Dex-Net and "
        "graspnetAPI read.",
        epilog="exit status: 0 when the file is written, 2 for bad usage, a mesh that cannot be "
        "read or an output that cannot be written.",
    )
    p.add_argument("mesh", help="an OBJ, STL, PLY or GLB file")
    p.add_argument("--out", type=sdf_file, required=True, metavar="FILE", help="the SDF file")
    p.add_argument(
        "--scale", type=positive_number, default=None, help="file units to metres (default 1)"
    )
    p.add_argument(
        "--dims", type=count_up_to(512, minimum=8), default=SDF_DIMS, help="cells a side"
    )
    p.add_argument(
        "--padding",
        type=count_up_to(255),
        default=SDF_PADDING,
        help="cells around the largest extent",
    )
    p.add_argument(
        "--band",
        type=count_up_to(10, minimum=2),
        default=SDF_BAND,
        help="cells from the surface with exact distances",
    )
    p.set_defaults(run=run_sdf)
    return p


__all__ = ["add_sdf_command", "run_sdf", "sdf_file"]
