"""A matplotlib drawing of a plan (the paper's Figure 2).

It shows the polygon, the jaws at a grasp, contacts, cones.

matplotlib is imported inside :func:`plot_plan` only; without it the function raises
:class:`~graspopt.errors.MissingDependencyError` with the command that installs it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._optional import optional_import
from ..planning import _three_jaw as three_jaw
from ..planning import _two_jaw as two_jaw
from ..planning._grippers import TwoJawGripper
from ._figure_files import check_figure_path
from ._style import COLUMN_WIDTH, LABEL_SIZE, LEGEND_SIZE, new_figure, paper_axes

if TYPE_CHECKING:  # pragma: no cover
    from ..planning._model import Candidate
    from ..planning._planner import Plan

CONE_LENGTH = 0.35
"""Length of the drawn friction-cone edges, as a fraction of the object size ρ."""
FIGURE_SIZE = (COLUMN_WIDTH, 3.6)
"""Inches: a plan drawn on its own (one column of a two-column paper)."""
LEGEND_GAP = 4.0
"""Points between the x-axis label and the legend below it."""
SAVE_DPI = 200
SIDE_DECORATIONS = 0.55
OTHER_DECORATIONS = 1.35
"""Inches beside (y ticks and label) and above and below (title, x ticks and label, legend) the
drawing, to size a figure of its own."""
MIN_HEIGHT, MAX_HEIGHT = 2.2, 4.8


def plot_plan(
    plan: Plan, candidate: Candidate | None = None, ax: Any = None, path: str | Path | None = None
) -> Any:
    r"""Draw ``candidate`` (default the plan's best, else its first) of ``plan``.

    The figure shows the polygon as given (and its convex hull if that differs), the centroid, the
    jaws at the grasp's orientation, every contact point with its friction cone (the edges
    :math:`n \pm \mu t` drawn into the object) and, in the title, the kind, orientation and Q.
    Axes are labelled, sizes are a paper column's, and the legend sits below the axes, outside
    the drawing.

    Parameters
    ----------
    plan : Plan
    candidate : Candidate, optional
    ax : matplotlib Axes, optional
        Draw into it; by default a new column-width pyplot figure (a notebook shows it; no window
        opens under a non-interactive backend; ``plt.close(fig)`` releases it).
    path : str or Path, optional
        Save the figure there (format from the suffix).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import graspopt
    >>> fig = plot_plan(graspopt.plan([(0, 0), (2, 0), (1, 1.5)], method="hull"))
    >>> fig.axes[0].get_title().startswith("two-jaw")
    True
    """
    if path is not None:
        path = check_figure_path(path)  # (before any drawing: a bad path fails at once)
    alone = ax is None
    if ax is None:
        fig = new_figure(FIGURE_SIZE, layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    chosen = candidate or plan.best or (plan.candidates[0] if plan.candidates else None)
    obj = plan.object
    shell = np.asarray(obj.source.exterior.coords)
    ax.fill(shell[:, 0], shell[:, 1], color="#d9e6f2", edgecolor="#31597a", linewidth=1.0, zorder=1)
    hull = np.vstack([obj.vertices, obj.vertices[:1]])
    if obj.source.convex_hull.area > obj.source.area * (1 + 1e-9):
        ax.plot(
            hull[:, 0],
            hull[:, 1],
            "--",
            color="#31597a",
            linewidth=0.8,
            zorder=2,
            label="convex hull",
        )
    ax.plot(*obj.centroid, marker="+", color="k", markersize=8, zorder=5, label="centroid")
    title = f"{plan.gripper.name}, {plan.norm}: no candidate"
    if chosen is not None:
        _draw_jaws(ax, plan, chosen)
        _draw_contacts(ax, plan, chosen)
        status = "" if chosen.feasible else " (infeasible)"
        title = (
            f"{plan.gripper.name}, {plan.norm}: {chosen.kind} at {chosen.orientation_deg:.1f}°\n"
            f"Q = {chosen.value:.4g}{status}"
        )
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.08)
    ax.set_xlabel("$x$")
    ax.set_ylabel("$y$")
    paper_axes(ax, title=title)
    if alone:
        _fit_height(ax)
    _legend_below(ax)
    if path is not None:
        fig.savefig(path, dpi=SAVE_DPI, bbox_inches="tight")
    return fig


def _fit_height(ax: Any) -> None:
    """Make a figure of its own as tall as the drawing needs (a wide polygon, a short figure)."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    width = FIGURE_SIZE[0]
    drawing = (width - SIDE_DECORATIONS) * abs(y1 - y0) / max(abs(x1 - x0), 1e-300)
    height = min(max(drawing + OTHER_DECORATIONS, MIN_HEIGHT), MAX_HEIGHT)
    ax.figure.set_size_inches(width, height)


def _legend_below(ax: Any) -> Any:
    """The legend under the axes, below its x tick labels and x label (outside the drawing).

    Its offset is measured in a draw and fixed in points, so it stays put when a layout engine
    moves or resizes the axes.
    """
    transforms = optional_import("matplotlib.transforms", "graspopt.plot")
    fig = ax.figure
    fig.draw_without_rendering()
    below = (ax.get_window_extent().y0 - ax.xaxis.get_tightbbox().y0) / fig.dpi + LEGEND_GAP / 72
    handles, labels = ax.get_legend_handles_labels()
    anchor = ax.transAxes + transforms.ScaledTranslation(0, -below, fig.dpi_scale_trans)
    return ax.legend(
        handles,
        labels,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        bbox_transform=anchor,
        ncols=min(len(labels), 4),
        fontsize=LEGEND_SIZE,
        frameon=False,
        handlelength=1.6,
        columnspacing=1.2,
        borderaxespad=0.0,
    )


def _draw_jaws(ax: Any, plan: Plan, candidate: Candidate) -> None:
    rules = two_jaw if isinstance(plan.gripper, TwoJawGripper) else three_jaw
    lines = rules.jaw_lines(plan.object, plan.gripper, candidate.orientation)
    for k, seg in enumerate(lines):
        ax.plot(
            seg[:, 0],
            seg[:, 1],
            color="#555555",
            linewidth=4,
            solid_capstyle="butt",
            zorder=3,
            label="jaws" if k == 0 else None,
        )
        mid = seg.mean(axis=0)
        normal = candidate.contacts[k].normal
        where = mid - 0.2 * plan.object.rho * normal
        ax.annotate(str(k), where, fontsize=LABEL_SIZE, ha="center", va="center")
        ax.update_datalim([where])  # inside the limits, so the label is drawn


def _draw_contacts(ax: Any, plan: Plan, candidate: Candidate) -> None:
    mu = plan.gripper.mu
    length = CONE_LENGTH * plan.object.rho
    half = math.atan(mu)
    first = True
    for contact in candidate.contacts:
        n = contact.normal
        t = np.array([-n[1], n[0]])
        for p in contact.points:
            for side in (-1.0, 1.0):
                edge = math.cos(half) * n + side * math.sin(half) * t
                end = p + length * edge
                ax.plot(
                    [p[0], end[0]],
                    [p[1], end[1]],
                    color="#c0392b",
                    linewidth=1.0,
                    zorder=4,
                    label="friction cone" if first else None,
                )
                first = False
            wedge = np.array(
                [
                    p,
                    p + length * (math.cos(half) * n - math.sin(half) * t),
                    p + length * (math.cos(half) * n + math.sin(half) * t),
                ]
            )
            ax.fill(wedge[:, 0], wedge[:, 1], color="#e74c3c", alpha=0.18, zorder=4)
        ax.plot(
            contact.points[:, 0], contact.points[:, 1], "o", color="#c0392b", markersize=5, zorder=6
        )


__all__ = ["plot_plan"]
