"""Wrench-space figures: what is drawn is the wrench set, its ball and its Q."""

from __future__ import annotations

import itertools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from mpl_toolkits.mplot3d import proj3d
from scipy.spatial import ConvexHull

import graspopt
from graspopt import MissingDependencyError, examples, plot
from graspopt.plot._style import TEXT_WIDTH
from tolerances import CLOSED_FORM, EDGE_ON, FIGURE_GEOMETRY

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


def test_figure1_has_five_panels_and_a_close_up_with_q_values() -> None:
    grasp = examples.paper_triangle()
    fig = plot.figure1(grasp, polygon=[[0, 0], [4, 0], [1, 3]], method="hull")
    assert len(fig.axes) == 6
    for ax, norm in zip(fig.axes[3:], ("linf", "l1", "l1"), strict=True):
        q = graspopt.quality(grasp, norm, method="hull").value
        CLOSED_FORM.assert_close(drawn_radius(ax), q, f"ball radius of {norm}")
    for ax, norm in zip(fig.axes[3:5], ("linf", "l1"), strict=True):
        assert f"Q = {graspopt.quality(grasp, norm, method='hull').value:.4g}" in ax.get_title()
    assert fig.axes[5].get_title().startswith("(f) close-up of (e)")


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
    fig = plot.figure1(grasp, method="hull")
    assert "Q = 0" in fig.axes[5].get_title(), "no close-up of a ball that is not there"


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
    plan = graspopt.plan([(0, 0), (3, 0), (3, 1), (0, 1)], method="hull")
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(MissingDependencyError, match="pip install matplotlib"):
        plot.plot_plan(plan)


# -- figures fit for a paper ----------------------------------------------------------------------

TRIANGLE = [[0, 0], [4, 0], [1, 3]]
HEXAGON = [(0, 0), (3, 0), (4, 1.5), (3, 3), (0, 3), (-0.8, 1.5)]
EDGE_PX = 1.0
"""Pixels a bounding box may reach past the figure's edge (rounding of the text extents)."""


def _composed() -> Any:
    grasp = examples.paper_triangle()
    ax = plot.plot_wrench_set(grasp, "linf", color="C0")
    plot.plot_wrench_set(grasp, "l1", ax, color="C1")
    plot.plot_ball(graspopt.quality(grasp, "l1", method="hull").value, ax)
    return ax.figure


PAPER_FIGURES: dict[str, Callable[[], Any]] = {
    "figure1": lambda: plot.figure1(examples.paper_triangle(), polygon=TRIANGLE, method="hull"),
    "figure1-text-width": lambda: plot.figure1(
        examples.paper_triangle(), polygon=TRIANGLE, method="hull", figsize=(TEXT_WIDTH, 4.6)
    ),
    "projections": lambda: plot.plot_projections(
        examples.sphere_tetrahedron(edges=6), "l1", method="hull"
    ),
    "grasp": lambda: plot.plot_grasp(examples.paper_triangle(), polygon=TRIANGLE).figure,
    "primitive-wrenches": lambda: plot.plot_primitive_wrenches(examples.paper_triangle()).figure,
    "contact-sets": lambda: plot.plot_contact_sets(examples.paper_triangle()).figure,
    "largest-ball": lambda: (
        plot.plot_largest_ball(examples.paper_triangle(), "l1", method="hull").figure
    ),
    "close-up": lambda: (
        plot.plot_largest_ball(examples.paper_triangle(), "l1", method="hull", close_up=2.5).figure
    ),
    "composed": _composed,
    "plan-two-jaw": lambda: plot.plot_plan(graspopt.plan(HEXAGON, "two-jaw", method="hull")),
    "plan-three-jaw": lambda: plot.plot_plan(graspopt.plan(TRIANGLE, "three-jaw", method="hull")),
    "grasp-spatial": lambda: plot.plot_grasp(examples.sphere_tetrahedron()).figure,
    "mesh-grasps": lambda: _mesh_figure(),
}


def _mesh_figure() -> Any:
    """The figure ``graspopt label ... --plot`` draws, of a real scan (the bunny, in metres)."""
    pytest.importorskip("trimesh")
    pytest.importorskip("fcl")
    from graspopt import mesh

    bunny = mesh.load_object(Path(__file__).parents[1] / "examples" / "meshes" / "bunny.ply")
    gripper = mesh.ParallelJawGripper()
    found = mesh.sample_grasps(bunny, gripper, 12, seed=1)
    table = mesh.label_grasps(bunny, found.poses, gripper)
    return plot.plot_mesh_grasps(bunny, table, gripper, top=5).figure


@pytest.fixture(scope="module", params=sorted(PAPER_FIGURES))
def paper_figure(request: pytest.FixtureRequest) -> Any:
    """Each paper figure, built once for the tests below, drawn by each test."""
    return PAPER_FIGURES[request.param]()


def axes_of(ax: Any) -> list[Any]:
    """The axes' axes that carry a scale (a colour bar's long one only)."""
    bar = getattr(ax, "_colorbar", None)
    if bar is not None:
        return [ax.xaxis if bar.orientation == "horizontal" else ax.yaxis]
    return [ax.xaxis, ax.yaxis] + ([ax.zaxis] if ax.name == "3d" else [])


def drawn_tick_labels(axis: Any) -> list[Any]:
    """The labels of the ticks the axis drew (``get_ticklabels`` would move 3-D labels)."""
    lo, hi = sorted(axis.get_view_interval())
    slack = 1e-9 * max(abs(lo), abs(hi), 1.0)
    return [
        tick.label1
        for tick, loc in zip(axis.majorTicks, axis.get_majorticklocs(), strict=False)
        if lo - slack <= loc <= hi + slack and tick.label1.get_visible() and tick.label1.get_text()
    ]


PRINT_DPI = 300
"""Figures are checked as saved for print (text extents are not quite proportional to the dpi)."""


def drawn(fig: Any) -> Any:
    if not isinstance(fig.canvas, FigureCanvasAgg):  # closed by pyplot: draw it with Agg
        FigureCanvasAgg(fig)
    fig.set_dpi(PRINT_DPI)
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def test_tick_labels_do_not_overlap(paper_figure: Any) -> None:
    renderer = drawn(paper_figure)
    for ax in paper_figure.axes:
        texts = [axis.label for axis in axes_of(ax)]
        for axis in axes_of(ax):
            labels = drawn_tick_labels(axis)
            assert len(labels) >= 2, f"{ax.get_title()!r}: {axis.axis_name} has no scale"
            texts += labels
        boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in texts]
        for (a, box_a), (b, box_b) in itertools.combinations(boxes, 2):
            assert not box_a.overlaps(box_b), f"{ax.get_title()!r}: {a!r} overlaps {b!r}"


CORNER_GAP_PT = 4.0
"""Points kept between the labels of two axes (at a 3-D corner two axes' end labels would
otherwise read as one)."""


def test_labels_of_different_axes_keep_apart(paper_figure: Any) -> None:
    renderer = drawn(paper_figure)
    pad = CORNER_GAP_PT * paper_figure.dpi / 72 / 2
    for ax in paper_figure.axes:
        groups = [[axis.label, *drawn_tick_labels(axis)] for axis in axes_of(ax)]
        boxes = [
            [t.get_window_extent(renderer).padded(pad) for t in g if t.get_text()] for g in groups
        ]
        for (k, a), (j, b) in itertools.combinations(enumerate(boxes), 2):
            for box_a in a:
                for box_b in b:
                    assert not box_a.overlaps(box_b), f"{ax.get_title()!r}: axes {k} and {j} touch"


def test_every_axis_is_labelled(paper_figure: Any) -> None:
    for ax in paper_figure.axes:
        for axis in axes_of(ax):
            assert axis.label.get_text(), f"{ax.get_title()!r}: {axis.axis_name} has no label"
            assert axis.label.get_fontsize() >= 6, "too small to read at column width"


def test_everything_lies_inside_the_figure_and_off_the_other_panels(paper_figure: Any) -> None:
    renderer = drawn(paper_figure)
    page = paper_figure.bbox.padded(EDGE_PX)
    tight = [ax.get_tightbbox(renderer) for ax in paper_figure.axes]
    for ax, box in zip(paper_figure.axes, tight, strict=True):
        inside = page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1
        assert inside, f"{ax.get_title()!r} leaves the figure: {box} not in {page}"
    for (a, box_a), (b, _) in itertools.permutations(zip(paper_figure.axes, tight, strict=True), 2):
        assert not box_a.overlaps(b.get_window_extent(renderer)), (
            f"{a.get_title()!r} reaches into {b.get_title()!r}"
        )


def test_legends_lie_outside_every_drawing(paper_figure: Any) -> None:
    renderer = drawn(paper_figure)
    legends = [*paper_figure.legends, *(ax.get_legend() for ax in paper_figure.axes)]
    for legend in [leg for leg in legends if leg is not None]:
        box = legend.get_window_extent(renderer)
        for ax in paper_figure.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), "legend over a drawing"
            for axis in axes_of(ax):
                assert not box.overlaps(axis.get_tightbbox(renderer)), "legend over an axis"
            assert not box.overlaps(ax.title.get_window_extent(renderer)), "legend over a title"


def test_figure1_is_column_width_and_legible() -> None:
    fig = plot.figure1(examples.paper_triangle(), polygon=TRIANGLE, method="hull")
    width, _ = fig.get_size_inches()
    assert width <= 3.5
    texts = [t for ax in fig.axes for t in (ax.title, *(a.label for a in axes_of(ax)))]
    assert min(t.get_fontsize() for t in texts) >= 6


def test_plan_legend_keeps_off_the_jaws() -> None:
    fig = plot.plot_plan(graspopt.plan(HEXAGON, "two-jaw", method="hull"))
    renderer = drawn(fig)
    (ax,) = fig.axes
    legend = ax.get_legend().get_window_extent(renderer)
    jaws = [line for line in ax.get_lines() if line.get_linewidth() >= 4]
    assert len(jaws) == 2
    for jaw in jaws:
        assert not legend.overlaps(jaw.get_window_extent(renderer))
    assert legend.y1 < ax.xaxis.get_tightbbox(renderer).y0, "the legend sits below the x label"


def screen(ax: Any, point: np.ndarray) -> np.ndarray:
    """Pixel position of a 3-D point on ``ax`` (after a draw)."""
    x, y, _ = proj3d.proj_transform(*point, ax.get_proj())
    return np.asarray(ax.transData.transform((x, y)))


def eye_direction(ax: Any) -> np.ndarray:
    elev, azim = np.radians(ax.elev), np.radians(ax.azim)
    return np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])


def ball_pixels(ax: Any, radius: float) -> float:
    """On-screen radius of an origin-centred ball (orthographic view: any direction across it)."""
    eye = eye_direction(ax)
    across = np.cross(eye, [0.0, 0.0, 1.0])
    across /= np.linalg.norm(across)
    return float(np.linalg.norm(screen(ax, radius * across) - screen(ax, np.zeros(3))))


def touching(ax: Any) -> tuple[np.ndarray, np.ndarray]:
    (point,) = [a._graspopt_touch for a in ax.collections if hasattr(a, "_graspopt_touch")]
    (plane,) = [a._graspopt_plane for a in ax.collections if hasattr(a, "_graspopt_plane")]
    return np.asarray(point), np.asarray(plane)


@pytest.mark.parametrize("close_up", [None, 2.5])
@pytest.mark.parametrize("norm", ["l1", "linf"])
def test_ball_radius_is_q_and_it_touches_the_nearest_facet(norm: str, close_up: Any) -> None:
    grasp = examples.paper_triangle()
    result = graspopt.quality(grasp, norm, method="hull")
    ax = plot.plot_largest_ball(grasp, norm, result=result, close_up=close_up)
    q = result.value
    FIGURE_GEOMETRY.assert_close(drawn_radius(ax), q, "ball radius")
    (verts,) = drawn_sets(ax)
    planes = ConvexHull(verts).equations
    point, plane = touching(ax)
    FIGURE_GEOMETRY.assert_close(float(np.linalg.norm(point)), q, "touching point on the ball")
    slack = planes[:, :3] @ point + planes[:, 3]
    scale = float(np.abs(verts).max())
    assert slack.max() <= FIGURE_GEOMETRY.rtol * scale, "touching point outside the drawn set"
    assert abs(plane[:3] @ point + plane[3]) <= FIGURE_GEOMETRY.rtol * scale, "off its facet"
    FIGURE_GEOMETRY.assert_close(-float(plane[3]), q, "the marked facet is the nearest")
    if close_up is not None:
        assert abs(eye_direction(ax) @ plane[:3]) <= EDGE_ON, "the facet is seen edge-on"
        assert np.abs(verts).max() <= close_up * q * (1 + 1e-9), "only the set around the ball"


def test_ball_is_visible_beside_its_markers_and_large_in_the_close_up() -> None:
    grasp = examples.paper_triangle()
    fig = plot.figure1(grasp, polygon=TRIANGLE, method="hull")
    drawn(fig)
    for ax in fig.axes[3:]:
        (marker,) = [a for a in ax.collections if hasattr(a, "_graspopt_touch")]
        marker_px = np.sqrt(marker.get_sizes()[0]) / 2 * fig.dpi / 72
        assert ball_pixels(ax, drawn_radius(ax)) > 2 * marker_px, ax.get_title()
    close_up = fig.axes[5]
    width = close_up.get_window_extent().width
    assert ball_pixels(close_up, drawn_radius(close_up)) > 0.1 * width


@pytest.mark.parametrize(("first", "second"), [("linf", "l1"), ("l1", "linf")])
def test_composed_sets_are_never_clipped(first: str, second: str) -> None:
    grasp = examples.paper_triangle()
    ax = plot.plot_wrench_set(grasp, first, color="C0")
    plot.plot_wrench_set(grasp, second, ax, color="C1")
    plot.plot_ball(graspopt.quality(grasp, "l1", method="hull").value, ax)
    limits = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()])
    sets = drawn_sets(ax)
    assert len(sets) == 2
    for verts in sets:
        assert np.all(verts >= limits[:, 0]) and np.all(verts <= limits[:, 1])


def test_limits_hold_what_the_user_drew_first() -> None:
    ax = plt.figure().add_subplot(projection="3d")
    ax.plot([0.0, 3.0], [0.0, -4.0], [0.0, 5.0])
    plot.plot_wrench_set(examples.paper_triangle(), "l1", ax)
    assert ax.get_xlim()[1] >= 3.0 and ax.get_ylim()[0] <= -4.0 and ax.get_zlim()[1] >= 5.0


def test_figures_are_pyplot_figures_so_notebooks_show_them() -> None:
    plan = graspopt.plan(TRIANGLE, "three-jaw", method="hull")
    made = [
        plot.plot_plan(plan),
        plot.figure1(examples.paper_triangle(), method="hull"),
        plot.plot_grasp(examples.paper_triangle()).figure,
        plot.plot_projections(examples.sphere_tetrahedron(edges=6), "l1", method="hull"),
    ]
    for fig in made:
        assert plt.fignum_exists(fig.number)


def test_plot_plan_into_given_axes_returns_their_figure() -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(7, 3))
    plan = graspopt.plan(TRIANGLE, "three-jaw", method="hull")
    assert plot.plot_plan(plan, ax=right) is fig
    assert right.get_title().startswith("three-jaw") and not left.get_title()
    assert right.get_legend() is not None


def test_close_up_needs_a_factor_above_one() -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="close_up"):
        plot.plot_largest_ball(examples.paper_triangle(), "l1", method="hull", close_up=0.5)
