"""Issue 22: the first jaw optimiser, gradient ascent on the certified Q1 from sampled seeds."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import graspopt
from graspopt import InvalidGraspError
from tolerances import EXACT_VS_HULL

trimesh = pytest.importorskip("trimesh")
pytest.importorskip("fcl")

from graspopt.mesh import (  # noqa: E402
    CollisionChecker,
    GraspPoses,
    ParallelJawGripper,
    RayCaster,
    ascend_jaws,
    close_jaws,
    load_object,
    sample_grasps,
    top_jaw_seeds,
)
from graspopt.mesh._jaw_ascent import soft_pair  # noqa: E402

GRIPPER = ParallelJawGripper()


@pytest.fixture(scope="module")
def climbed() -> Any:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    mesh.apply_transform(np.diag([1.0, 0.7, 1.3, 1.0]))
    obj = load_object(mesh)
    seeds = sample_grasps(obj, GRIPPER, 6, seed=0).poses
    return obj, seeds, ascend_jaws(obj, GRIPPER, seeds, rounds=12)


def test_the_ascent_never_lowers_the_certified_quality(climbed: Any) -> None:
    _, seeds, result = climbed
    before = np.array([r.value for r in result.seed_quality])
    after = np.array([r.value for r in result.quality])
    assert np.all(after >= before - 1e-12 * np.maximum(1.0, before))
    assert np.sum(after > before * (1 + 1e-6)) >= len(before) // 2, (before, after)
    assert np.all(result.steps >= 0) and len(result.poses) == len(seeds)
    np.testing.assert_array_equal(result.poses.angles, seeds.angles)


def test_returned_grasps_close_collision_free_within_the_opening(climbed: Any) -> None:
    obj, _, result = climbed
    poses = result.poses
    jaws = close_jaws(
        obj,
        RayCaster(obj.vertices, obj.faces),
        poses.centers,
        poses.axes,
        GRIPPER.max_opening,
        GRIPPER.min_opening,
    )
    assert jaws.ok.all() and np.all(jaws.width <= GRIPPER.max_opening)
    checker = CollisionChecker(obj.vertices, obj.faces, GRIPPER)
    assert not checker.in_collision(poses.centers, poses.frames()).any()


def test_the_reported_quality_is_that_of_the_returned_grasp(climbed: Any) -> None:
    """Re-evaluated from the returned pose by the hull reference (another path)."""
    obj, _, result = climbed
    poses = result.poses
    jaws = close_jaws(
        obj, RayCaster(obj.vertices, obj.faces), poses.centers, poses.axes, GRIPPER.max_opening
    )
    for i, reported in enumerate(result.quality):
        grasp = soft_pair(obj, GRIPPER, jaws, i, GRIPPER.mu, 8)
        hull = graspopt.quality(grasp, "l1", method="hull")
        assert reported.status in ("optimal", "not_force_closure") and reported.certified
        EXACT_VS_HULL.assert_close(reported.value, hull.value, f"grasp {i}")


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"norm": "l2"}, "choose one of 'l1', 'linf'"),
        ({"rounds": 0}, "rounds"),
        ({"mu": -1.0}, "mu"),
        ({"progress": "yes"}, "progress must be True or False"),
    ],
)
def test_bad_arguments_are_refused(climbed: Any, options: dict[str, Any], message: str) -> None:
    obj, seeds, _ = climbed
    with pytest.raises(InvalidGraspError, match=message):
        ascend_jaws(obj, GRIPPER, seeds, **options)


def test_a_seed_that_does_not_close_is_refused(climbed: Any) -> None:
    obj, _, _ = climbed
    far = GraspPoses(obj.center + np.array([[1.0, 1.0, 1.0]]), [[1.0, 0.0, 0.0]], [0.0])
    with pytest.raises(InvalidGraspError, match="seed 0 does not close"):
        ascend_jaws(obj, GRIPPER, far)


def test_top_seeds_are_the_pools_best_distinct_grasps(climbed: Any) -> None:
    """Ranked by the certified Q of their own soft pairs, computed here again (the hull)."""
    obj = climbed[0]
    caster = RayCaster(obj.vertices, obj.faces)
    seeds, values = top_jaw_seeds(obj, GRIPPER, 5, pool=40, seed=2, caster=caster)
    assert len(seeds) == 5 and np.all(np.diff(values) <= 0)
    jaws = close_jaws(obj, caster, seeds.centers, seeds.axes, GRIPPER.max_opening)
    assert jaws.ok.all()
    offsets = jaws.offsets.reshape(len(seeds), -1)
    assert len(np.unique(np.round(offsets / (1e-6 * obj.rho)), axis=0)) == len(seeds)
    for i, value in enumerate(values):
        hull = graspopt.quality(
            soft_pair(obj, GRIPPER, jaws, i, GRIPPER.mu, 8), "l1", method="hull"
        )
        EXACT_VS_HULL.assert_close(value, hull.value, f"seed {i}")
    pool = sample_grasps(obj, GRIPPER, 40, seed=2, approach_angles=1, caster=caster).poses
    every = close_jaws(obj, caster, pool.centers, pool.axes, GRIPPER.max_opening)
    best = max(
        graspopt.quality(soft_pair(obj, GRIPPER, every, i, GRIPPER.mu, 8)).value
        for i in range(len(pool))
    )
    assert values[0] == pytest.approx(best, rel=1e-12)
    with pytest.raises(InvalidGraspError, match="pool"):
        top_jaw_seeds(obj, GRIPPER, 5, pool=4)


def test_a_failed_derivative_does_not_stop_the_ascent(
    climbed: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """As when OSQP alone cannot solve a miss's distance program: the grasp's derivative is
    recorded as failed (every second one here), and the ascent goes on around it."""
    import graspopt.mesh._jaw_ascent as jaw_ascent
    from graspopt.errors import SolverError
    from graspopt.methods._pipeline import failed_result

    real = jaw_ascent.quality_many

    def flaky(grasps: Any, norm: str, **options: Any) -> Any:
        if not options.get("gradient"):
            return real(grasps, norm, **options)
        if options.get("errors") != "record":
            raise SolverError("osqp could not solve the distance-to-force-closure program")
        batch = real(grasps, norm, **options)
        for i in range(1, len(batch), 2):
            batch[i] = failed_result(norm, "exact", "osqp could not solve it")
        return batch

    monkeypatch.setattr(jaw_ascent, "quality_many", flaky)
    obj, seeds, _ = climbed
    result = ascend_jaws(obj, GRIPPER, seeds, rounds=4)
    before = np.array([r.value for r in result.seed_quality])
    after = np.array([r.value for r in result.quality])
    assert np.all(after >= before - 1e-12) and all(r.certified for r in result.quality)
