"""Wrench-space figures: what is drawn is the wrench set, its ball and its Q."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial import ConvexHull

import graspopt
from graspopt import MissingDependencyError, examples, plot
from tolerances import CLOSED_FORM

matplotlib.use("Agg")

BALL_SLACK = 1e-9
"""Allowed overlap (relative) when checking that the drawn ball lies inside the drawn set."""


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


def drawn_sets(ax: Any) -> list[np.ndarray]:
    artists = [*ax.collections, *ax.get_lines()]
    return [a._graspopt_vertices for a in artists if hasattr(a, "_graspopt_vertices")]


def drawn_radius(ax: Any) -> float:
    (radius,) = [a._graspopt_radius for a in ax.collections if hasattr(a, "_graspopt_radius")]
    return float(radius)


def facet_distances(vertices: np.ndarray) -> np.ndarray:
    """Signed distances of the origin to the facets of conv(vertices) (positive inside)."""
    return -ConvexHull(vertices).equations[:, -1]


def test_figure1_has_five_panels_with_q_values() -> None:
    grasp = examples.paper_triangle()
    fig = plot.figure1(grasp, polygon=[[0, 0], [4, 0], [1, 3]], method="hull")
    assert len(fig.axes) == 5
    for ax, norm in zip(fig.axes[3:], ("linf", "l1"), strict=True):
        q = graspopt.quality(grasp, norm, method="hull").value
        assert f"Q = {q:.4g}" in ax.get_title()
        CLOSED_FORM.assert_close(drawn_radius(ax), q, f"ball radius of {norm}")


def test_primitive_wrenches_are_drawn_from_the_origin() -> None:
    grasp = examples.paper_triangle()
    ax = plot.plot_primitive_wrenches(grasp)
    ends = np.array([np.array(line.get_data_3d())[:, 1] for line in ax.get_lines()])
    starts = np.array([np.array(line.get_data_3d())[:, 0] for line in ax.get_lines()])
    expected = graspopt.core.primitive_wrenches(grasp).reshape(-1, 3)
    np.testing.assert_allclose(starts, 0.0)
    np.testing.assert_allclose(ends, expected)


def test_contact_sets_are_one_per_contact_and_contain_their_wrenches() -> None:
    grasp = examples.paper_triangle()
    ax = plot.plot_contact_sets(grasp)
    sets = drawn_sets(ax)
    w = graspopt.core.primitive_wrenches(grasp)
    assert len(sets) == grasp.n_contacts
    for verts, wi in zip(sets, w, strict=True):  # planar: the triangle {0, w_i1, w_i2}
        expected = {tuple(np.round(v, 9)) for v in np.vstack([np.zeros(3), wi])}
        assert {tuple(np.round(v, 9)) for v in verts} == expected


@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_wrench_set_facets_match_the_hull_reference(norm: str) -> None:
    grasp = examples.paper_triangle()
    ax = plot.plot_largest_ball(grasp, norm, method="hull")
    (verts,) = drawn_sets(ax)
    q = graspopt.quality(grasp, norm, method="hull").value
    CLOSED_FORM.assert_close(float(facet_distances(verts).min()), q, f"nearest facet of {norm}")
    CLOSED_FORM.assert_close(drawn_radius(ax), q, "ball radius")


def test_linf_vertices_are_sums_of_one_point_per_contact() -> None:
    grasp = examples.paper_triangle()
    (verts,) = drawn_sets(plot.plot_wrench_set(grasp, "linf"))
    w = graspopt.core.primitive_wrenches(grasp)
    options = [np.vstack([np.zeros(3), wi]) for wi in w]
    sums = np.array([a + b + c for a in options[0] for b in options[1] for c in options[2]])
    for v in verts:
        assert np.min(np.linalg.norm(sums - v, axis=1)) < 1e-9


@pytest.mark.parametrize("norm", ["l1", "linf"])
@pytest.mark.parametrize("part", plot.PARTS)
def test_spatial_projection_contains_the_ball_section(norm: str, part: str) -> None:
    grasp = examples.sphere_tetrahedron(edges=6)
    result = graspopt.quality(grasp, norm)  # the exact method (the 6-D L∞ hull takes seconds)
    ax = plot.plot_largest_ball(grasp, norm, part=part, result=result)
    (verts,) = drawn_sets(ax)
    assert drawn_radius(ax) == result.value
    assert facet_distances(verts).min() >= result.value * (1 - BALL_SLACK)
    assert f"({part} part)" in ax.get_title()


def test_projection_of_the_force_part_is_the_projection_of_the_points() -> None:
    grasp = examples.sphere_tetrahedron(edges=6)
    points = plot.wrench_set_points(grasp, "l1", "force")
    w = graspopt.core.primitive_wrenches(grasp)[..., :3].reshape(-1, 3)
    assert points.shape == (w.shape[0] + 1, 3)
    np.testing.assert_allclose(points[1:], w)


def test_plot_projections_draws_force_and_torque() -> None:
    fig = plot.plot_projections(examples.sphere_tetrahedron(edges=6), "l1", method="hull")
    assert len(fig.axes) == 2
    assert "force part" in fig.axes[0].get_title()
    assert "torque part" in fig.axes[1].get_title()


def test_plot_grasp_planar_and_spatial() -> None:
    ax = plot.plot_grasp(examples.paper_triangle(), polygon=[[0, 0], [4, 0], [1, 3]])
    assert ax.name != "3d"
    ax3 = plot.plot_grasp(examples.sphere_tetrahedron())
    assert ax3.name == "3d"
    frictionless = examples.antipodal_pair().replace(contact="frictionless")
    plot.plot_grasp(frictionless)


def test_degenerate_grasp_draws_flat_sets_and_zero_ball() -> None:
    grasp = examples.antipodal_pair(mu=0.0)
    ax = plot.plot_largest_ball(grasp, "l1", method="hull")
    assert drawn_radius(ax) == 0.0
    (verts,) = drawn_sets(ax)
    assert np.linalg.matrix_rank(verts - verts.mean(axis=0), tol=1e-9) < 3


def test_wrong_part_and_wrong_dimension_are_clear_errors() -> None:
    planar, spatial = examples.paper_triangle(), examples.sphere_tetrahedron()
    with pytest.raises(graspopt.InvalidGraspError, match="already 3-D"):
        plot.plot_wrench_set(planar, "l1", part="force")
    with pytest.raises(graspopt.InvalidGraspError, match="part='force' or part='torque'"):
        plot.plot_wrench_set(spatial, "l1")
    with pytest.raises(graspopt.InvalidGraspError, match="plot_projections"):
        plot.figure1(spatial)
    with pytest.raises(graspopt.InvalidGraspError, match="figure1"):
        plot.plot_projections(planar)
    with pytest.raises(graspopt.InvalidGraspError, match="3-D axes"):
        plot.plot_primitive_wrenches(planar, plt.figure().add_subplot())
    with pytest.raises(graspopt.InvalidGraspError, match="radius"):
        plot.plot_ball(-1.0)


def test_missing_matplotlib_names_the_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(MissingDependencyError, match="pip install matplotlib"):
        plot.plot_primitive_wrenches(examples.paper_triangle())


def test_plot_plan_shows_the_best_grasp(tmp_path: Path) -> None:
    result = graspopt.plan([(0, 0), (4, 0), (1, 3)], "three-jaw", method="hull")
    fig = plot.plot_plan(result, path=tmp_path / "f.png")
    title = fig.axes[0].get_title()
    assert result.best is not None and result.best.kind in title
    assert f"Q = {result.best.value:.4g}" in title
    assert (tmp_path / "f.png").stat().st_size > 1000


def test_plot_plan_without_matplotlib_gives_an_install_hint(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(MissingDependencyError, match="pip install matplotlib"):
        plot.plot_plan(graspopt.plan([(0, 0), (3, 0), (3, 1), (0, 1)], method="hull"))
