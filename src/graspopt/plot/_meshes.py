"""A matplotlib drawing of a mesh with its best grasps drawn as jaws, coloured by quality.

matplotlib is imported inside :func:`plot_mesh_grasps` only.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._optional import optional_import
from ..mesh._gripper import ParallelJawGripper
from ..mesh._labels import poses_from_frame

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


def plot_mesh_grasps(
    obj: MeshObject,
    table: pd.DataFrame,
    gripper: ParallelJawGripper | None = None,
    *,
    by: str = "q1",
    top: int = 10,
    ax: Any = None,
    path: str | Path | None = None,
) -> Any:
    """Draw ``obj`` and its ``top`` grasps by ``by`` (a column of a label table) as jaws.

    Each grasp is drawn as a U — its two fingers at the closed width and the palm bar — coloured
    by ``by`` on a colour bar, with the contact points marked. Returns the 3-D axes; ``path``
    also saves the figure.
    """
    Figure = optional_import("matplotlib.figure", "graspopt.plot").Figure
    art3d = optional_import("mpl_toolkits.mplot3d.art3d", "graspopt.plot")
    colormaps = optional_import("matplotlib", "graspopt.plot").colormaps
    colors = optional_import("matplotlib.colors", "graspopt.plot")
    g = gripper or ParallelJawGripper()
    ranked = table[np.isfinite(table[by])].sort_values(by, ascending=False).head(top)
    if ax is None:
        fig = Figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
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
    for seg, v in zip(_jaw_segments(ranked, g), values, strict=True):
        ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=cmap(norm(v)), lw=2.2)
    if len(ranked):
        pts = ranked[[f"p{k}_{c}" for k in (1, 2) for c in "xyz"]].to_numpy(dtype=float)
        pts = pts.reshape(-1, 3)
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="k", s=6, depthshade=False)
    lo, hi = obj.vertices.min(axis=0), obj.vertices.max(axis=0)
    mid, span = 0.5 * (lo + hi), 0.6 * float(np.max(hi - lo)) + 0.5 * g.finger_length
    ax.set_xlim(mid[0] - span, mid[0] + span)
    ax.set_ylim(mid[1] - span, mid[1] + span)
    ax.set_zlim(mid[2] - span, mid[2] + span)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    mappable = optional_import("matplotlib.cm", "graspopt.plot").ScalarMappable(
        norm=norm, cmap=cmap
    )
    ax.figure.colorbar(mappable, ax=ax, shrink=0.7, label=by)
    ax.set_title(f"{obj.name}: the best {len(ranked)} of {len(table)} grasps by {by}")
    if path is not None:
        ax.figure.savefig(path, dpi=120, bbox_inches="tight")
    return ax
