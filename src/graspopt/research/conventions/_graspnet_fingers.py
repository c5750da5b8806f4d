r"""Dex-Net's ``close_fingers`` on an SDF, as GraspNet-1Billion's evaluator runs it, for many grasps.

Modelled from graspnetAPI's copy of Dex-Net (``grasping/grasp.py``: ``ParallelJawPtGrasp3D``'s
``close_fingers``, ``create_line_of_action``, ``find_contact``; ``meshpy/sdf.py``:
``find_zero_crossing_quadratic``; ``grasping/contacts.py``: ``Contact3D._compute_normal``), with
``check_approach`` off as GraspNet's ``get_config()`` sets it:

line of action
    jaw 1 starts at :math:`c - \tfrac W2 a` and moves along :math:`+a`, jaw 2 at
    :math:`c + \tfrac W2 a` along :math:`-a`, each over :math:`W/2` in
    :math:`\max(\lfloor W/\Delta x\rfloor, 3)` evenly spaced samples (``np.linspace``), in grid
    coordinates.
contact
    the first sample on the surface (:math:`|\text{sdf}| < \Delta x\sqrt2/2`) whose quadratic
    fit through it and its neighbours (the first three samples for the first, the last three for
    the last) has a zero crossing: the last real root of the fit in :math:`[0, 10]`, else the
    vertex of the parabola, if within one grid unit of the fit's first sample. The fit gives
    **no crossing when its curvature is below 1e-10**, so on a flat face (a linear SDF along the
    line) a finger passes through. A sample whose next one has a smaller :math:`|\text{sdf}|` is
    not a contact yet. The contact point need not be on the first surface the jaw meets, nor
    exactly on the surface: any sample within :math:`0.707\,\Delta x` may start it.
normal
    :meth:`~._dexnet_sdf.DexNetSdf.normals` at the contact, flipped to face against the jaw's
    motion; a contact off the surface there has none, and the jaw has then found no contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core._arrays import FloatArray
from ._dexnet_sdf import DexNetSdf

MIN_SAMPLES = 3
"""``create_line_of_action`` uses at least 3 samples."""

FLAT_CURVATURE = 1e-10
"""``find_zero_crossing_quadratic`` returns no crossing when the fit's :math:`|w_0|` is below this."""

ROOT_RANGE = 10.0
"""Roots of the fit are looked for in :math:`[0, 10]` (grid units from its first sample)."""

CROSSING_RANGE = 1.0
"""The crossing must lie within this many grid units of the fit's first sample (``eps``)."""


@dataclass(frozen=True, eq=False)
class FingerContacts:
    """What ``close_fingers`` found for ``n`` grasps (arrays over grasps, then jaws 1 and 2).

    Attributes
    ----------
    found : ndarray of bool, shape (n, 2)
        Whether each jaw found a contact with a normal.
    points : ndarray, shape (n, 2, 3)
        The contact points in object coordinates (``Contact3D.point``); NaN where the zero
        crossing search found none (a point is kept when only its normal is missing).
    normals : ndarray, shape (n, 2, 3)
        Dex-Net's outward normals (``Contact3D.normal``, against the jaw's motion); NaN where none.
    directions : ndarray, shape (n, 2, 3)
        Each jaw's closing direction (``Contact3D.in_direction``).
    samples : ndarray of int, shape (n, 2)
        The sample of the line of action where each contact was found, -1 where none.
    planar : ndarray of bool, shape (n, 2)
        Whether each normal's plane fit was determined (3 or more samples not on one line);
        where it was not, Dex-Net's normal is LAPACK's rounding noise, reproduced only roughly.
    """

    found: np.ndarray
    points: FloatArray
    normals: FloatArray
    directions: FloatArray
    samples: np.ndarray
    planar: np.ndarray

    @property
    def both(self) -> np.ndarray:
        """``close_fingers``'s ``contacts_found``: both jaws found a contact."""
        return np.asarray(self.found.all(axis=1))


def lines_of_action(
    sdf: DexNetSdf, centers: FloatArray, axes: FloatArray, widths: FloatArray
) -> tuple[FloatArray, np.ndarray]:
    """The samples of both jaws' lines of action in grid coordinates, padded with NaN.

    Returns the points, shape (2n, m, 3) (jaw 1 of every grasp, then jaw 2), and each line's
    number of samples, shape (2n,).
    """
    counts = np.maximum((sdf.inv_scale * widths).astype(np.int64), MIN_SAMPLES)
    half = widths / 2 - 0.0 / 2  # (create_line_of_action's width / 2 - min_width / 2)
    m = int(counts.max())
    index = np.arange(m)[None, :]
    steps = (half / (counts - 1))[:, None]
    t = np.where(index < counts[:, None], index * steps, np.nan)
    t[np.arange(len(t)), counts - 1] = half  # (linspace ends exactly at its stop)
    starts = np.concatenate([centers - half[:, None] * axes, centers + half[:, None] * axes])
    directions = np.concatenate([axes, -axes])
    t2 = np.concatenate([t, t])
    world = starts[:, None, :] + t2[:, :, None] * directions[:, None, :]
    return sdf.to_grid(world), np.concatenate([counts, counts])


def _roots_last_in_range(w: FloatArray) -> FloatArray:
    """The last real root in [0, 10] of each quadratic ``w`` (np.roots' order), NaN where none."""
    out = np.full(len(w), np.nan)
    trailing = w[:, 2] == 0  # np.roots strips the zero root and appends it last: 0 wins
    out[trailing] = 0.0
    regular = ~trailing & (w[:, 0] != 0) & np.all(np.isfinite(w), axis=1)
    if regular.any():
        a, b, c = w[regular].T
        companion = np.zeros((len(a), 2, 2))
        companion[:, 0, 0] = -b / a
        companion[:, 0, 1] = -c / a
        companion[:, 1, 0] = 1.0
        roots = np.linalg.eigvals(companion)
        chosen = np.full(len(a), np.nan)
        for j in range(2):
            r = roots[:, j]
            real = np.real(r)
            ok = (np.imag(r) == 0) & (real >= 0) & (real <= ROOT_RANGE)
            chosen = np.where(ok, real, chosen)
        out[regular] = chosen
    return out


def zero_crossings(points: FloatArray, values: FloatArray) -> FloatArray:
    """``find_zero_crossing_quadratic`` for many triples: points (k, 3, 3), values (k, 3).

    Returns the crossings in grid coordinates, shape (k, 3); NaN where the fit gives none.
    """
    x1, x2, x3 = points[:, 0], points[:, 1], points[:, 2]
    d = x2 - x1
    v = d / np.linalg.norm(d, axis=1)[:, None]
    axis = np.argmax(v != 0, axis=1)  # (the first non-zero component, as v[v != 0][0])
    rows = np.arange(len(v))
    vk = v[rows, axis]
    t2 = d[rows, axis] / vk
    t3 = (x3 - x1)[rows, axis] / vk
    design = np.zeros((len(v), 3, 3))
    design[:, 0, 2] = 1.0
    design[:, 1] = np.stack([t2 * t2, t2, np.ones_like(t2)], axis=1)
    design[:, 2] = np.stack([t3 * t3, t3, np.ones_like(t3)], axis=1)
    w = _solve(design, values)
    t = _roots_last_in_range(w)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = -w[:, 1] / (2 * w[:, 0])
    t = np.where(np.isnan(t), vertex, t)
    usable = (np.abs(w[:, 0]) >= FLAT_CURVATURE) & (t >= -CROSSING_RANGE) & (t <= CROSSING_RANGE)
    t = np.where(usable, t, 0.0)
    return np.where(usable[:, None], x1 + t[:, None] * v, np.nan)


def _solve(design: FloatArray, values: FloatArray) -> FloatArray:
    """``np.linalg.solve`` per triple; a singular one gives NaN (Dex-Net: no crossing)."""
    try:
        return np.asarray(np.linalg.solve(design, values[:, :, None])[:, :, 0])
    except np.linalg.LinAlgError:
        out = np.full(values.shape, np.nan)
        for k in range(len(values)):
            try:
                out[k] = np.linalg.solve(design[k], values[k])
            except np.linalg.LinAlgError:
                pass
        return out


def _first_contacts(
    sdf: DexNetSdf, grid: FloatArray, counts: np.ndarray
) -> tuple[FloatArray, np.ndarray]:
    """``find_contact``'s zero-crossing search on every line: crossings (L, 3) and sample index."""
    n_lines, m, _ = grid.shape
    valid = np.arange(m)[None, :] < counts[:, None]
    values = np.full((n_lines, m), np.inf)
    values[valid] = sdf.values(grid[valid])
    line, i = np.nonzero(sdf.on_surface(values) & valid)
    last = counts[line] - 1
    start = np.where(i == 0, 0, np.where(i == last, last - 2, i - 1))
    triple = start[:, None] + np.arange(3)[None, :]
    crossing = zero_crossings(grid[line[:, None], triple], values[line[:, None], triple])
    ahead = np.minimum(i + 1, m - 1)
    smaller_next = (i != last) & (np.abs(values[line, ahead]) < np.abs(values[line, i]))
    accepted = ~np.isnan(crossing[:, 0]) & ~smaller_next
    points = np.full((n_lines, 3), np.nan)
    index = np.full(n_lines, -1)
    line, i, crossing = line[accepted], i[accepted], crossing[accepted]
    first = np.unique(line, return_index=True)[1]  # (np.nonzero is ordered by line, then sample)
    points[line[first]] = crossing[first]
    index[line[first]] = i[first]
    return points, index


def close_fingers(
    sdf: DexNetSdf, centers: FloatArray, axes: FloatArray, widths: FloatArray
) -> FingerContacts:
    """Dex-Net's ``close_fingers`` (``check_approach=False``) for grasps ``(c, a, W)``.

    ``axes`` must be unit vectors and ``widths`` positive (the callers check them).
    """
    n = len(centers)
    grid, counts = lines_of_action(sdf, centers, axes, widths)
    crossings, index = _first_contacts(sdf, grid, counts)
    ends = grid[np.arange(2 * n), counts - 1] - grid[:, 0]
    direction_grid = ends / np.linalg.norm(ends, axis=1)[:, None]
    direction = np.asarray(direction_grid, dtype=np.float32).astype(float)
    crossed = index >= 0
    points = np.full((2 * n, 3), np.nan)
    points[crossed] = sdf.to_object(crossings[crossed])
    normals = np.full((2 * n, 3), np.nan)
    found = np.zeros(2 * n, dtype=bool)
    planar = np.zeros(2 * n, dtype=bool)
    if crossed.any():
        at = sdf.to_grid(points[crossed])
        normal, exists, planar[crossed] = sdf.normals(at)
        flip = np.einsum("ij,ij->i", direction[crossed], normal) > 0
        normal = np.where(flip[:, None], -normal, normal)
        normals[crossed] = np.asarray(normal, dtype=np.float32).astype(float)
        found[crossed] = exists
        normals[~found] = np.nan

    def per_grasp(a: np.ndarray) -> np.ndarray:
        return np.stack([a[:n], a[n:]], axis=1)

    return FingerContacts(
        found=per_grasp(found),
        points=per_grasp(points),
        normals=per_grasp(normals),
        directions=per_grasp(direction),
        samples=per_grasp(np.where(found | crossed, index, -1)),
        planar=per_grasp(planar),
    )


__all__ = [
    "CROSSING_RANGE",
    "FLAT_CURVATURE",
    "MIN_SAMPLES",
    "ROOT_RANGE",
    "FingerContacts",
    "close_fingers",
    "lines_of_action",
    "zero_crossings",
]
