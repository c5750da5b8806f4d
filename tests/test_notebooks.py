"""Every notebook runs top to bottom in a fresh kernel, shows its figures, and none is stored with
outputs.

Figure cells are marked: a code cell that should draw a figure carries the tag ``figure`` in its
metadata (``"metadata": {"tags": ["figure"]}`` in the .ipynb; in Jupyter: View → Cell toolbar →
Tags). The rule holds for every notebook in ``notebooks/``: each tagged cell must leave at least one
``image/png`` output when the notebook is executed (draw through pyplot, or end the cell with
``plt.show()``; a bare ``matplotlib.figure.Figure`` shows only its repr). Untagged cells are not
checked. How long each notebook took is printed (``pytest -s`` shows it) and recorded as the test's
``seconds`` property, never asserted.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
CELL_TIMEOUT = 300
"""Seconds one cell may take before the run fails (a notebook should need far less)."""
FIGURE_TAG = "figure"
"""The cell-metadata tag of a cell that must display a figure."""
IMAGE = "image/png"


def test_the_notebooks_exist() -> None:
    names = {p.stem for p in NOTEBOOKS}
    expected = {
        "01-paper-figures",
        "02-solver-comparison",
        "03-validate-hull-results",
        "04-planning",
        "05-meshes",
        "06-planning-3d",
        "07-physics",
    }
    assert expected <= names


def figure_cells(book: Any) -> list[Any]:
    """The code cells tagged :data:`FIGURE_TAG`."""
    return [
        cell
        for cell in book.cells
        if cell.cell_type == "code" and FIGURE_TAG in cell.get("metadata", {}).get("tags", [])
    ]


def images(cell: Any) -> int:
    """How many PNG images the cell's outputs hold."""
    return sum(IMAGE in out.get("data", {}) for out in cell.outputs)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_stored_without_outputs(path: Path) -> None:
    nbformat = pytest.importorskip("nbformat")
    book = nbformat.read(path, as_version=4)
    for cell in book.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, f"{path.name}: clear outputs"


@pytest.mark.parametrize(
    "name",
    [
        "01-paper-figures",
        "02-solver-comparison",
        "04-planning",
        "05-meshes",
        "06-planning-3d",
        "07-physics",
    ],
)
def test_notebooks_with_figures_mark_them(name: str) -> None:
    nbformat = pytest.importorskip("nbformat")
    book = nbformat.read(next(p for p in NOTEBOOKS if p.stem == name), as_version=4)
    assert figure_cells(book), f"{name}: tag its figure cells {FIGURE_TAG!r}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom_and_shows_its_figures(
    path: Path, record_property: Any
) -> None:
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    book = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        book,
        timeout=CELL_TIMEOUT,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
    )
    start = time.perf_counter()
    client.execute()
    seconds = time.perf_counter() - start
    record_property("seconds", round(seconds, 2))
    print(f"{path.name}: {seconds:.1f} s")
    errors = [
        out
        for cell in book.cells
        if cell.cell_type == "code"
        for out in cell.outputs
        if out.get("output_type") == "error"
    ]
    assert not errors
    blank = [
        "".join(cell.source).splitlines()[0] for cell in figure_cells(book) if not images(cell)
    ]
    assert not blank, f"{path.name}: figure cells without an image: {blank}"
    claims = [line for line in printed(book) if line.rstrip().endswith(": False")]
    assert not claims, f"{path.name}: a check the text relies on prints False: {claims}"


def printed(book: Any) -> list[str]:
    """The lines the notebook's cells printed (a check printed as ``name: True`` must hold)."""
    return [
        line
        for cell in book.cells
        if cell.cell_type == "code"
        for out in cell.outputs
        if out.get("output_type") == "stream"
        for line in out.get("text", "").splitlines()
    ]
