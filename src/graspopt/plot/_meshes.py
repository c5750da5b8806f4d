"""A matplotlib drawing of a mesh with its best grasps drawn as jaws, coloured by quality.

matplotlib is imported when a figure is drawn.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._optional import optional_import
from ..errors import InvalidGraspError
from ..mesh._gripper import ParallelJawGripper
from ..mesh._labels import poses_from_frame
from ._figure_files import check_figure_path
from ._style import fit_panels, new_figure, paper_axes

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..mesh._objects import MeshObject

MAX_DRAWN_FACES = 20000
"""A mesh with more faces is drawn from an evenly strided subset of them (the figure only)."""


def _jaw_segments(table: pd.DataFrame, gripper: ParallelJawGripper) -> list[np.ndarray]:
    """Each grasp as a U: the two fingers (at the closed width) and the palm bar between them."""
    poses = poses_from_frame(table)
    frames = poses.frames()
    width = table["width"].to_numpy(dtype=float)
    half_l = 0.5 * gripper.finger_length
    out = []
    for c, R, w in zip(poses.centers, frames, width, strict=True):
        x, a = R[:, 0], R[:, 1]
        half = 0.5 * (w if np.isfinite(w) else gripper.max_opening)
        tip1, tip2 = c - half * a + half_l * x, c + half * a + half_l * x
        base1, base2 = c - half * a - half_l * x, c + half * a - half_l * x
        out.append(np.array([tip1, base1, base2, tip2]))
    return out


MESH_FIGURE_SIZE = (3.5, 3.6)
"""Inches: a column-width figure, the colour bar below the drawing."""
FRAME_MARGIN = 0.04
"""The drawing's frame: the object and the jaws drawn, and this fraction of their extent around."""


def plot_mesh_grasps(
    obj: MeshObject,
    table: pd.DataFrame,
    gripper: ParallelJawGripper | None = None,
    *,
    by: str = "q1",
    top: int = 10,
    ascending: bool | None = None,
    ax: Any = None,
    path: str | Path | None = None,
) -> Any:
    """Draw ``obj`` and its ``top`` grasps by ``by`` (a column of a label table) as jaws.

    Each grasp is drawn as a U — its two fingers at the closed width and the palm bar — coloured
    by ``by`` on a colour bar below the drawing, with the contact points marked; the frame holds
    the object and the jaws with equal scales on the three axes. The figure is drawn at a
    column's width with paper-sized text, its ticks thinned until no two labels touch
    (:func:`graspopt.plot._style.fit_panels`).

    Parameters
    ----------
    obj : MeshObject
    table : pandas.DataFrame
        A label table (:func:`graspopt.mesh.label_grasps`, or one read back by
        :func:`graspopt.mesh.read_table`).
    gripper : ParallelJawGripper, optional
        The gripper whose fingers are drawn (default: the default gripper).
    by : str
        The column the grasps are ranked and coloured by (``q1``, ``qinf``, ``robust_mean``,
        ``mu_star``, ...).
    top : int
        How many of the best grasps to draw.
    ascending : bool, optional
        Rank by increasing ``by`` (the best μ* is the lowest); default: increasing for the
        columns where lower is better (``mu_star`` and its bounds), decreasing otherwise.
    ax : matplotlib 3-D axes, optional
        Draw there instead of in a new figure.
    path : str or Path, optional
        Also save the figure there (300 dpi).

    Returns
    -------
    matplotlib.axes.Axes
        The 3-D axes drawn into.
    """
    art3d = optional_import("mpl_toolkits.mplot3d.art3d", "graspopt.plot")
    colormaps = optional_import("matplotlib", "graspopt.plot").colormaps
    colors = optional_import("matplotlib.colors", "graspopt.plot")
    if path is not None:
        path = check_figure_path(path)  # (before any drawing: a bad path fails at once)
    if by not in table.columns:
        raise InvalidGraspError(
            f"by={by!r} is not a column of the table; choose one of "
            f"{', '.join(c for c in table.columns if table[c].dtype.kind == 'f')}"
        )
    if ascending is None:
        ascending = by.startswith("mu_star")
    g = gripper or ParallelJawGripper()
    ranked = table[np.isfinite(table[by])].sort_values(by, ascending=ascending).head(top)
    own_figure = ax is None
    if ax is None:
        fig = new_figure(MESH_FIGURE_SIZE)
        ax = fig.add_axes((0.0, 0.22, 1.0, 0.72), projection="3d")
    step = max(1, int(np.ceil(obj.n_faces / MAX_DRAWN_FACES)))
    tris, normals = obj.triangles[::step], obj.face_normals[::step]
    light = np.array([0.4, -0.5, 0.75]) / np.linalg.norm([0.4, -0.5, 0.75])
    shade = 0.45 + 0.5 * np.clip(normals @ light, 0.0, 1.0)
    face_colors = np.column_stack(
        [shade * 0.85, shade * 0.85, shade * 0.9, np.full(len(shade), 0.5)]
    )
    ax.add_collection3d(art3d.Poly3DCollection(tris, facecolors=face_colors, edgecolor="none"))
    values = ranked[by].to_numpy(dtype=float)
    norm = colors.Normalize(
        vmin=float(values.min()) if len(values) else 0.0,
        vmax=float(values.max()) if len(values) else 1.0,
    )
    cmap = colormaps["viridis"]
    segments = _jaw_segments(ranked, g)
    for seg, v in zip(segments, values, strict=True):
        ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=cmap(norm(v)), lw=1.6)
    if len(ranked):
        pts = ranked[[f"p{k}_{c}" for k in (1, 2) for c in "xyz"]].to_numpy(dtype=float)
        pts = pts.reshape(-1, 3)
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="k", s=4, depthshade=False)
    _frame(ax, np.vstack([obj.vertices, *segments]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    paper_axes(ax, title=f"{obj.name}: the best {len(ranked)} of {len(table)} grasps by {by}")
    if own_figure:
        fig = ax.figure
        bar = fig.add_axes((0.2, 0.1, 0.6, 0.035))
        mappable = optional_import("matplotlib.cm", "graspopt.plot").ScalarMappable(
            norm=norm, cmap=cmap
        )
        fig.colorbar(mappable, cax=bar, orientation="horizontal", label=by)
        paper_axes(bar)
        bar.yaxis.set_major_locator(
            optional_import("matplotlib.ticker", "graspopt.plot").NullLocator()
        )
        transforms = optional_import("matplotlib.transforms", "graspopt.plot")
        fit_panels(fig, [(ax, transforms.Bbox.from_extents(0.0, 0.2, 1.0, 1.0))])
    if path is not None:
        ax.figure.savefig(path, dpi=300)
    return ax


def _frame(ax: Any, points: np.ndarray) -> None:
    """Equal scales on the three axes, framing ``points`` with :data:`FRAME_MARGIN` around."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo)) * (1 + 2 * FRAME_MARGIN)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=0.9)
