"""Each escape found by the hidden input suites: a typed error, before any work, never a raw one."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import graspopt
from graspopt import InvalidGraspError, examples
from graspopt.parallel import MAX_PROCESSES
from graspopt.programs import SupportProgram
from graspopt.research import study

G = examples.sphere_tetrahedron()


@pytest.mark.parametrize(
    "options",
    [
        {"processes": "2"},
        {"processes": MAX_PROCESSES + 1},
        {"processes": 10**6},
        {"processes": 0},
        {"chunksize": 0},
        {"signed": "yes"},
        {"signed": 1},
    ],
)
def test_quality_many_refuses_bad_scale_out_and_flags_before_any_work(
    options: dict[str, Any],
) -> None:
    with pytest.raises(InvalidGraspError):
        graspopt.quality_many([G] * 10, **options)


def test_a_support_program_refuses_a_direction_of_another_space() -> None:
    program = SupportProgram(G, "l1", "clarabel")
    with pytest.raises(InvalidGraspError, match="finite 6-vector"):
        program.solve([1, 0])
    with pytest.raises(InvalidGraspError, match="finite 6-vector"):
        program.solve([float("nan")] * 6)
    assert program.solve([1, 0, 0, 0, 0, 0]) > 0


def test_a_study_runs_a_list_of_grasps_and_refuses_other_things() -> None:
    table = study.run_study([G, examples.paper_triangle()], methods="exact")
    assert list(table["grasp"].unique()) == ["0", "1"]
    for bad in (G, [1, 2], 5):
        with pytest.raises(InvalidGraspError, match="a study"):
            study.run_study(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("name", "count"),
    [("spatial-99999999x8", 1), ("spatial-4x99999999", 1), ("planar-1", 1), ("spatial-4x8", 2.5)],
)
def test_suite_sizes_are_bounded_before_anything_is_drawn(name: str, count: Any) -> None:
    with pytest.raises(InvalidGraspError):
        study.suite(name, count=count)


@pytest.mark.parametrize("path", ["x.xyz", "/nonexistent/folder/x.png"])
def test_figure_paths_are_checked_before_drawing(path: str, tmp_path: Path) -> None:
    plan = graspopt.plan([(0, 0), (1, 0), (1, 1), (0, 1)], method="hull")
    with pytest.raises(InvalidGraspError):
        graspopt.plot.plot_plan(plan, path=path)
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(InvalidGraspError, match="folder"):
        graspopt.plot.plot_plan(plan, path=tmp_path / "folder.png")
