"""A matplotlib drawing of a plan: the polygon, the jaws at a grasp, contacts, cones.

matplotlib is imported inside :func:`plot_plan` only; without it the function raises
:class:`ImportError` with the command that installs it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..optional import optional_import
from ..planning import three_jaw, two_jaw
from ..planning.grippers import TwoJawGripper

if TYPE_CHECKING:  # pragma: no cover
    from ..planning.model import Candidate
    from ..planning.planner import Plan

CONE_LENGTH = 0.35
"""Length of the drawn friction-cone edges, as a fraction of the object size ρ."""


def _import_matplotlib() -> Any:
    return optional_import("matplotlib.figure", "graspopt.plot").Figure


def plot_plan(
    plan: Plan, candidate: Candidate | None = None, ax: Any = None, path: str | Path | None = None
) -> Any:
    """Draw ``candidate`` (default the plan's best, else its first) of ``plan``.

    The figure shows the polygon as given (and its convex hull if that differs), the centroid, the
    jaws at the grasp's orientation, every contact point with its friction cone (the edges
    :math:`n \\pm \\mu t` drawn into the object) and, in the title, the kind, orientation and Q.

    Parameters
    ----------
    plan : Plan
    candidate : Candidate, optional
    ax : matplotlib Axes, optional
        Draw into it; by default a new :class:`matplotlib.figure.Figure` (no pyplot, no window).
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
    figure_cls = _import_matplotlib()
    if ax is None:
        fig = figure_cls(figsize=(5.5, 5.0))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    chosen = candidate or plan.best or (plan.candidates[0] if plan.candidates else None)
    obj = plan.object
    shell = np.asarray(obj.source.exterior.coords)
    ax.fill(shell[:, 0], shell[:, 1], color="#d9e6f2", edgecolor="#31597a", linewidth=1.2, zorder=1)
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
    ax.plot(*obj.centroid, marker="+", color="k", markersize=10, zorder=5, label="centroid")
    title = f"{plan.gripper.name}, {plan.norm}: no candidate"
    if chosen is not None:
        _draw_jaws(ax, plan, chosen)
        _draw_contacts(ax, plan, chosen)
        status = "" if chosen.feasible else " (infeasible)"
        title = (
            f"{plan.gripper.name}, {plan.norm}: {chosen.kind} at {chosen.orientation_deg:.1f}°\n"
            f"Q = {chosen.value:.4g}{status}"
        )
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.12)
    ax.legend(loc="best", fontsize=7, framealpha=0.8)
    if path is not None:
        fig.savefig(path, dpi=120, bbox_inches="tight")
    return fig


def _draw_jaws(ax: Any, plan: Plan, candidate: Candidate) -> None:
    rules = two_jaw if isinstance(plan.gripper, TwoJawGripper) else three_jaw
    lines = rules.jaw_lines(plan.object, plan.gripper, candidate.orientation)
    for k, seg in enumerate(lines):
        ax.plot(
            seg[:, 0],
            seg[:, 1],
            color="#555555",
            linewidth=5,
            solid_capstyle="butt",
            zorder=3,
            label="jaws" if k == 0 else None,
        )
        mid = seg.mean(axis=0)
        normal = candidate.contacts[k].normal
        ax.annotate(
            str(k), mid - 0.2 * plan.object.rho * normal, fontsize=8, ha="center", va="center"
        )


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
