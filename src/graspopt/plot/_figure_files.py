"""Where a figure may be written: checked before the work that draws it starts."""

from __future__ import annotations

from pathlib import Path

from .._optional import optional_import
from ..errors import InvalidGraspError
from ..io._paths import check_writable, file_path


def figure_formats() -> dict[str, str]:
    """The file formats matplotlib can save, by suffix (``{"png": "Portable Network Graphics"}``)."""
    backend_bases = optional_import("matplotlib.backend_bases", "graspopt.plot")
    formats: dict[str, str] = backend_bases.FigureCanvasBase.get_supported_filetypes()
    return formats


def check_figure_path(path: str | Path) -> Path:
    """``path`` if a figure can be saved there; otherwise an error saying why not.

    The path needs a suffix matplotlib knows and an existing folder, must not be a folder itself,
    and must be writable (:func:`graspopt.io.check_writable`). Otherwise an
    :class:`~graspopt.InvalidGraspError` says which of these fails.

    Examples
    --------
    >>> check_figure_path("plan.png").name
    'plan.png'
    >>> check_figure_path("plan.xyz")
    Traceback (most recent call last):
    graspopt.errors.InvalidGraspError: plan.xyz: a figure is one of .avif, .eps, ...; got '.xyz'
    """
    p = file_path(path)
    suffix = p.suffix.lower().lstrip(".")
    formats = figure_formats()
    if suffix not in formats:
        known = ", ".join(f".{s}" for s in sorted(formats))
        raise InvalidGraspError(
            f"{p}: a figure is one of {known}; got {('.' + suffix) if suffix else 'no suffix'!r}"
        )
    return check_writable(p)


__all__ = ["check_figure_path", "figure_formats"]
