"""Figures: the paper's Figure 1 (wrench spaces and their largest balls) and Figure 2 (plans).

Every function takes an optional matplotlib ``ax`` and returns what it drew on, so panels compose;
matplotlib is imported inside the functions.
"""

from __future__ import annotations

from .meshes import plot_mesh_grasps
from .plans import plot_plan
from .wrench_space import (
    PARTS,
    figure1,
    plot_ball,
    plot_contact_sets,
    plot_grasp,
    plot_largest_ball,
    plot_primitive_wrenches,
    plot_projections,
    plot_wrench_set,
    wrench_coordinates,
    wrench_set_points,
)

__all__ = [
    "PARTS",
    "figure1",
    "plot_ball",
    "plot_contact_sets",
    "plot_grasp",
    "plot_largest_ball",
    "plot_mesh_grasps",
    "plot_plan",
    "plot_primitive_wrenches",
    "plot_projections",
    "plot_wrench_set",
    "wrench_coordinates",
    "wrench_set_points",
]
