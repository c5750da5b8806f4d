"""Sizes and ticks for figures that go into a paper at column width.

A two-column paper's column is about 3.5 in wide and its text about 7.2 in; a figure is legible
there when it is drawn at that size with 7-9 pt text, not drawn large and shrunk. Every figure
function of :mod:`graspopt.plot` draws at these sizes, sets its fonts explicitly on the axes (so a
figure looks the same whatever the rcParams were when it is drawn) and keeps few enough ticks that
their labels cannot overlap.

Figures are created through :mod:`matplotlib.pyplot`, so a notebook shows them when the cell runs
(``plt.show()`` or the inline backend) and ``plt.close(fig)`` releases them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .._optional import optional_import

COLUMN_WIDTH = 3.5
"""Inches: one column of a two-column paper (IEEE 3.5 in, ACM 3.33 in)."""
TEXT_WIDTH = 7.16
"""Inches: the full text width of a two-column paper (a ``figure*``)."""
TITLE_SIZE = 8.5
LABEL_SIZE = 8.0
TICK_SIZE = 6.5
LEGEND_SIZE = 7.0
"""Points: titles, axis labels, tick labels and legends."""
MAX_TICKS_2D = 6
MAX_TICKS_3D = 4
"""Upper bounds on the number of tick intervals per axis (a 3-D axis is short and slanted);
:func:`fit_panels` thins further where labels would touch."""
LABEL_PAD_3D = 0.0
"""Points between a 3-D axis's tick labels and its label (:func:`fit_panels` adds where they touch)."""
LABEL_STEP, MAX_LABEL_PAD = 2.0, 12.0
"""Points: :func:`fit_panels` moves a label touching tick labels out by steps, up to this."""
TICK_STEPS = [1, 2, 2.5, 4, 5, 10]
"""Tick spacings allowed (times a power of ten)."""
TICK_GAP = 2.0
"""Points: the smallest gap between two tick labels of one axis."""
CORNER_GAP = 9.0
"""Points: the smallest gap between a tick label and a label of another axis (at a 3-D corner
two axes' end labels otherwise read as one)."""


def pyplot() -> Any:
    """``matplotlib.pyplot``, or :class:`~graspopt.errors.MissingDependencyError` with the hint."""
    return optional_import("matplotlib.pyplot", "graspopt.plot")


def new_figure(figsize: tuple[float, float], layout: str | None = None) -> Any:
    """A pyplot figure of ``figsize`` inches (so notebooks display it), with ``layout``.

    ``layout`` is e.g. ``"constrained"``.
    """
    return pyplot().figure(figsize=figsize, layout=layout)


def paper_axes(ax: Any, *, title: str | None = None) -> Any:
    """Give ``ax`` paper sizes: explicit font sizes, few ticks, and ``title`` if given.

    Works for 2-D and 3-D axes; returns ``ax``.
    """
    ticker = optional_import("matplotlib.ticker", "graspopt.plot")
    three_d = getattr(ax, "name", "") == "3d"
    bins = MAX_TICKS_3D if three_d else MAX_TICKS_2D
    axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if three_d else [])
    for axis in axes:
        axis.set_major_locator(ticker.MaxNLocator(nbins=bins, steps=TICK_STEPS))
        axis.label.set_fontsize(LABEL_SIZE)
    ax.tick_params(labelsize=TICK_SIZE, pad=1 if three_d else 2)
    if three_d:
        for axis in axes:
            axis.labelpad = LABEL_PAD_3D
            axis.set_pane_color((0.97, 0.97, 0.97, 1.0))
    if title is not None:
        ax.set_title(title, fontsize=TITLE_SIZE)
    elif ax.get_title():
        ax.title.set_fontsize(TITLE_SIZE)
    return ax


PANEL_PAD = 3.0
"""Points kept free around each panel's decorations by :func:`fit_panels`."""
FIT_ROUNDS = 8
"""At most this many rounds of :func:`fit_panels`."""
FIT_SETTLED = 1e-3
"""Figure fraction: :func:`fit_panels` stops when no axes moves by more."""


def _drawn_ticks(axis: Any) -> list[Any]:
    lo, hi = sorted(axis.get_view_interval())
    eps = 1e-9 * max(abs(lo), abs(hi), 1.0)
    locs = axis.get_majorticklocs()  # the locator's ticks; axis.majorTicks may hold stale extras
    return [
        tick
        for tick, loc in zip(axis.majorTicks, locs, strict=False)
        if lo - eps <= loc <= hi + eps
        and tick.get_loc() == loc
        and tick.label1.get_visible()
        and tick.label1.get_text()
    ]


def drawn_tick_labels(axis: Any) -> list[Any]:
    """The tick labels ``axis`` drew at the last draw (inside its view interval, with text).

    Reads the ticks as drawn: :meth:`~matplotlib.axis.Axis.get_ticklabels` would first move a
    3-D axis's labels back to 2-D positions.
    """
    return [tick.label1 for tick in _drawn_ticks(axis)]


def _box(text: Any, pad: float) -> Any:
    return text.get_window_extent().padded(pad / 2)


def _clashes(axis: Any, pad: float) -> tuple[bool, list[int], bool]:
    """What crowds ``axis`` (after a draw).

    The result says whether two of its tick labels touch; which of its tick labels touch a label
    of another axis or a tick label of an axis drawn before it (of two axes meeting at a 3-D
    corner, the later one gives way); whether its own label touches its tick labels.
    """
    axes = _axes_of(axis.axes)
    mine = [_box(t, pad) for t in drawn_tick_labels(axis)]
    corner = pad * CORNER_GAP / TICK_GAP
    wide = [_box(t, corner) for t in drawn_tick_labels(axis)]
    before = axes[: axes.index(axis)]
    blockers = [_box(t, corner) for a in before for t in drawn_tick_labels(a)]
    blockers += [_box(a.label, corner) for a in axes if a is not axis and a.label.get_text()]
    own = any(a.overlaps(b) for k, a in enumerate(mine) for b in mine[k + 1 :])
    blocked = [k for k, box in enumerate(wide) if any(box.overlaps(b) for b in blockers)]
    label = bool(axis.label.get_text()) and any(_box(axis.label, pad).overlaps(b) for b in mine)
    return own, blocked, label


def crowded(axis: Any, pad: float = TICK_GAP) -> bool:
    """Whether a tick label or the label of ``axis`` is crowded (after a draw).

    A label is crowded when it comes closer than ``pad`` points to another tick label or label of
    the same axes.
    """
    own, blocked, label = _clashes(axis, pad * axis.figure.dpi / 72)
    return own or bool(blocked) or label


def _declutter(axis: Any) -> bool:
    """Fewer ticks on a crowded axis, its label moved off its tick labels.

    The result says whether anything changed.

    Tick labels that touch one another: four or more keep every other one (0 among them when it
    is one), three keep the two ends (the extent), two are dropped. Tick labels that touch
    another axis's labels are dropped. A label that touches its tick labels moves out by
    :data:`LABEL_STEP` points at a time, up to :data:`MAX_LABEL_PAD`.
    """
    ticker = optional_import("matplotlib.ticker", "graspopt.plot")
    own, blocked, label = _clashes(axis, TICK_GAP * axis.figure.dpi / 72)
    changed = False
    if label and axis.labelpad < MAX_LABEL_PAD:
        axis.labelpad = min(axis.labelpad + LABEL_STEP, MAX_LABEL_PAD)
        changed = True
    locs = [tick.get_loc() for tick in _drawn_ticks(axis)]
    if own:
        if len(locs) >= 4:
            start = next((k % 2 for k, loc in enumerate(locs) if loc == 0), 0)
            locs = locs[start::2]
        elif len(locs) == 3:
            locs = [locs[0], locs[-1]]
        else:
            locs = []
    elif blocked:
        locs = [loc for k, loc in enumerate(locs) if k not in blocked]
    else:
        return changed
    if locs:
        axis.set_major_locator(ticker.FixedLocator(locs))
    else:
        axis.set_major_formatter(ticker.NullFormatter())
    return True


def fit_panels(fig: Any, cells: Sequence[tuple[Any, Any]], rounds: int = FIT_ROUNDS) -> None:
    """Fit each axes inside its cell, and thin ticks whose labels touch.

    Each axes is placed so that all it draws (ticks, labels, title) lies inside its cell.

    matplotlib's layout engines do not see where a 3-D axes draws its axis labels, so these
    spill onto the neighbouring panel or off the figure, and a short slanted 3-D axis crowds its
    tick labels. Each round draws the figure, thins the ticks of every crowded axis (see
    :func:`crowded`) and moves each axes until its tight bounding box fits its cell less
    :data:`PANEL_PAD`; a 3-D panel's labels move with its size, so a few rounds settle it.

    Parameters
    ----------
    fig : matplotlib Figure
    cells : sequence of (axes, cell)
        ``cell`` a :class:`~matplotlib.gridspec.SubplotSpec` or a
        :class:`~matplotlib.transforms.Bbox` in figure coordinates.
    rounds : int
        At most this many measure-and-move rounds.
    """
    transforms = optional_import("matplotlib.transforms", "graspopt.plot")
    boxes = [
        (ax, cell if isinstance(cell, transforms.Bbox) else cell.get_position(fig))
        for ax, cell in cells
    ]
    to_figure = fig.transFigure.inverted()
    width, height = fig.get_size_inches()
    pad_x, pad_y = PANEL_PAD / 72 / width, PANEL_PAD / 72 / height
    for _ in range(rounds):
        fig.draw_without_rendering()
        thinned = [_declutter(axis) for ax, _ in boxes for axis in _axes_of(ax)]
        moved = 0.0
        for ax, cell in boxes:
            tight = ax.get_tightbbox().transformed(to_figure)
            active = ax.get_position()
            x0 = cell.x0 + pad_x + (active.x0 - tight.x0)
            x1 = cell.x1 - pad_x - (tight.x1 - active.x1)
            y0 = cell.y0 + pad_y + (active.y0 - tight.y0)
            y1 = cell.y1 - pad_y - (tight.y1 - active.y1)
            if x1 - x0 < 0.2 * cell.width or y1 - y0 < 0.2 * cell.height:
                continue  # the decorations would leave no room: keep the axes as it is
            target = transforms.Bbox.from_extents(x0, y0, x1, y1)
            moved = max(
                moved,
                float(abs(target.get_points() - ax.get_position(original=True).get_points()).max()),
            )
            ax.set_position(target)
        if not any(thinned) and moved < FIT_SETTLED:
            break


def _axes_of(ax: Any) -> list[Any]:
    return [ax.xaxis, ax.yaxis] + ([ax.zaxis] if getattr(ax, "name", "") == "3d" else [])


__all__ = [
    "COLUMN_WIDTH",
    "LABEL_SIZE",
    "LEGEND_SIZE",
    "MAX_TICKS_2D",
    "MAX_TICKS_3D",
    "TEXT_WIDTH",
    "TICK_GAP",
    "TICK_SIZE",
    "TICK_STEPS",
    "TITLE_SIZE",
    "crowded",
    "drawn_tick_labels",
    "fit_panels",
    "new_figure",
    "paper_axes",
    "pyplot",
]
