r"""Wrench-space figures: the paper's Figure 1 as small functions that compose.

Ferrari & Canny's Figure 1 shows, for a triangle held by three point contacts,

a. the grasp (:func:`plot_grasp`),
b. the primitive wrenches :math:`w_{ij}` in the 3-D wrench space (:func:`plot_primitive_wrenches`),
c. the set each contact can apply, :math:`W_i = \operatorname{conv}\{0, w_{i1}, \dots, w_{im}\}`
   (:func:`plot_contact_sets`),
d. :math:`W_{L_\infty} = W_1 \oplus \dots \oplus W_n` and
e. :math:`W_{L_1} = \operatorname{conv}(\{0\} \cup \{w_{ij}\})` (:func:`plot_wrench_set`),

to which graspopt adds the largest origin-centred ball inside each set, of radius :math:`Q`
(:func:`plot_ball`, :func:`plot_largest_ball`), the facet it touches and the point where it
touches, and

f. a close-up of (e): the set near its ball, seen along the touching facet
   (``plot_largest_ball(..., close_up=c)``), since a small Q makes a ball too small to see touch.

:func:`figure1` lays the six panels out in one figure with a legend below them.

A planar grasp has a 3-D wrench space :math:`(f_x, f_y, \sqrt\lambda\,\tau_z)`, drawn as it is. A
spatial grasp's wrench space is 6-D; every wrench-space function then takes ``part="force"``
(coordinates 0-2) or ``part="torque"`` (coordinates 3-5, the torque times :math:`\sqrt\lambda`) and
draws the **projection** of the set onto that 3-D subspace, with the **section** of the ball by the
subspace (a ball of the same radius :math:`Q`). The section of :math:`W` lies inside its
projection, so the drawn ball always lies inside the drawn set. :func:`plot_projections` draws both
parts side by side.

Projections are exact: the projection of a convex hull is the hull of the projected points, and the
projection of a Minkowski sum is the Minkowski sum of the projections.

The paper's Figure 2 (a gripper's jaws and contacts on a polygon) is
:func:`graspopt.plot._plans.plot_plan`.

matplotlib is imported inside the functions; every function takes an optional ``ax`` and returns
the axes it drew on, so panels compose freely: sets drawn on one axes widen its limits to hold
them all. Without ``ax`` a function draws a pyplot figure of its own at the width of a paper's
column (:mod:`graspopt.plot._style`), which a notebook displays.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from graspopt import examples, plot
>>> fig = plot.figure1(examples.paper_triangle())
>>> len(fig.axes)
6
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ..core._arrays import FloatArray
from ..core._forcesets import ForceSet, as_force_set
from ..core._grasp import Grasp
from ..core._wrench import primitive_wrenches
from ..errors import InvalidGraspError
from ..methods._hull import hull_points
from ..methods._result import QualityResult
from ._style import COLUMN_WIDTH, LEGEND_SIZE, TEXT_WIDTH, fit_panels, new_figure, paper_axes

PARTS = ("force", "torque")
FLAT_RTOL = 1e-9
"""A point set whose smallest spread is below this fraction of its largest is drawn as flat."""
COPLANAR_RTOL = 1e-7
"""Hull triangles whose planes agree to this fraction of the set's size are one facet."""
SET_ALPHA = 0.12
"""Opacity of a wrench set's faces: light, so the ball inside shows through."""
CONTACT_SET_ALPHA = 0.35
BALL_ALPHA = 0.9
BALL_COLOR = "C3"
FACET_COLOR = "#f1c40f"
"""The facet the ball touches."""
FACET_ALPHA = 0.2
FACET_EDGE = "#9a7d0a"
PANEL_SIZE = (COLUMN_WIDTH, 3.0)
"""Inches: a panel drawn on its own (column width)."""
CLOSE_UP = 2.5
"""Figure 1-f shows the set within this many times Q of the origin."""
MAX_CLOSE_UP_ELEVATION = 60.0
"""Degrees: the highest view a close-up may take."""
PANEL_ZOOM = 0.9
"""Zoom of a 3-D panel's box: large enough to use the axes, small enough to keep the labels in."""
PLANAR_LABELS = ("$f_x$", "$f_y$", r"$\sqrt{\lambda}\,\tau_z$")
PART_LABELS = {
    "force": ("$f_x$", "$f_y$", "$f_z$"),
    "torque": (
        r"$\sqrt{\lambda}\,\tau_x$",
        r"$\sqrt{\lambda}\,\tau_y$",
        r"$\sqrt{\lambda}\,\tau_z$",
    ),
}


# -- matplotlib, lazily -------------------------------------------------------------------------


def _axes3d(ax: Any = None) -> Any:
    """``ax`` if given (it must be 3-D), else a new 3-D axes in a new column-width figure."""
    if ax is None:
        return new_figure(PANEL_SIZE).add_subplot(projection="3d")
    if getattr(ax, "name", "") != "3d":
        raise InvalidGraspError("this plot needs 3-D axes: add_subplot(projection='3d')")
    return ax


def _fit_alone(ax: Any, bottom: float = 0.0) -> None:
    """Fit a panel that has its figure to itself, above ``bottom``.

    ``bottom`` is a figure fraction (a legend below the panel); see
    :func:`~graspopt.plot._style.fit_panels`.
    """
    from matplotlib.transforms import Bbox

    fit_panels(ax.figure, [(ax, Bbox.from_extents(0.0, bottom, 1.0, 1.0))])


def _color(k: int) -> str:
    return f"C{k % 10}"


# -- wrench-space data --------------------------------------------------------------------------


def wrench_coordinates(grasp: Grasp, part: str | None = None) -> FloatArray:
    """The primitive wrenches in the 3-D space that is drawn, shape (n, m, 3).

    Parameters
    ----------
    grasp : Grasp
    part : {None, "force", "torque"}
        ``None`` for a planar grasp (its wrench space is 3-D); ``"force"`` or ``"torque"`` to
        project a spatial grasp's 6-D wrenches.

    Examples
    --------
    >>> from graspopt import examples
    >>> wrench_coordinates(examples.sphere_tetrahedron(), "torque").shape
    (4, 8, 3)
    """
    w = primitive_wrenches(grasp)
    if grasp.wrench_dim == 3:
        if part is not None:
            raise InvalidGraspError(
                f"part={part!r}: a planar grasp's wrench space is already 3-D; leave part=None"
            )
        return w
    if part not in PARTS:
        raise InvalidGraspError(
            f"part={part!r}: a spatial grasp's 6-D wrench space is drawn as a projection; "
            "give part='force' or part='torque'"
        )
    return w[..., :3] if part == "force" else w[..., 3:]


def wrench_set_points(
    grasp: Grasp, norm: str | ForceSet = "l1", part: str | None = None
) -> FloatArray:
    r"""Points whose convex hull is the (projected) wrench set, shape (k, 3).

    :math:`\{0\} \cup \{w_{ij}\}` for L1; the pruned Minkowski sum of the
    :math:`\{0, b_i w_{i1}, \dots, b_i w_{im}\}` for L∞ and per-contact limits :math:`b_i`.
    """
    return hull_points(as_force_set(norm), wrench_coordinates(grasp, part))


def _axis_labels(grasp: Grasp, part: str | None) -> tuple[str, str, str]:
    return PLANAR_LABELS if grasp.wrench_dim == 3 else PART_LABELS[str(part)]


def _decorate(ax: Any, grasp: Grasp, part: str | None, title: str | None) -> None:
    x, y, z = _axis_labels(grasp, part)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_zlabel(z)
    ax.set_proj_type("ortho")  # parallel lines stay parallel; an edge-on facet is a line
    paper_axes(ax, title=title)


def _equal_aspect(ax: Any, points: FloatArray) -> None:
    """Cubic limits around everything drawn on ``ax`` so far (and the origin), so balls look round.

    The limits hold the union of ``points``, of what earlier graspopt calls drew on ``ax`` and of
    matplotlib's data limits, so a second set drawn on the same axes never clips the first.
    """
    pts = np.vstack([points.reshape(-1, 3), np.zeros((1, 3))])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    drawn = getattr(ax, "_graspopt_extent", None)
    if drawn is not None:
        lo, hi = np.minimum(lo, drawn[0]), np.maximum(hi, drawn[1])
    if ax.has_data():
        (x0, y0), (x1, y1) = ax.xy_dataLim.get_points()
        z0, z1 = ax.zz_dataLim.intervalx
        data = np.array([[x0, y0, z0], [x1, y1, z1]])
        if np.all(np.isfinite(data)):
            lo, hi = np.minimum(lo, data[0]), np.maximum(hi, data[1])
    ax._graspopt_extent = (lo, hi)
    centre = (hi + lo) / 2
    half = max(float(np.max(hi - lo)) / 2, 1e-9) * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=PANEL_ZOOM)


def _facets(hull: ConvexHull) -> tuple[list[FloatArray], FloatArray]:
    r"""The hull's facets as polygons, coplanar triangles merged, and their planes.

    Returns the polygons (vertices in order around each facet) and the planes, shape (f, 4):
    rows :math:`(n, b)` with :math:`n^\top x + b = 0` on the facet and :math:`n^\top x + b \le 0`
    inside.
    """
    pts = hull.points
    scale = max(float(np.max(np.ptp(pts, axis=0))), 1e-300)
    planes: list[FloatArray] = []
    members: list[list[int]] = []
    for k, eq in enumerate(hull.equations):
        for g, plane in enumerate(planes):
            if (
                np.all(np.abs(eq[:3] - plane[:3]) <= COPLANAR_RTOL)
                and abs(eq[3] - plane[3]) <= COPLANAR_RTOL * scale
            ):
                members[g].append(k)
                break
        else:
            planes.append(eq)
            members.append([k])
    polygons = []
    for simplices in members:
        corners = pts[np.unique(hull.simplices[simplices])]
        centred = corners - corners.mean(axis=0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        angles = np.arctan2(centred @ vt[1], centred @ vt[0])
        polygons.append(corners[np.argsort(angles)])
    return polygons, np.array(planes)


def _padded(polygons: list[FloatArray]) -> FloatArray:
    """Polygons as one (f, k, 3) array, each repeating its last vertex up to the longest's length.

    (matplotlib's 3-D autoscaling fails on polygons of different lengths; a repeated vertex draws
    the same polygon.)
    """
    longest = max(len(p) for p in polygons)
    return np.array([np.vstack([p, np.repeat(p[-1:], longest - len(p), axis=0)]) for p in polygons])


def _draw_polytope(ax: Any, points: FloatArray, color: str, alpha: float, label: str | None) -> Any:
    """Draw ``conv(points)`` in 3-D: its facets, or a flat polygon or a segment when degenerate.

    Returns the artist (a ``Poly3DCollection`` or a line), whose ``_graspopt_vertices`` attribute
    holds the hull's vertices; a full-dimensional hull's artist also has ``_graspopt_planes``
    (its facets' planes, see :func:`_facets`) and ``_graspopt_polygons``.
    """
    from matplotlib.colors import to_rgba
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    face, edge = to_rgba(color, alpha), to_rgba(color, min(1.0, 3 * alpha + 0.2))
    pts = np.unique(np.round(points, 12), axis=0)
    centred = pts - pts.mean(axis=0)
    rank, vt = 0, np.eye(3)
    if len(pts) > 1:
        _, sv, vt = np.linalg.svd(centred, full_matrices=False)
        rank = int(np.sum(sv > FLAT_RTOL * max(float(sv[0]), 1e-300)))
    artist: Any
    if rank == 3:
        try:
            hull = ConvexHull(pts)
        except QhullError:
            rank = 2
        else:
            polygons, planes = _facets(hull)
            artist = Poly3DCollection(
                _padded(polygons), facecolor=face, edgecolor=edge, linewidths=0.5, label=label
            )
            ax.add_collection3d(artist)
            artist._graspopt_vertices = pts[hull.vertices]
            artist._graspopt_planes = planes
            artist._graspopt_polygons = polygons
            return artist
    if rank == 2:
        flat = centred @ vt[:2].T
        order = ConvexHull(flat).vertices
        artist = Poly3DCollection(
            [pts[order]], facecolor=face, edgecolor=edge, linewidths=0.5, label=label
        )
        ax.add_collection3d(artist)
        artist._graspopt_vertices = pts[order]
        return artist
    ends = pts[[0, -1]] if rank == 1 else pts[:1]
    (artist,) = ax.plot(*ends.T, color=color, label=label)
    artist._graspopt_vertices = ends
    return artist


# -- Figure 1 panels ----------------------------------------------------------------------------


def plot_grasp(
    grasp: Grasp,
    ax: Any = None,
    *,
    polygon: Any = None,
    cone_length: float | None = None,
    title: str | None = "grasp",
) -> Any:
    """Figure 1-a: the object, the contacts, their friction cones and the reference point.

    Parameters
    ----------
    grasp : Grasp
        Planar (drawn in 2-D) or spatial (drawn in 3-D).
    ax : matplotlib axes, optional
        By default a new column-width pyplot figure.
    polygon : array_like, shape (k, 2), optional
        Vertices of a planar object to outline.
    cone_length : float, optional
        Length of the drawn cone edges; default a quarter of the grasp's size.
    """
    alone = ax is None
    spatial = grasp.dim == 3
    if ax is None:
        fig = new_figure(PANEL_SIZE)
        ax = fig.add_subplot(projection="3d") if spatial else fig.add_subplot()
    pts, centre = grasp.points, grasp.center
    size = float(np.max(np.linalg.norm(pts - centre, axis=1))) or 1.0
    length = 0.25 * size if cone_length is None else cone_length
    if polygon is not None:
        verts = np.asarray(polygon, dtype=float)
        if verts.ndim != 2 or verts.shape[1] != 2 or spatial:
            raise InvalidGraspError("polygon= needs (k, 2) vertices of a planar grasp's object")
        closed = np.vstack([verts, verts[:1]])
        ax.fill(closed[:, 0], closed[:, 1], color="0.9", edgecolor="0.3", linewidth=0.8)
    k = min(grasp.local_dim, grasp.dim)  # force coordinates (a soft finger's torsion is not drawn)
    forces = np.einsum(
        "ikm,ikd->imd", grasp.local_generators[:, :k, :], _contact_frames(grasp)[:, :k, :]
    )
    for i, (p, f) in enumerate(zip(pts, forces, strict=True)):
        edges = f / np.linalg.norm(f, axis=1, keepdims=True) * length
        for e in edges:
            ax.plot(*np.stack([p, p + e]).T, color=_color(i), lw=1)
        ax.plot(*np.stack([p, p + grasp.normals[i] * length]).T, color=_color(i), lw=1, ls=":")
        ax.scatter(*p, color=_color(i), s=16, zorder=3, label=f"contact {i + 1}")
    ax.scatter(*centre, color="k", marker="+", s=30, linewidths=0.8, zorder=3, label="centre")
    ax.set_xlabel("$x$")
    ax.set_ylabel("$y$")
    if spatial:
        ax.set_zlabel("$z$")
        drawn = [pts, centre[None, :], pts + grasp.normals * length, *(pts[:, None] + forces)]
        _equal_scales(ax, np.vstack([np.reshape(d, (-1, 3)) for d in drawn]))
    else:
        ax.set_aspect("equal")
    paper_axes(ax, title=title)
    if alone:
        legend = ax.figure.legend(
            handles=_legend_handles(grasp)[: grasp.n_contacts],
            loc="lower center",
            ncols=min(grasp.n_contacts, 4),
            fontsize=LEGEND_SIZE,
            frameon=False,
            handlelength=1.5,
        )
        ax.figure.draw_without_rendering()
        _fit_alone(
            ax, bottom=legend.get_window_extent().transformed(ax.figure.transFigure.inverted()).y1
        )
    return ax


def _equal_scales(ax: Any, points: FloatArray) -> None:
    """One scale on the three axes of a 3-D axes: a cube around ``points``, drawn as a cube."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.55 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _contact_frames(grasp: Grasp) -> FloatArray:
    """(n, d, d) local frames: row 0 the normal, then the tangents."""
    return np.concatenate([grasp.normals[:, None, :], grasp.tangents], axis=1)


def plot_primitive_wrenches(
    grasp: Grasp,
    ax: Any = None,
    *,
    part: str | None = None,
    title: str | None = "primitive wrenches",
) -> Any:
    """Figure 1-b: each primitive wrench :math:`w_{ij}` as a segment from the origin.

    One colour per contact.
    """
    alone = ax is None
    ax = _axes3d(ax)
    w = wrench_coordinates(grasp, part)
    for i, wi in enumerate(w):
        for j, wij in enumerate(wi):
            ax.plot(
                *np.stack([np.zeros(3), wij]).T,
                color=_color(i),
                lw=1.2,
                label=f"contact {i + 1}" if j == 0 else None,
            )
        ax.scatter(*wi.T, color=_color(i), s=10)
    ax.scatter(0, 0, 0, color="k", s=8)
    _equal_aspect(ax, w)
    _decorate(ax, grasp, part, title)
    if alone:
        _fit_alone(ax)
    return ax


def plot_contact_sets(
    grasp: Grasp,
    ax: Any = None,
    *,
    part: str | None = None,
    title: str | None = "each contact's set $W_i$",
) -> Any:
    r"""Figure 1-c: each contact's set, :math:`W_i = \operatorname{conv}\{0, w_{i1}, \dots\}`."""
    alone = ax is None
    ax = _axes3d(ax)
    w = wrench_coordinates(grasp, part)
    for i, wi in enumerate(w):
        _draw_polytope(
            ax, np.vstack([np.zeros((1, 3)), wi]), _color(i), CONTACT_SET_ALPHA, f"$W_{{{i + 1}}}$"
        )
    _equal_aspect(ax, w)
    _decorate(ax, grasp, part, title)
    if alone:
        _fit_alone(ax)
    return ax


def _draw_wrench_set(
    grasp: Grasp,
    force_set: ForceSet,
    ax: Any,
    part: str | None,
    color: str,
    title: str | None,
    clip: float | None = None,
) -> Any:
    """Draw the (projected) wrench set on ``ax``, cut to the cube ``[-clip, clip]^3`` if given.

    The result is its artist.
    """
    points = wrench_set_points(grasp, force_set, part)
    if clip is not None:
        points = _clipped(points, clip)
    artist = _draw_polytope(ax, points, color, SET_ALPHA, f"$W_{{{_set_name(force_set)}}}$")
    _equal_aspect(ax, points)
    _decorate(ax, grasp, part, f"$W_{{{_set_name(force_set)}}}$" if title is None else title)
    return artist


def _clipped(points: FloatArray, half: float) -> FloatArray:
    r"""Vertices of :math:`\operatorname{conv}(points) \cap [-h, h]^3`, or ``points``.

    The result is ``points`` if qhull cannot cut it (the origin must lie strictly inside the
    hull).
    """
    cube = np.hstack([np.vstack([np.eye(3), -np.eye(3)]), np.full((6, 1), -half)])
    try:
        planes = ConvexHull(points).equations
        cut = HalfspaceIntersection(np.vstack([planes, cube]), np.zeros(3)).intersections
    except QhullError:
        return points
    return np.asarray(cut, dtype=float)


def plot_wrench_set(
    grasp: Grasp,
    norm: str | ForceSet = "linf",
    ax: Any = None,
    *,
    part: str | None = None,
    color: str = "C0",
    title: str | None = None,
) -> Any:
    r"""Figure 1-d/e: the wrench set :math:`W_{L_\infty}` (``norm="linf"``) or :math:`W_{L_1}`.

    For a spatial grasp, its projection onto the force or torque part (``part=``). Sets drawn on
    the same axes compose: the limits grow to hold every one of them (the union of what is drawn).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from graspopt import examples
    >>> grasp = examples.paper_triangle()
    >>> ax = plot_wrench_set(grasp, "linf")
    >>> wide = ax.get_xlim()
    >>> ax = plot_wrench_set(grasp, "l1", ax, color="C1")  # the smaller set keeps the limits
    >>> ax.get_xlim() == wide
    True
    """
    alone = ax is None
    ax = _axes3d(ax)
    _draw_wrench_set(grasp, as_force_set(norm), ax, part, color, title)
    if alone:
        _fit_alone(ax)
    return ax


def _set_name(force_set: ForceSet) -> str:
    return {"l1": "L_1", "linf": r"L_\infty"}.get(force_set.name, force_set.name)


def plot_ball(
    radius: float,
    ax: Any = None,
    *,
    color: str = BALL_COLOR,
    alpha: float = BALL_ALPHA,
    resolution: int = 24,
) -> Any:
    """A ball of ``radius`` centred at the origin (the largest ball inside a wrench set).

    Drawn nearly opaque and shaded, so a small ball stays visible inside a light set. Returns the
    surface artist; its ``_graspopt_radius`` attribute is the radius drawn.
    """
    alone = ax is None
    ax = _axes3d(ax)
    if not np.isfinite(radius) or radius < 0:
        raise InvalidGraspError(f"ball radius must be finite and >= 0, got {radius}")
    u, v = np.meshgrid(
        np.linspace(0, 2 * np.pi, resolution), np.linspace(0, np.pi, resolution // 2)
    )
    xyz = radius * np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])
    surface = ax.plot_surface(*xyz, color=color, alpha=alpha, linewidth=0, shade=True)
    surface._graspopt_radius = float(radius)
    if alone:
        _fit_alone(ax)
    return surface


def _touching_facet(
    ax: Any, set_artist: Any, result: QualityResult, marker_size: float
) -> FloatArray | None:
    r"""Mark where the ball touches the set: the nearest facet, highlighted, and the point.

    The point is :math:`Q\,u^*` (``u*`` the result's ``worst_direction``; the foot of the nearest
    facet's normal when the result has none). The marker's ``_graspopt_touch`` attribute holds it
    and the facet artist's ``_graspopt_plane`` the facet's plane :math:`(n, b)`, which is returned
    (``None`` when nothing touches: Q = 0 or a flat set).
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    planes = getattr(set_artist, "_graspopt_planes", None)
    if planes is None or result.value <= 0:
        return None
    nearest = int(np.argmax(planes[:, 3]))  # the largest b = -distance: the nearest plane
    plane = planes[nearest]
    if result.worst_direction is not None:
        touch = result.value * np.asarray(result.worst_direction, dtype=float)
    else:
        touch = -plane[3] * plane[:3]
    from matplotlib.colors import to_rgba

    facet = Poly3DCollection(
        [set_artist._graspopt_polygons[nearest]],
        facecolor=to_rgba(FACET_COLOR, FACET_ALPHA),
        edgecolor=FACET_EDGE,
        linewidths=1.0,
        label="touching facet",
    )
    ax.add_collection3d(facet)
    facet._graspopt_plane = plane
    marker = ax.scatter(*touch, color="k", s=marker_size, depthshade=False, label="touching point")
    marker._graspopt_touch = touch
    return plane


def plot_largest_ball(
    grasp: Grasp,
    norm: str | ForceSet = "linf",
    ax: Any = None,
    *,
    part: str | None = None,
    result: QualityResult | None = None,
    method: str | None = None,
    close_up: float | None = None,
    **options: Any,
) -> Any:
    r"""Figure 1-d/e with the ball: the wrench set, the largest origin-centred ball in it, and Q.

    Q is computed with :func:`graspopt.quality` (``method=`` and ``options``; its default method if
    not given) unless ``result`` is passed. For a planar grasp the facet the ball touches is
    highlighted and the point :math:`Q\,u^*` where it touches is marked (``u*`` the result's
    ``worst_direction``). For a spatial grasp the ball's section by the drawn 3-D subspace is a
    ball of the same radius.

    ``close_up=c`` draws only :math:`W \cap [-cQ, cQ]^3`, the part of the set around the ball,
    seen along the touching facet (edge-on), so a ball that is small beside its set is seen to
    touch it; ignored when Q = 0.
    """
    alone = ax is None
    from ..methods._pipeline import quality

    ax = _axes3d(ax)
    force_set = as_force_set(norm)
    if result is None:
        kwargs = dict(options)
        if method is not None:
            kwargs["method"] = method
        result = quality(grasp, norm, **kwargs)
    clip = None
    if close_up is not None:
        if not np.isfinite(close_up) or close_up <= 1:
            raise InvalidGraspError(f"close_up must be a finite factor > 1, got {close_up}")
        clip = close_up * result.value if result.value > 0 else None
    set_artist = _draw_wrench_set(grasp, force_set, ax, part, "C0", "", clip=clip)
    plot_ball(result.value, ax, resolution=24 if clip is None else 40)
    plane = None
    if grasp.wrench_dim == 3:  # a dot that does not cover a small ball; larger in a close-up
        plane = _touching_facet(ax, set_artist, result, 2.0 if clip is None else 8.0)
    if clip is not None and plane is not None:
        _edge_on(ax, plane[:3])
    name = f"$W_{{{_set_name(force_set)}}}$"
    if part is None:
        title = f"{name}: Q = {result.value:.4g}"
    else:  # two lines: a projection's panel is narrow
        title = f"{name} ({part} part):\nQ = {result.value:.4g}"
    paper_axes(ax, title=title)
    if alone:
        _fit_alone(ax)
    return ax


def _edge_on(ax: Any, normal: FloatArray) -> None:
    r"""Turn the view so that the plane with ``normal`` is seen edge-on, the axes kept apart.

    Of the view directions :math:`e \perp n` looking down (elevation 0 to
    :data:`MAX_CLOSE_UP_ELEVATION`), the one whose least foreshortened coordinate axis is longest
    on screen, :math:`\max_e \min_i \sqrt{1 - e_i^2}`: no axis is seen end-on.
    """
    n = normal / np.linalg.norm(normal)
    u = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    angles = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    eyes = np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v
    elev = np.degrees(np.arcsin(np.clip(eyes[:, 2], -1, 1)))
    eyes = eyes[(elev >= 0) & (elev <= MAX_CLOSE_UP_ELEVATION)]
    if not len(eyes):  # a plane too steep to look down on edge-on: from the side
        eyes = np.array([u if abs(u[2]) < abs(v[2]) else v])
    spread = np.sqrt(np.clip(1 - eyes**2, 0, 1)).min(axis=1)
    eye = eyes[int(np.argmax(spread))]
    ax.view_init(
        elev=float(np.degrees(np.arcsin(np.clip(eye[2], -1, 1)))),
        azim=float(np.degrees(np.arctan2(eye[1], eye[0]))),
    )


# -- composed figures ---------------------------------------------------------------------------


def _legend_handles(grasp: Grasp) -> list[Any]:
    """Proxy artists for Figure 1's shared legend."""
    from matplotlib.colors import to_rgba
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    contacts = [
        Line2D([], [], color=_color(i), marker="o", markersize=3.5, lw=1, label=f"contact {i + 1}")
        for i in range(grasp.n_contacts)
    ]
    return [
        *contacts,
        Patch(facecolor=BALL_COLOR, alpha=BALL_ALPHA, label="largest ball (radius Q)"),
        Patch(
            facecolor=to_rgba(FACET_COLOR, FACET_ALPHA),
            edgecolor=FACET_EDGE,
            label="touching facet",
        ),
        Line2D([], [], color="k", marker="o", markersize=2.5, lw=0, label="touching point"),
    ]


def figure1(
    grasp: Grasp,
    *,
    polygon: Any = None,
    method: str | None = None,
    figsize: tuple[float, float] = (COLUMN_WIDTH, 6.4),
    **options: Any,
) -> Any:
    r"""The paper's Figure 1 for a planar grasp: five panels, a close-up and a legend.

    (a) grasp, (b) primitive wrenches, (c) each contact's set, (d) :math:`W_{L_\infty}` and
    (e) :math:`W_{L_1}`, each with its largest ball and Q, and (f) a close-up of (e) seen along
    the facet its ball touches (the :math:`L_1` ball is small beside its set). The default size
    is one column of a two-column paper (three rows of two panels); a figure wider than about
    5 in (e.g. ``figsize=(TEXT_WIDTH, 4.6)``, the full text width) puts them in two rows of
    three. The legend sits below the panels, outside every drawing.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from graspopt import examples
    >>> fig = figure1(examples.paper_triangle(), method="hull")
    >>> fig.axes[3].get_title()
    '(d) $W_{L_\\infty}$: Q = 0.1936'
    """
    from ..methods._pipeline import quality

    if grasp.wrench_dim != 3:
        raise InvalidGraspError(
            "figure1 draws a planar grasp's 3-D wrench space; "
            "use plot_projections for a spatial grasp"
        )
    wide = figsize[0] > 0.7 * TEXT_WIDTH
    ncols = 3 if wide else 2
    fig = new_figure(figsize)
    legend = fig.legend(
        handles=_legend_handles(grasp),
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncols=6 if wide else 3,
        fontsize=LEGEND_SIZE,
        frameon=False,
        handlelength=1.5,
        columnspacing=1.0,
    )
    fig.draw_without_rendering()
    bottom = legend.get_window_extent().transformed(fig.transFigure.inverted()).y1
    grid = fig.add_gridspec(6 // ncols, ncols, left=0, right=1, bottom=bottom, top=1)
    grid.update(wspace=0, hspace=0)
    slots = [grid[k // ncols, k % ncols] for k in range(6)]
    axes = [fig.add_subplot(slots[0])] + [
        fig.add_subplot(slot, projection="3d") for slot in slots[1:]
    ]
    plot_grasp(grasp, axes[0], polygon=polygon, title="(a) grasp")
    plot_primitive_wrenches(grasp, axes[1], title="(b) primitive wrenches")
    plot_contact_sets(grasp, axes[2], title="(c) contact sets $W_i$")
    kwargs = dict(options)
    if method is not None:
        kwargs["method"] = method
    results = {norm: quality(grasp, norm, **kwargs) for norm in ("linf", "l1")}
    for ax, (norm, tag) in zip(axes[3:5], (("linf", "(d)"), ("l1", "(e)")), strict=True):
        plot_largest_ball(grasp, norm, ax, result=results[norm])
        paper_axes(ax, title=f"{tag} {ax.get_title()}")
    plot_largest_ball(grasp, "l1", axes[5], result=results["l1"], close_up=CLOSE_UP)
    closer = "close-up of (e)" if results["l1"].value > 0 else "(e) again: Q = 0, no ball"
    paper_axes(axes[5], title=f"(f) {closer}")
    fit_panels(fig, list(zip(axes, slots, strict=True)))
    return fig


def plot_projections(
    grasp: Grasp,
    norm: str | ForceSet = "l1",
    *,
    method: str | None = None,
    figsize: tuple[float, float] = (COLUMN_WIDTH, 2.5),
    **options: Any,
) -> Any:
    """A spatial grasp's wrench set projected on its force part and its torque part.

    Each projection shows the ball's section (radius Q).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from graspopt import examples
    >>> fig = plot_projections(examples.sphere_tetrahedron(), "l1", method="hull")
    >>> [ax.get_title().split(":")[0] for ax in fig.axes]
    ['$W_{L_1}$ (force part)', '$W_{L_1}$ (torque part)']
    """
    from ..methods._pipeline import quality

    if grasp.wrench_dim != 6:
        raise InvalidGraspError(
            "plot_projections is for spatial grasps; use figure1 for a planar one"
        )
    kwargs = dict(options)
    if method is not None:
        kwargs["method"] = method
    result = quality(grasp, norm, **kwargs)
    fig = new_figure(figsize)
    grid = fig.add_gridspec(1, 2, left=0, right=1, bottom=0, top=1, wspace=0)
    cells = [(fig.add_subplot(grid[0, k], projection="3d"), grid[0, k]) for k in range(2)]
    for (ax, _), part in zip(cells, PARTS, strict=True):
        plot_largest_ball(grasp, norm, ax, part=part, result=result)
    fit_panels(fig, cells)
    return fig


__all__ = [
    "PARTS",
    "figure1",
    "plot_ball",
    "plot_contact_sets",
    "plot_grasp",
    "plot_largest_ball",
    "plot_primitive_wrenches",
    "plot_projections",
    "plot_wrench_set",
    "wrench_coordinates",
    "wrench_set_points",
]
