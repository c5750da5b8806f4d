r"""Wrench-space figures: the paper's Figure 1 as small functions that compose.

Ferrari & Canny's Figure 1 shows, for a triangle held by three point contacts,

a. the grasp (:func:`plot_grasp`),
b. the primitive wrenches :math:`w_{ij}` in the 3-D wrench space (:func:`plot_primitive_wrenches`),
c. the set each contact can apply, :math:`W_i = \operatorname{conv}\{0, w_{i1}, \dots, w_{im}\}`
   (:func:`plot_contact_sets`),
d. :math:`W_{L_\infty} = W_1 \oplus \dots \oplus W_n` and
e. :math:`W_{L_1} = \operatorname{conv}(\{0\} \cup \{w_{ij}\})` (:func:`plot_wrench_set`),

to which graspopt adds the largest origin-centred ball inside each set, of radius :math:`Q`
(:func:`plot_ball`, :func:`plot_largest_ball`). :func:`figure1` lays the five panels out in one
figure.

A planar grasp has a 3-D wrench space :math:`(f_x, f_y, \sqrt\lambda\,\tau_z)`, drawn as it is. A
spatial grasp's wrench space is 6-D; every wrench-space function then takes ``part="force"``
(coordinates 0-2) or ``part="torque"`` (coordinates 3-5, the torque times :math:`\sqrt\lambda`) and
draws the **projection** of the set onto that 3-D subspace, with the **section** of the ball by the
subspace (a ball of the same radius :math:`Q`). The section of :math:`W` lies inside its
projection, so the drawn ball always lies inside the drawn set. :func:`plot_projections` draws both
parts side by side.

Projections are exact: the projection of a convex hull is the hull of the projected points, and the
projection of a Minkowski sum is the Minkowski sum of the projections.

The paper's Figure 2 (a gripper's jaws and contacts on a polygon) belongs to the planner;
:func:`plot_plan` forwards to :mod:`graspopt.planning.figure`.

matplotlib is imported inside the functions; every function takes an optional ``ax`` and returns
the axes it drew on, so panels compose freely.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from graspopt import examples, plot
>>> fig = plot.figure1(examples.paper_triangle())
>>> len(fig.axes)
5
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ..core.arrays import FloatArray
from ..core.forcesets import ForceSet, as_force_set
from ..core.grasp import Grasp
from ..core.wrench import primitive_wrenches
from ..errors import InvalidGraspError
from ..methods.hull import hull_points
from ..methods.result import QualityResult
from ..optional import optional_import

PARTS = ("force", "torque")
FLAT_RTOL = 1e-9
"""A point set whose smallest spread is below this fraction of its largest is drawn as flat."""
SET_ALPHA = 0.25
BALL_ALPHA = 0.35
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


def _pyplot() -> Any:
    """``matplotlib.pyplot``, or an error with the install hint."""
    return optional_import("matplotlib.pyplot", "graspopt.plot")


def _axes3d(ax: Any = None) -> Any:
    """``ax`` if given (it must be 3-D), else a new 3-D axes in a new figure."""
    if ax is None:
        return _pyplot().figure().add_subplot(projection="3d")
    if getattr(ax, "name", "") != "3d":
        raise InvalidGraspError("this plot needs 3-D axes: add_subplot(projection='3d')")
    return ax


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


def _labels(grasp: Grasp, part: str | None) -> tuple[str, str, str]:
    return PLANAR_LABELS if grasp.wrench_dim == 3 else PART_LABELS[str(part)]


def _decorate(ax: Any, grasp: Grasp, part: str | None, title: str | None) -> None:
    x, y, z = _labels(grasp, part)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_zlabel(z)
    if title is not None:
        ax.set_title(title)


def _equal_aspect(ax: Any, points: FloatArray) -> None:
    """Cubic limits around ``points`` (and the origin), so balls look round."""
    pts = np.vstack([points.reshape(-1, 3), np.zeros((1, 3))])
    centre = (pts.max(axis=0) + pts.min(axis=0)) / 2
    half = max(float(np.max(pts.max(axis=0) - pts.min(axis=0))) / 2, 1e-9) * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _polytope(ax: Any, points: FloatArray, color: str, alpha: float, label: str | None) -> Any:
    """Draw ``conv(points)`` in 3-D: its facets, or a flat polygon or a segment when degenerate.

    Returns the artist (a ``Poly3DCollection`` or a line), whose ``_graspopt_vertices`` attribute
    holds the hull's vertices.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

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
            artist = Poly3DCollection(
                [pts[s] for s in hull.simplices],
                facecolor=color,
                edgecolor=color,
                alpha=alpha,
                linewidths=0.3,
                label=label,
            )
            ax.add_collection3d(artist)
            artist._graspopt_vertices = pts[hull.vertices]
            return artist
    if rank == 2:
        flat = centred @ vt[:2].T
        order = ConvexHull(flat).vertices
        artist = Poly3DCollection(
            [pts[order]], facecolor=color, edgecolor=color, alpha=alpha, label=label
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
    polygon : array_like, shape (k, 2), optional
        Vertices of a planar object to outline.
    cone_length : float, optional
        Length of the drawn cone edges; default a quarter of the grasp's size.
    """
    plt = _pyplot()
    spatial = grasp.dim == 3
    if ax is None:
        fig = plt.figure()
        ax = fig.add_subplot(projection="3d") if spatial else fig.add_subplot()
    pts, centre = grasp.points, grasp.center
    size = float(np.max(np.linalg.norm(pts - centre, axis=1))) or 1.0
    length = 0.25 * size if cone_length is None else cone_length
    if polygon is not None:
        verts = np.asarray(polygon, dtype=float)
        if verts.ndim != 2 or verts.shape[1] != 2 or spatial:
            raise InvalidGraspError("polygon= needs (k, 2) vertices of a planar grasp's object")
        closed = np.vstack([verts, verts[:1]])
        ax.fill(closed[:, 0], closed[:, 1], color="0.9", edgecolor="0.3")
    k = min(grasp.local_dim, grasp.dim)  # force coordinates (a soft finger's torsion is not drawn)
    forces = np.einsum("ikm,ikd->imd", grasp.local_generators[:, :k, :], _frames(grasp)[:, :k, :])
    for i, (p, f) in enumerate(zip(pts, forces, strict=True)):
        edges = f / np.linalg.norm(f, axis=1, keepdims=True) * length
        for e in edges:
            ax.plot(*np.stack([p, p + e]).T, color=_color(i), lw=1)
        ax.plot(*np.stack([p, p + grasp.normals[i] * length]).T, color=_color(i), lw=1, ls=":")
        ax.scatter(*p, color=_color(i), zorder=3, label=f"contact {i + 1}")
    ax.scatter(*centre, color="k", marker="+", zorder=3, label="centre")
    if not spatial:
        ax.set_aspect("equal")
    if title is not None:
        ax.set_title(title)
    return ax


def _frames(grasp: Grasp) -> FloatArray:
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
        ax.scatter(*wi.T, color=_color(i), s=12)
    ax.scatter(0, 0, 0, color="k", s=10)
    _equal_aspect(ax, w)
    _decorate(ax, grasp, part, title)
    return ax


def plot_contact_sets(
    grasp: Grasp,
    ax: Any = None,
    *,
    part: str | None = None,
    title: str | None = "each contact's set $W_i$",
) -> Any:
    r"""Figure 1-c: each contact's set, :math:`W_i = \operatorname{conv}\{0, w_{i1}, \dots\}`."""
    ax = _axes3d(ax)
    w = wrench_coordinates(grasp, part)
    for i, wi in enumerate(w):
        _polytope(
            ax, np.vstack([np.zeros((1, 3)), wi]), _color(i), SET_ALPHA + 0.15, f"$W_{{{i + 1}}}$"
        )
    _equal_aspect(ax, w)
    _decorate(ax, grasp, part, title)
    return ax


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

    For a spatial grasp, its projection onto the force or torque part (``part=``).
    """
    ax = _axes3d(ax)
    force_set = as_force_set(norm)
    points = wrench_set_points(grasp, force_set, part)
    _polytope(ax, points, color, SET_ALPHA, f"$W_{{{_set_name(force_set)}}}$")
    _equal_aspect(ax, points)
    _decorate(ax, grasp, part, f"$W_{{{_set_name(force_set)}}}$" if title is None else title)
    return ax


def _set_name(force_set: ForceSet) -> str:
    return {"l1": "L_1", "linf": r"L_\infty"}.get(force_set.name, force_set.name)


def plot_ball(
    radius: float,
    ax: Any = None,
    *,
    color: str = "C3",
    alpha: float = BALL_ALPHA,
    resolution: int = 24,
) -> Any:
    """A ball of ``radius`` centred at the origin (the largest ball inside a wrench set).

    Returns the surface artist; its ``_graspopt_radius`` attribute is the radius drawn.
    """
    ax = _axes3d(ax)
    if not np.isfinite(radius) or radius < 0:
        raise InvalidGraspError(f"ball radius must be finite and >= 0, got {radius}")
    u, v = np.meshgrid(
        np.linspace(0, 2 * np.pi, resolution), np.linspace(0, np.pi, resolution // 2)
    )
    xyz = radius * np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])
    surface = ax.plot_surface(*xyz, color=color, alpha=alpha, linewidth=0)
    surface._graspopt_radius = float(radius)
    return surface


def plot_largest_ball(
    grasp: Grasp,
    norm: str | ForceSet = "linf",
    ax: Any = None,
    *,
    part: str | None = None,
    result: QualityResult | None = None,
    method: str | None = None,
    **options: Any,
) -> Any:
    r"""Figure 1-d/e with the ball: the wrench set, the largest origin-centred ball in it, and Q.

    Q is computed with :func:`graspopt.quality` (``method=`` and ``options``; its default method if
    not given) unless ``result`` is passed. For a planar grasp the point :math:`Q\,u^*` where the
    ball touches the set (``u*`` the result's ``worst_direction``) is marked. For a spatial grasp
    the ball's section by the drawn 3-D subspace is a ball of the same radius.
    """
    from ..methods.evaluation import quality

    ax = plot_wrench_set(grasp, norm, ax, part=part, title="")
    if result is None:
        kwargs = dict(options)
        if method is not None:
            kwargs["method"] = method
        result = quality(grasp, norm, **kwargs)
    plot_ball(result.value, ax)
    if grasp.wrench_dim == 3 and result.worst_direction is not None and result.value > 0:
        touch = result.value * np.asarray(result.worst_direction, dtype=float)
        ax.plot(*np.stack([np.zeros(3), touch]).T, color="k", lw=1)
        ax.scatter(*touch, color="k", s=12)
    name = _set_name(as_force_set(norm))
    suffix = "" if part is None else f" ({part} part)"
    ax.set_title(f"$W_{{{name}}}${suffix}: Q = {result.value:.4g}")
    return ax


# -- composed figures ---------------------------------------------------------------------------


def figure1(
    grasp: Grasp,
    *,
    polygon: Any = None,
    method: str | None = None,
    figsize: tuple[float, float] = (16, 3.6),
    **options: Any,
) -> Any:
    r"""The paper's Figure 1 for a planar grasp, in five panels.

    (a) grasp, (b) primitive wrenches, (c) each contact's set, (d) :math:`W_{L_\infty}` and
    (e) :math:`W_{L_1}`, each with its largest ball and Q.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from graspopt import examples
    >>> fig = figure1(examples.paper_triangle(), method="hull")
    >>> fig.axes[3].get_title()
    '(d) $W_{L_\\infty}$: Q = 0.1936'
    """
    if grasp.wrench_dim != 3:
        raise InvalidGraspError(
            "figure1 draws a planar grasp's 3-D wrench space; "
            "use plot_projections for a spatial grasp"
        )
    plt = _pyplot()
    fig = plt.figure(figsize=figsize)
    plot_grasp(grasp, fig.add_subplot(1, 5, 1), polygon=polygon, title="(a) grasp")
    plot_primitive_wrenches(
        grasp, fig.add_subplot(1, 5, 2, projection="3d"), title="(b) primitive wrenches"
    )
    plot_contact_sets(
        grasp, fig.add_subplot(1, 5, 3, projection="3d"), title="(c) contact sets $W_i$"
    )
    for k, (norm, tag) in enumerate((("linf", "(d)"), ("l1", "(e)"))):
        ax = plot_largest_ball(
            grasp, norm, fig.add_subplot(1, 5, 4 + k, projection="3d"), method=method, **options
        )
        ax.set_title(f"{tag} {ax.get_title()}")
    fig.tight_layout()
    return fig


def plot_projections(
    grasp: Grasp,
    norm: str | ForceSet = "l1",
    *,
    method: str | None = None,
    figsize: tuple[float, float] = (10, 4.5),
    **options: Any,
) -> Any:
    """A spatial grasp's wrench set projected on its force part and its torque part, with the
    ball's section (radius Q) in each.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from graspopt import examples
    >>> fig = plot_projections(examples.sphere_tetrahedron(), "l1", method="hull")
    >>> [ax.get_title().split(":")[0] for ax in fig.axes]
    ['$W_{L_1}$ (force part)', '$W_{L_1}$ (torque part)']
    """
    from ..methods.evaluation import quality

    if grasp.wrench_dim != 6:
        raise InvalidGraspError(
            "plot_projections is for spatial grasps; use figure1 for a planar one"
        )
    kwargs = dict(options)
    if method is not None:
        kwargs["method"] = method
    result = quality(grasp, norm, **kwargs)
    fig = _pyplot().figure(figsize=figsize)
    for k, part in enumerate(PARTS):
        plot_largest_ball(
            grasp, norm, fig.add_subplot(1, 2, k + 1, projection="3d"), part=part, result=result
        )
    fig.tight_layout()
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
