r"""Signed distance grids in SDFGen's text format (what Dex-Net's and graspnetAPI's ``SdfFile`` read).

The format, as SDFGen writes it and Dex-Net's ``SdfFile._read_3d`` reads it::

    nx ny nz                # the grid's dimensions
    ox oy oz                # the position of grid cell (0, 0, 0), in the mesh's units
    dx                      # the cell size
    value                   # nx * ny * nz lines, x varying fastest, then y, then z

Grid cell :math:`(i, j, k)` sits at :math:`o + \Delta x\,(i, j, k)`; values are signed distances
in the mesh's units, negative inside the object. A file may be gzip-compressed (``.sdf.gz``): it
is recognised by its first bytes, not by its name.
"""

from __future__ import annotations

import gzip
import io
import os
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core._arrays import FloatArray, numeric_array, real_number, whole_number
from ..errors import InvalidGeometryError, InvalidGraspError
from ._paths import check_writable, input_file, read_bytes

MAX_SDF_CELLS = 512**3
"""Largest grid read or written (cells)."""

MAX_SDF_BYTES = 4 * 2**30
"""Largest uncompressed SDF text read (bytes)."""

GZIP_MAGIC = b"\x1f\x8b"


@dataclass(frozen=True, eq=False)
class SdfGrid:
    """A signed distance grid: ``values[i, j, k]`` at ``origin + dx * (i, j, k)``.

    Attributes
    ----------
    values : ndarray, shape (nx, ny, nz)
        Signed distances (negative inside), in the units of ``origin`` and ``dx``.
    origin : ndarray, shape (3,)
        The position of cell (0, 0, 0).
    dx : float
        The cell size (positive).

    Raises
    ------
    InvalidGeometryError
        If the arrays do not have those shapes or are not finite, or ``dx`` is not positive.
    """

    values: FloatArray
    origin: FloatArray
    dx: float

    def __post_init__(self) -> None:
        values = numeric_array(self.values, "SDF values", max_size=MAX_SDF_CELLS)
        origin = numeric_array(self.origin, "SDF origin")
        if values.ndim != 3 or min(values.shape) < 2:
            raise InvalidGeometryError(
                f"SDF values must be a 3-D grid of at least 2 cells a side, got shape {values.shape}"
            )
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise InvalidGeometryError(f"SDF origin must be 3 finite numbers, got {origin!r}")
        try:
            dx = real_number(self.dx, "SDF cell size dx", positive=True)
        except InvalidGraspError as exc:
            raise InvalidGeometryError(str(exc)) from None
        if not np.all(np.isfinite(values)):
            raise InvalidGeometryError("SDF values must be finite")
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "dx", dx)

    @property
    def dims(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)``."""
        nx, ny, nz = self.values.shape
        return int(nx), int(ny), int(nz)


def _text_of(path: Path) -> str:
    data = read_bytes(path)
    if data.startswith(GZIP_MAGIC):
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(data)) as stream:
                data = stream.read(MAX_SDF_BYTES + 1)
        except (OSError, EOFError, zlib.error) as exc:
            raise InvalidGraspError(f"{path}: not a readable gzip file ({exc})") from None
        if len(data) > MAX_SDF_BYTES:
            raise InvalidGraspError(f"{path}: more than {MAX_SDF_BYTES:,} bytes uncompressed")
    try:
        return data.decode("ascii")
    except UnicodeDecodeError:
        raise InvalidGraspError(f"{path}: an SDF file is ASCII text; this one is not") from None


def _numbers(line: str, count: int, what: str, path: Path, kind: type) -> list[float]:
    parts = line.split()
    try:
        values = [kind(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != count:
        raise InvalidGraspError(f"{path}: {what} must be {count} number(s), got {line.strip()!r}")
    return values


def read_sdf(path: str | os.PathLike[str]) -> SdfGrid:
    """Read an SDFGen text file (optionally gzip-compressed).

    Raises
    ------
    InvalidGraspError
        If the file is missing, not text, or its header or values are not what the format says
        (the message names the file and the line).
    InvalidGeometryError
        If the grid read is not a usable grid (a non-positive cell size, values not finite).

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> grid = SdfGrid(np.arange(8.0).reshape(2, 2, 2) - 4, [0, 0, 0], 0.5)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "cube.sdf"
    >>> back = read_sdf(write_sdf(grid, path))
    >>> bool(np.array_equal(back.values, grid.values)), back.dx
    (True, 0.5)
    """
    p = input_file(path, "SDF file")
    text = _text_of(p)
    lines = text.split("\n", 3)
    if len(lines) < 4:
        raise InvalidGraspError(f"{p}: an SDF file has 3 header lines and the values")
    dims = [int(v) for v in _numbers(lines[0], 3, "the first line (nx ny nz)", p, int)]
    if min(dims) < 2 or int(np.prod(dims, dtype=np.float64)) > MAX_SDF_CELLS:
        raise InvalidGraspError(
            f"{p}: grid dimensions {dims} must each be at least 2 and hold at most "
            f"{MAX_SDF_CELLS:,} cells"
        )
    origin = _numbers(lines[1], 3, "the second line (the origin)", p, float)
    (dx,) = _numbers(lines[2], 1, "the third line (the cell size)", p, float)
    try:
        values = np.array(lines[3].split(), dtype=float)
    except ValueError:
        raise InvalidGraspError(f"{p}: the SDF values are not all numbers") from None
    count = int(np.prod(dims))
    if values.size != count:
        raise InvalidGraspError(
            f"{p}: {values.size:,} values, but the grid {dims[0]}x{dims[1]}x{dims[2]} has {count:,}"
        )
    try:
        return SdfGrid(values.reshape(dims, order="F"), np.array(origin), dx)
    except InvalidGeometryError as exc:
        raise InvalidGeometryError(f"{p}: {exc}") from None


def write_sdf(grid: SdfGrid, path: str | os.PathLike[str], *, digits: int = 6) -> Path:
    """Write ``grid`` as an SDFGen text file (gzip-compressed when the name ends in ``.gz``).

    Values are written with ``digits`` significant digits (SDFGen's default stream precision is
    6), the origin and cell size with 10.
    """
    if not isinstance(grid, SdfGrid):
        raise InvalidGraspError(f"grid must be an SdfGrid, got {type(grid).__name__}")
    digits = whole_number(digits, "digits", minimum=1, maximum=17)
    p = check_writable(path)
    nx, ny, nz = grid.dims
    header = (
        f"{nx} {ny} {nz}\n" + " ".join(f"{v:.10g}" for v in grid.origin) + f"\n{grid.dx:.10g}\n"
    )
    body = "\n".join(f"{v:.{digits}g}" for v in grid.values.reshape(-1, order="F"))
    data = (header + body + "\n").encode("ascii")
    if p.name.lower().endswith(".gz"):
        data = gzip.compress(data, mtime=0)
    try:
        p.write_bytes(data)
    except OSError as exc:
        raise InvalidGraspError(f"{p}: cannot be written ({exc.strerror or exc})") from None
    return p


__all__ = ["MAX_SDF_CELLS", "SdfGrid", "read_sdf", "write_sdf"]
