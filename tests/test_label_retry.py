"""A label that hit the iteration cap is computed again and keeps the narrowest certified bracket,
and the table says it was retried (issue 21)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graspopt
from graspopt.mesh import ParallelJawGripper, _labels, label_grasps, load_object, sample_grasps
from graspopt.mesh._closing import close_jaws
from graspopt.mesh._contact_models import mesh_grasps
from graspopt.mesh._raycast import RayCaster

MESHES = Path(__file__).resolve().parents[1] / "examples" / "meshes"
CAP = 6
"""A cap low enough that most bunny grasps reach it (they converge in about 20 to 75 steps)."""


@pytest.fixture(scope="module")
def bunny_grasps():  # type: ignore[no-untyped-def]
    obj = load_object(MESHES / "bunny.ply")
    return obj, sample_grasps(obj, ParallelJawGripper(), 12, seed=5).poses


def test_a_retried_label_keeps_the_narrowest_certified_bracket(bunny_grasps, monkeypatch):  # type: ignore[no-untyped-def]
    obj, poses = bunny_grasps
    monkeypatch.setattr(_labels, "LABEL_MAX_ITERATIONS", CAP)
    tol = 1e-6
    table = label_grasps(obj, poses, ParallelJawGripper(), tol=tol)
    assert table["q1_retried"].any() and table["qinf_retried"].any()
    jaws = close_jaws(obj, RayCaster(obj.vertices, obj.faces), poses.centers, poses.axes, 0.085)
    items = mesh_grasps(obj, jaws, poses.frames(), ParallelJawGripper())
    grasps = [m.grasp for m in items]
    for norm, column in (("l1", "q1"), ("linf", "qinf")):
        capped = graspopt.quality_many(grasps, norm, tol=tol, max_iterations=CAP)
        retry = graspopt.quality_many(grasps, norm, tol=10 * tol, max_iterations=CAP)
        for k, (first, again) in enumerate(zip(capped, retry, strict=True)):
            if first.status in _labels.CONVERGED:
                assert not table.loc[k, f"{column}_retried"]
                continue
            lower, upper = table.loc[k, f"{column}_lower"], table.loc[k, f"{column}_upper"]
            assert table.loc[k, f"{column}_retried"]
            assert lower == max(first.lower, again.lower) and upper == min(first.upper, again.upper)
            assert upper - lower <= min(first.gap, again.gap)
            assert table.loc[k, f"{column}_status"] == (
                again.status if again.status in _labels.CONVERGED else first.status
            )


def test_labels_refuse_the_options_they_set_themselves(bunny_grasps):  # type: ignore[no-untyped-def]
    obj, poses = bunny_grasps
    for option in ({"max_iterations": 5}, {"errors": "raise"}):
        with pytest.raises(graspopt.InvalidGraspError, match="themselves"):
            label_grasps(obj, poses, ParallelJawGripper(), **option)
    assert np.isfinite(label_grasps(obj, poses, ParallelJawGripper())["q1"]).any()
