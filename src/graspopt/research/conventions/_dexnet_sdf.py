r"""Dex-Net's signed distance field, as GraspNet-1Billion's evaluator reads it, vectorised.

Modelled from graspnetAPI's copy of Dex-Net's ``meshpy/sdf.py`` (``Sdf3D``, graspnet/graspnetAPI
``bd6783c``) and autolab_core 1.1.1's ``SimilarityTransform``; every rule below is theirs, with
its quirks, and each lookup is done for many points at once:

frames
    grid coordinates :math:`g` and object coordinates :math:`x` are related by
    :math:`x = \Delta x\, g + o`; both directions go through ``float32`` first (autolab_core's
    ``PointCloud`` is built from ``x.astype(np.float32)``), directions are only cast.
value
    inside the grid, trilinear interpolation of the 8 cells around the point clamped to
    :math:`[0, n - 1]`, a cell past the last one counting as 0; outside the grid
    (:math:`g < 0` or :math:`g \ge n` in any axis), the distance in metres to the nearest of
    1,000 surface cells drawn once with ``np.random.choice`` after ``np.random.seed(seed)`` when
    the SDF is loaded, plus that cell's value.
surface
    a point is on the surface when :math:`|\text{value}| < \Delta x\,\sqrt2/2` (the value in
    metres against a threshold in metres: "near misses" up to :math:`0.707\,\Delta x` count).
normal
    ``surface_normal``: the 26 points at distance 1.5 (grid units) in the directions of the
    3×3×3 stencil and the point itself; those on the surface are fitted with a plane (the
    singular vector of their centred coordinates with the smallest singular value). Samples
    repeat from point to point, so the normals take few distinct values.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ...core._arrays import FloatArray, whole_number
from ...errors import InvalidGraspError
from ...io._sdf_files import SdfGrid

SURFACE_SAMPLES = 1000
"""Surface cells Dex-Net's ``Sdf3D`` draws for lookups outside the grid."""

TIE_RTOL = 1e-9
"""Two surface cells this close in distance to a point past the grid are a tie, settled as
``np.argmin`` settles it (the first in the sample)."""

NORMAL_RADIUS = 1.5
"""``surface_normal``'s ``delta``: the radius of its stencil, in grid cells."""


def _stencil() -> FloatArray:
    """The 27 offsets of ``surface_normal`` in its loop order (dx outermost, dz innermost)."""
    steps = []
    dx = -NORMAL_RADIUS
    while dx <= NORMAL_RADIUS:  # (Dex-Net's own float loop: -1.5, 0.0, 1.5)
        dy = -NORMAL_RADIUS
        while dy <= NORMAL_RADIUS:
            dz = -NORMAL_RADIUS
            while dz <= NORMAL_RADIUS:
                d = np.array([dx, dy, dz])
                if dx != 0 or dy != 0 or dz != 0:
                    d = NORMAL_RADIUS * d / np.linalg.norm(d)
                steps.append(d)
                dz += NORMAL_RADIUS
            dy += NORMAL_RADIUS
        dx += NORMAL_RADIUS
    return np.array(steps)


STENCIL = _stencil()
"""``surface_normal``'s sample offsets, shape (27, 3)."""

_CORNERS = np.array(
    [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1]]
)
"""The 8 interpolation corners in ``Sdf3D``'s order (its ``min_coords_*`` / ``max_coords_*``)."""


@dataclass(frozen=True, eq=False)
class DexNetSdf:
    """An SDF grid with Dex-Net's lookups (see the module docstring).

    Parameters
    ----------
    grid : SdfGrid
        The grid as read from the SDFGen file.
    seed : int, optional
        The seed of ``np.random.seed`` set before Dex-Net loaded the SDF: it fixes the 1,000
        surface cells used outside the grid (the development tables record it in
        ``sdf.np_random_seed``). GraspNet's own runs leave numpy's global state as it is, so
        their lookups past the grid are not reproducible; ``None`` takes 0, so that graspopt's
        answer is.
    """

    grid: SdfGrid
    seed: int | None = None
    data: FloatArray = field(init=False, repr=False)
    dims: np.ndarray = field(init=False, repr=False)
    threshold: float = field(init=False)
    inv_scale: float = field(init=False, repr=False)
    inv_trans: FloatArray = field(init=False, repr=False)
    surface_sample: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.grid, SdfGrid):
            raise InvalidGraspError(f"grid must be an SdfGrid, got {type(self.grid).__name__}")
        data = np.ascontiguousarray(self.grid.values, dtype=float)
        res = self.grid.dx
        threshold = res * np.sqrt(2) / 2
        surface = np.argwhere(np.abs(data) < threshold)
        if len(surface) == 0:
            raise InvalidGraspError(
                "the SDF has no cell within dx*sqrt(2)/2 of the surface: Dex-Net cannot use it"
            )
        seed = (
            0
            if self.seed is None
            else whole_number(self.seed, "seed", minimum=0, maximum=2**32 - 1)
        )
        rng = np.random.RandomState(seed)
        inv_scale = 1.0 / res
        set_ = object.__setattr__
        set_(self, "data", data)
        set_(self, "dims", np.array(data.shape))
        set_(self, "threshold", float(threshold))
        set_(self, "inv_scale", inv_scale)
        set_(self, "inv_trans", -inv_scale * self.grid.origin)
        set_(self, "surface_sample", surface[rng.choice(len(surface), SURFACE_SAMPLES)])

    @property
    def dx(self) -> float:
        return self.grid.dx

    def to_grid(self, points: Any) -> FloatArray:
        """Object coordinates to grid coordinates (through ``float32``, as autolab_core does)."""
        x = np.asarray(points, dtype=np.float32).astype(float)
        return self.inv_scale * x + self.inv_trans

    def to_object(self, coords: Any) -> FloatArray:
        """Grid coordinates to object coordinates (through ``float32``)."""
        g = np.asarray(coords, dtype=np.float32).astype(float)
        return self.grid.dx * g + self.grid.origin

    def values(self, coords: FloatArray) -> FloatArray:
        """``Sdf3D.__getitem__`` at grid coordinates ``coords`` (..., 3)."""
        coords = np.asarray(coords, dtype=float)
        flat = coords.reshape(-1, 3)
        out = np.empty(len(flat))
        outside = np.any(flat < 0, axis=1) | np.any(flat >= self.dims, axis=1)
        inside = ~outside
        if inside.any():
            out[inside] = self._interpolate(flat[inside])
        if outside.any():
            out[outside] = self._outside(flat[outside])
        return out.reshape(coords.shape[:-1])

    def _interpolate(self, coords: FloatArray) -> FloatArray:
        clamped = np.clip(coords, 0, self.dims - 1)
        low = np.floor(clamped).astype(np.int64)
        flat = self.data.reshape(-1)
        strides = np.array([self.dims[1] * self.dims[2], self.dims[2], 1])
        total = np.zeros(len(coords))
        for corner in _CORNERS:
            p = low + corner
            valid = np.all(p < self.dims, axis=1)
            v = flat[np.where(valid, p @ strides, 0)]
            v[~valid] = 0.0
            w = -np.abs(p - clamped) + 1
            total = total + (w[:, 0] * w[:, 1]) * w[:, 2] * v
        return total

    def _outside(self, coords: FloatArray) -> FloatArray:
        """Lookups past the grid: the nearest of the surface sample (its first on a tie)."""
        distance, index = self._surface_tree.query(coords, k=2)
        nearest = index[:, 0]
        tied = distance[:, 1] - distance[:, 0] <= TIE_RTOL * np.maximum(distance[:, 1], 1.0)
        for k in np.flatnonzero(tied):  # (np.argmin's choice among equally near cells)
            gaps = np.linalg.norm(self.surface_sample - coords[k], axis=-1)
            nearest[k] = np.argmin(gaps)
        cells = self.surface_sample[nearest]
        gap = self.to_object(cells) - self.to_object(coords)
        value = self.data[cells[:, 0], cells[:, 1], cells[:, 2]]
        return np.asarray(np.linalg.norm(gap, axis=-1) + value)

    @cached_property
    def _surface_tree(self) -> Any:
        from scipy.spatial import cKDTree

        return cKDTree(self.surface_sample.astype(float))

    def on_surface(self, values: FloatArray) -> np.ndarray:
        """Dex-Net's ``on_surface`` test on looked-up values."""
        return np.asarray(np.abs(values) < self.threshold)

    def normals(self, coords: FloatArray) -> tuple[FloatArray, np.ndarray, np.ndarray]:
        """``surface_normal`` at grid points ``coords`` (n, 3).

        Returns the unit normals, which exist (a point off the surface has none), and whether
        the plane fit was determined (at least 3 samples, not on one line). The sign is arbitrary
        (Dex-Net's callers orient it). An undetermined fit is asked of the same SVD as Dex-Net's,
        but its answer is LAPACK's rounding noise and may differ from Dex-Net's run.
        """
        coords = np.asarray(coords, dtype=float).reshape(-1, 3)
        n = len(coords)
        samples = coords[:, None, :] + STENCIL[None, :, :]
        values = self.values(samples)
        keep = self.on_surface(values)
        exists = keep[:, 13]  # (the centre: offset (0, 0, 0))
        normals = np.full((n, 3), np.nan)
        counts = keep.sum(axis=1)
        mean = np.einsum("nk,nkj->nj", keep, samples) / np.maximum(counts, 1)[:, None]
        centred = np.where(keep[:, :, None], samples - mean[:, None, :], 0.0)
        scatter = np.einsum("nki,nkj->nij", centred, centred)
        eigenvalues, vectors = np.linalg.eigh(scatter)
        normals[:] = vectors[:, :, 0]
        # a plane is not defined by fewer than 3 points or by collinear ones: Dex-Net's SVD then
        # returns whatever LAPACK's basis of the null space is; ask the same SVD for it
        spread = eigenvalues[:, 2]
        flat = (counts < 3) | (eigenvalues[:, 1] <= 1e-12 * np.maximum(spread, 1e-300))
        for k in np.flatnonzero(flat & exists):
            order = np.argsort(values[k][keep[k]], kind="stable")
            x = samples[k][keep[k]][order]
            u, _, _ = np.linalg.svd((x - x.mean(axis=0)).T)
            normals[k] = u[:, 2]
        normals[~exists] = np.nan
        return normals, exists, exists & ~flat


__all__ = ["NORMAL_RADIUS", "STENCIL", "SURFACE_SAMPLES", "TIE_RTOL", "DexNetSdf"]
