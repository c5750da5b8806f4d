"""The DEXNET robust preset samples as Dex-Net does, parameter by parameter.

The rules, from BerkeleyAutomation/dex-net at ``cccf933`` (``test/config.yaml``,
``metrics.robust_ferrari_canny``; ``src/dexnet/grasping/random_variables.py``;
``src/dexnet/grasping/robust_grasp_quality.py``; autolab_core's ``RandomVariable.rvs``):

* friction: ``params_uncertainty.sigma_friction_coef: 0.1``; ``ParamsGaussianRV`` builds
  ``scipy.stats.multivariate_normal(params['friction_coef'], 0.1)`` — the second argument of
  ``multivariate_normal`` is the *covariance* — and keeps ``max(rv.rvs(size=1), 0)``: the draw is
  ``max(0, X)``, ``X ~ N(mu, 0.1)``, standard deviation √0.1 before the clipping;
* the gripper: ``grasp_uncertainty.sigma_grasp_trans_{x,y,z}: 0.005`` and
  ``sigma_grasp_rot_{x,y,z}: 0.001`` become ``np.diag([...])`` and ``ParallelJawGraspPoseGaussianRV``
  passes their square as the covariance: the centre moves by ``N(0, 0.005² I)``, the jaw axis
  turns by ``expm(skew(xi))``, ``xi ~ N(0, 0.001² I)``, and the approach angle is drawn apart,
  around the grasp's, with ``scipy.stats.norm(angle, sigma_approach_**2)``, ``sigma_approach_``
  1e-6 (not in the configuration): it is kept;
* the object: ``obj_uncertainty.sigma_obj_trans_{x,y,z}: 0.01``, ``sigma_obj_rot_{x,y,z}: 0.01``,
  squared the same way in ``GraspableObjectPoseGaussianRV``; ``num_prealloc_samples: 10``: the 10
  object poses are drawn once per quality function (per object) and sample j reads pose j mod 10;
* ``num_quality_samples: 25``: 25 evaluations.

Each check compares graspopt's sampler's empirical mean and spread with the rule's exact values,
within 5 standard errors of the sample size (seeded; a fair sampler fails one check in about
two million).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import norm

trimesh = pytest.importorskip("trimesh")

from graspopt.errors import InvalidGraspError  # noqa: E402
from graspopt.mesh import DEXNET, GraspPoses, Perturbation, load_object  # noqa: E402
from graspopt.mesh._poses import grasp_frames  # noqa: E402
from graspopt.mesh._robust import perturbed_friction, perturbed_poses  # noqa: E402

SIGMA_FRICTION_COEF = 0.1
"""Dex-Net's config value, a variance."""
FRICTION_COEF = 0.5
"""``metrics.robust_ferrari_canny.friction_coef``."""
GRIPPER_TRANSLATION, GRIPPER_ROTATION = 0.005, 0.001
OBJECT_TRANSLATION, OBJECT_ROTATION = 0.01, 0.01
NUM_QUALITY_SAMPLES, OBJECT_PREALLOC = 25, 10

DRAWS = 20_000
Z = 5.0
"""Standard errors allowed (two-sided p about 6e-7 per check)."""


def assert_mean(draws: np.ndarray, mean: float, sd: float, what: str) -> None:
    se = sd / math.sqrt(draws.size)
    assert abs(draws.mean() - mean) <= Z * se, (what, draws.mean(), mean, se)


def assert_std(draws: np.ndarray, sd: float, fourth_central: float, what: str) -> None:
    """The sample variance against sd², its standard error from the fourth central moment."""
    se = math.sqrt((fourth_central - sd**4) / draws.size)
    assert abs(draws.var(ddof=1) - sd**2) <= Z * se, (what, draws.std(ddof=1), sd)


def gaussian(draws: np.ndarray, sd: float, what: str) -> None:
    """Draws of N(0, sd²): mean 0, variance sd² (fourth central moment 3 sd⁴)."""
    assert_mean(draws, 0.0, sd, what)
    assert_std(draws, sd, 3 * sd**4, what)


def test_the_preset_holds_dexnets_parameters() -> None:
    assert DEXNET.friction == pytest.approx(math.sqrt(SIGMA_FRICTION_COEF), rel=1e-15)
    assert (DEXNET.gripper_translation, DEXNET.gripper_rotation) == (
        GRIPPER_TRANSLATION,
        GRIPPER_ROTATION,
    )
    assert (DEXNET.object_translation, DEXNET.object_rotation) == (
        OBJECT_TRANSLATION,
        OBJECT_ROTATION,
    )
    assert (DEXNET.samples, DEXNET.object_draws) == (NUM_QUALITY_SAMPLES, OBJECT_PREALLOC)


def test_friction_is_drawn_as_dexnets_params_rv_draws_it() -> None:
    draws = perturbed_friction(FRICTION_COEF, DEXNET, np.random.default_rng(20240), DRAWS)
    # the rule: max(0, X), X ~ N(0.5, variance 0.1); its moments by integration
    x = norm(FRICTION_COEF, math.sqrt(SIGMA_FRICTION_COEF))
    raw = [x.expect(lambda v, k=k: v**k, lb=0.0) for k in range(5)]  # E[max(0, X)^k], k >= 1
    mean = raw[1]
    var = raw[2] - mean**2
    fourth = raw[4] - 4 * mean * raw[3] + 6 * mean**2 * raw[2] - 3 * mean**4
    assert np.all(draws >= 0)
    assert_mean(draws, mean, math.sqrt(var), "friction mean")
    assert_std(draws, math.sqrt(var), fourth, "friction std")
    zero = x.cdf(0.0)  # a negative draw is set to 0, not drawn again
    se = math.sqrt(zero * (1 - zero) / DRAWS)
    assert abs(np.mean(draws == 0) - zero) <= Z * se
    # (reading 0.1 as the standard deviation would give a std of about 0.1, not 0.30)
    assert math.sqrt(var) > 2.5 * SIGMA_FRICTION_COEF


@pytest.fixture(scope="module")
def box():
    return load_object(trimesh.creation.box([0.04, 0.06, 0.08]), name="box")


def nominal(count: int) -> GraspPoses:
    """``count`` copies of one grasp: off the centre of mass, jaw axis x, approach angle 0.7."""
    return GraspPoses(
        np.tile([0.01, -0.02, 0.005], (count, 1)),
        np.tile([1.0, 0.0, 0.0], (count, 1)),
        np.full(count, 0.7),
    )


QUIET = Perturbation(0.0, 0.0, 0.0, 0.0, 0.0, samples=1)
"""No noise, one sample a grasp, fresh draws."""


def only(name: str, **changes: object) -> Perturbation:
    """DEXNET's noise ``name`` alone."""
    return replace(QUIET, **{name: getattr(DEXNET, name)}, **changes)


def moved_poses(box, grasps, perturbation, rng) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The perturbed centres (in the mesh's frame), axes and frames."""
    offsets, axes, frames = perturbed_poses(box, grasps, perturbation, rng)
    return offsets + box.center, axes, frames


def test_gripper_noise_is_dexnets(box) -> None:
    grasps = nominal(DRAWS)
    rng = np.random.default_rng(7)
    centers, _, _ = moved_poses(box, grasps, only("gripper_translation"), rng)
    for k in range(3):
        gaussian(centers[:, k] - grasps.centers[:, k], GRIPPER_TRANSLATION, f"centre {k}")
    _, axes, frames = moved_poses(box, grasps, only("gripper_rotation"), rng)
    # axis x turned by expm(skew(xi)): to first order xi x (1, 0, 0) = (0, xi_z, -xi_y)
    for k in (1, 2):
        gaussian(axes[:, k], GRIPPER_ROTATION, f"axis component {k}")
    kept = grasp_frames(axes, grasps.angles)  # the approach angle is kept
    np.testing.assert_allclose(frames, kept, rtol=0, atol=1e-12)


def test_object_noise_is_dexnets(box) -> None:
    grasps = nominal(DRAWS)
    rng = np.random.default_rng(11)
    centers, _, _ = moved_poses(box, grasps, only("object_translation"), rng)
    for k in range(3):  # the gripper seen from an object moved by t: its centre moves by -t
        gaussian(centers[:, k] - grasps.centers[:, k], OBJECT_TRANSLATION, f"shift {k}")
    _, _, frames = moved_poses(box, grasps, only("object_rotation"), rng)
    turn = Rotation.from_matrix(grasps.frames() @ np.transpose(frames, (0, 2, 1))).as_rotvec()
    for k in range(3):
        gaussian(turn[:, k], OBJECT_ROTATION, f"rotation {k}")


def test_object_poses_are_ten_draws_in_turn_shared_by_the_grasps(box) -> None:
    grasps = nominal(4)
    cycle = only("object_translation", samples=DEXNET.samples, object_draws=DEXNET.object_draws)
    centers, _, _ = moved_poses(box, grasps, cycle, np.random.default_rng(3))
    shifts = (centers - np.repeat(grasps.centers, 25, axis=0)).reshape(4, 25, 3)
    for j in range(25):
        np.testing.assert_array_equal(shifts[:, j], shifts[:1, j % OBJECT_PREALLOC].repeat(4, 0))
    assert len(np.unique(shifts.reshape(-1, 3), axis=0)) == OBJECT_PREALLOC


@pytest.mark.parametrize("draws", [0, -1, 2.5, True])
def test_object_draws_is_a_positive_whole_number(draws: object) -> None:
    with pytest.raises(InvalidGraspError, match="object_draws"):
        Perturbation(object_draws=draws)  # type: ignore[arg-type]
