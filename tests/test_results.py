"""Results a researcher can use: frames, short reprs, recorded errors."""

from __future__ import annotations

import numpy as np
import pytest

import graspopt
from graspopt import examples


@pytest.fixture(scope="module")
def batch() -> graspopt.methods.QualityBatch:
    grasps = [examples.paper_triangle(), examples.sphere_tetrahedron()] * 150
    return graspopt.quality_many(grasps, "l1", ids=[f"g{k}" for k in range(300)])


def test_to_frame_has_one_row_of_scalars_per_grasp(batch: graspopt.methods.QualityBatch) -> None:
    frame = batch.to_frame()
    assert len(frame) == 300 and list(frame.index[:2]) == ["g0", "g1"]
    assert frame["index"].tolist() == list(range(300))
    assert frame["value"].tolist() == [r.value for r in batch]
    for column in frame.columns:
        assert all(np.isscalar(v) or v is None for v in frame[column]), column


def test_an_empty_batch_has_the_columns_of_a_full_one(batch: graspopt.methods.QualityBatch) -> None:
    empty = graspopt.quality_many([], "l1").to_frame()
    assert len(empty) == 0 and list(empty.columns) == list(batch.to_frame().columns)
    assert empty.index.name == "id"


def test_reprs_are_summaries(batch: graspopt.methods.QualityBatch) -> None:
    text = repr(batch)
    assert len(text) < 300 and "300 results" in text and "grasps/s" in text
    assert len(repr(batch[0])) < 200
    sampled = graspopt.quality(examples.sphere_tetrahedron(), "l1", method="sampled")
    assert len(repr(sampled.details)) < 400 and "<list of 200>" in repr(sampled.details)
    r = graspopt.resist(examples.sphere_tetrahedron(), graspopt.wrench_from([0, 0, -1.0]), "l2")
    assert len(repr(r)) < 200 and "feasible=True" in repr(r)


def test_errors_can_be_recorded_per_grasp() -> None:
    grasps = [examples.paper_triangle(), examples.sphere_tetrahedron()]  # 27 and 6,561 hull points
    batch = graspopt.quality_many(grasps, "linf", method="hull", errors="record", limit=1_000)
    assert batch[0].status == "optimal"
    assert batch[1].status == "error" and "limit" in batch[1].details["error"]
    assert np.isnan(batch[1].value) and not batch[1].force_closure
    assert batch[0].certified and not batch[1].certified  # (an error proves no bracket)
    assert not batch.to_frame().certified.iloc[1]
    with pytest.raises(graspopt.ProblemTooLargeError):
        graspopt.quality_many(grasps, "linf", method="hull", limit=1_000)


def test_an_unknown_solver_is_refused_before_any_grasp_even_when_errors_are_recorded() -> None:
    grasps = [examples.paper_triangle()] * 3
    with pytest.raises(graspopt.SolverNotFoundError, match="nope"):
        graspopt.quality_many(grasps, errors="record", solver="nope")


def test_ids_must_match_the_grasps() -> None:
    with pytest.raises(graspopt.InvalidGraspError, match="ids"):
        graspopt.quality_many([examples.paper_triangle()], ids=["a", "b"])
