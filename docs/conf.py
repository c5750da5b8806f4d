"""Sphinx configuration of graspopt's documentation (``make docs``; warnings are errors)."""

from __future__ import annotations

import importlib
import typing
from pathlib import Path

import graspopt

project = "graspopt"
author = "graspopt developers"
release = version = graspopt.__version__
copyright = "2026, graspopt developers"

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
]
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "api/generated/*.md"]

autosummary_generate = True
autodoc_typehints = "none"  # (numpydoc's Parameters sections say the types)
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

html_theme = "pydata_sphinx_theme"
html_title = f"graspopt {release}"
html_theme_options = {"navigation_with_keys": False}

API = [
    ("graspopt", "the top level: what most users need"),
    ("graspopt.core", "contacts, grasps, wrenches, force sets, support functions"),
    ("graspopt.methods", "quality, quality_many and the exact, hull and sampled methods"),
    ("graspopt.programs", "LQ, support, force-closure, distance and resist programs"),
    ("graspopt.solvers", "the solver backends"),
    ("graspopt.io", "grasp files"),
    ("graspopt.planning", "the paper's planner for polygons"),
    ("graspopt.mesh", "parallel-jaw grasps on meshes"),
    ("graspopt.sim", "simulated grasp trials in MuJoCo"),
    ("graspopt.plot", "the paper's figures"),
    ("graspopt.research.conventions", "other tools' conventions"),
    ("graspopt.research.validation", "validating other tools' numbers"),
    ("graspopt.research.study", "solver-comparison studies"),
    ("graspopt.research.hull_reference", "an independent hull-based reference"),
    ("graspopt.parallel", "process pools and Dask"),
    ("graspopt.examples", "built-in example grasps"),
    ("graspopt.errors", "the error hierarchy"),
]
"""The public packages and modules, each with its public names (its ``__all__``)."""


def public_names(name: str) -> list[str]:
    """The public names of a package or module: its ``__all__`` (its own definitions if none)."""
    module = importlib.import_module(name)
    names = getattr(module, "__all__", None)
    if names is None:  # (a module without __all__: its public functions and classes)
        names = [
            n
            for n, v in vars(module).items()
            if not n.startswith("_") and getattr(v, "__module__", None) == name
        ]
    return sorted(n for n in names if n != "__version__")


def home_of(name: str) -> str:
    """The package whose page documents a top-level name.

    That is the first of :data:`API` after the top level that declares it (the top level
    re-exports them).
    """
    value = getattr(graspopt, name)
    for package, _ in API[1:]:
        module = importlib.import_module(package)
        if name in public_names(package) and getattr(module, name) is value:
            return package
    raise LookupError(f"graspopt.{name} is declared by no public package")


def is_alias(value: object) -> bool:
    """A type alias (``NDArray[np.float64]``), which autodoc cannot document as an object."""
    return typing.get_origin(value) is not None


def package_page(name: str) -> list[str]:
    """The reST of one package's page: its docstring and a summary of its public names."""
    module = importlib.import_module(name)
    names = public_names(name)
    lines = [name, "=" * len(name), "", f".. automodule:: {name}", "   :no-members:", ""]
    lines += [f".. currentmodule:: {name}", ""]
    if name == "graspopt":  # (each name is documented on its package's page)
        lines += [
            ".. list-table::",
            "   :header-rows: 1",
            "",
            "   * - name",
            "     - documented in",
        ]
        for n in names:
            home = home_of(n)
            lines += [f"   * - :py:obj:`{n} <{home}.{n}>`", f"     - :doc:`{home}`"]
        return lines
    objects = [n for n in names if not is_alias(getattr(module, n))]
    aliases = [n for n in names if is_alias(getattr(module, n))]
    lines += [".. autosummary::", "   :toctree: generated", "", *(f"   {n}" for n in objects)]
    for n in aliases:
        lines += ["", f".. py:data:: {n}", "", f"   Type alias: ``{getattr(module, n)}``."]
    return lines


def write_api_pages(app: object, config: object) -> None:
    """Write one page per public package, listing its public names, and the index with counts.

    They are written at each build, from the code, so that neither can drift.
    """
    folder = Path(__file__).parent / "api"
    folder.mkdir(exist_ok=True)
    rows = []
    for name, what in API:
        rows.append(
            f"   * - :doc:`{name} <{name}>`\n     - {len(public_names(name))}\n     - {what}"
        )
        (folder / f"{name}.rst").write_text("\n".join(package_page(name)) + "\n")
    toctree = "\n".join(f"   {name}" for name, _ in API)
    (folder / "index.rst").write_text(
        "API reference\n=============\n\n"
        "Each public package and module, and how many public names it declares (its "
        "``__init__.pyi`` for a package). Everything else is private: modules whose name starts "
        "with an underscore.\n\n"
        ".. list-table::\n   :header-rows: 1\n   :widths: 30 10 60\n\n"
        "   * - package\n     - names\n     - what\n" + "\n".join(rows) + "\n\n"
        f".. toctree::\n   :hidden:\n\n{toctree}\n"
    )


def setup(app: object) -> None:
    """Sphinx's hook: the API pages are written when the configuration is read."""
    # (before Sphinx looks for the documents, so that autosummary finds these pages)
    app.connect("config-inited", write_api_pages)  # type: ignore[attr-defined]
