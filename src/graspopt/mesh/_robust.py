r"""Robust quality: the distribution of Q under Gaussian perturbations of pose and friction.

For each grasp, ``samples`` perturbed grasps are drawn (one seeded generator):

* the gripper: centre :math:`c + \delta_g`, jaw axis :math:`\exp([\xi_g]_\times) a`, approach
  angle kept, :math:`\delta_g \sim N(0, \sigma_{g,t}^2 I)`, :math:`\xi_g \sim N(0, \sigma_{g,r}^2 I)`;
* the object: moved by :math:`x \mapsto \exp([\xi_o]_\times)(x - c_o) + c_o + \delta_o` about its
  centre of mass :math:`c_o`, :math:`\delta_o \sim N(0, \sigma_{o,t}^2 I)`,
  :math:`\xi_o \sim N(0, \sigma_{o,r}^2 I)`; the gripper is expressed in the moved object's frame.
  With ``object_draws`` = k, k motions are drawn per call (per object) and sample j of every grasp
  takes motion j mod k, as Dex-Net's preallocated object poses;
* the friction: :math:`\max(0, \mu + \sigma_\mu \varepsilon)`, :math:`\varepsilon \sim N(0, 1)`.

Every σ is a standard deviation.

Each perturbed grasp is closed on the mesh again (one ray query for all of them) and evaluated
with the exact method on the whole batch; a perturbed grasp whose jaws find no contact pair has
Q = 0. The result per grasp: the mean of Q, a low quantile, and the probability of force closure.

:data:`DEXNET` is Dex-Net's robust ``ferrari_canny_L1`` sampling, every parameter read from its
configuration and code (listed in :class:`Perturbation`), in metres: load the object in metres.
Not modelled: Dex-Net turns the object about its frame's origin (its meshes' bounding-box
centre) and sets each sample's centre of mass to the moved origin (``sigma_obj_com`` defaults to
1e-6, about 0); graspopt turns it about its centre of mass and keeps that. Its object scale
(``sigma_obj_scale: 0.0``) and jaw widths (σ 1e-6 by default) do not vary.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core._arrays import check_option, real_number, whole_number
from ._checks import fraction, instance, seed_number
from ._closing import contacts_in_object_frame
from ._contact_models import mesh_grasps
from ._gripper import ParallelJawGripper
from ._label_arguments import check_label_arguments
from ._labels import mesh_qualities
from ._objects import MeshObject
from ._poses import GraspPoses, grasp_frames, reference_directions
from ._raycast import RayCaster

if TYPE_CHECKING:
    import pandas as pd

MAX_SAMPLES = 100_000
"""The most perturbed samples per grasp."""
NORMS = ("l1", "linf")
"""The qualities a robust label can be the distribution of."""


DEXNET_SIGMA_FRICTION_COEF = 0.1
"""Dex-Net's ``sigma_friction_coef``: the *variance* of its friction draws (see
:class:`Perturbation`)."""


@dataclass(frozen=True)
class Perturbation:
    r"""Standard deviations of the perturbations (metres, radians) and the number of samples.

    The defaults are Dex-Net's standard deviations and sample count with fresh draws;
    :data:`DEXNET` is Dex-Net's sampling itself.

    Attributes
    ----------
    gripper_translation : float
        :math:`\sigma_{g,t}`, of each coordinate of the gripper's displacement, in metres;
        default 0.005.
    gripper_rotation : float
        :math:`\sigma_{g,r}`, of each coordinate of the rotation vector that turns the jaw axis,
        in radians (the approach angle is kept); default 0.001.
    object_translation : float
        The same for the object's displacement, in metres; default 0.01.
    object_rotation : float
        The same for the object's rotation vector about its centre of mass, in radians;
        default 0.01.
    friction : float
        :math:`\sigma_\mu`, of the friction coefficient (a negative draw is set to 0);
        default :math:`\sqrt{0.1} \approx 0.316`, Dex-Net's (see the notes).
    samples : int
        The number of perturbed grasps drawn per grasp (1 .. :data:`MAX_SAMPLES`); default 25.
    object_draws : int or None
        How many object motions are drawn per call and cycled over the samples (sample j takes
        motion j mod ``object_draws``); ``None`` (the default) draws a fresh one per sample.

    Raises
    ------
    InvalidGraspError
        If a standard deviation is not a finite number >= 0, ``samples`` not a whole number
        in its range or ``object_draws`` neither None nor a whole number >= 1.

    Notes
    -----
    Dex-Net's values, :data:`DEXNET`, from BerkeleyAutomation/dex-net at ``cccf933``: its
    configuration ``test/config.yaml`` (``metrics.robust_ferrari_canny``, the only one in the
    repository with these keys), the random variables of
    ``src/dexnet/grasping/random_variables.py`` and the loop of ``robust_grasp_quality.py``:

    * ``gripper_translation`` = 0.005 m: ``sigma_grasp_trans_{x,y,z}: 0.005``;
      ``ParallelJawGraspPoseGaussianRV`` draws the centre from
      ``multivariate_normal(center, sigma_trans_**2)``: the covariance is its square.
    * ``gripper_rotation`` = 0.001 rad: ``sigma_grasp_rot_{x,y,z}: 0.001``, squared the same
      way: the jaw axis becomes ``expm(skew(xi)) axis``; the approach angle is drawn apart, from
      ``norm(approach_angle, sigma_approach_**2)`` with ``sigma_approach_`` 1e-6 by default: kept.
    * ``object_translation`` = 0.01 m, ``object_rotation`` = 0.01 rad:
      ``sigma_obj_trans_{x,y,z}: 0.01`` and ``sigma_obj_rot_{x,y,z}: 0.01``, squared the same way
      in ``GraspableObjectPoseGaussianRV``.
    * ``friction`` = √0.1 ≈ 0.316: ``sigma_friction_coef: 0.1``; ``ParamsGaussianRV`` hands it to
      ``multivariate_normal(friction_coef, 0.1)``, whose second argument is the *covariance*, and
      keeps ``max(draw, 0)``: a negative draw is set to 0, not drawn again (the spread is 0.30
      after that for μ = 0.5). The mean is the metric's ``friction_coef`` (0.5), here the ``mu``
      of :func:`robust_quality`, by default the gripper's (0.5).
    * ``samples`` = 25: ``num_quality_samples: 25``: ``MaxIterTerminationCondition(25)`` over
      ``GaussianUniformAllocationMean``, 25 evaluations.
    * ``object_draws`` = 10: ``obj_uncertainty.num_prealloc_samples: 10``: autolab_core's
      ``RandomVariable`` draws 10 object poses when the quality function is made (once per
      object) and sample j reads pose j mod 10; the gripper and friction draws are fresh
      (``num_prealloc_samples: 0``).

    Examples
    --------
    >>> Perturbation(samples=3).samples
    3
    """

    gripper_translation: float = 0.005
    gripper_rotation: float = 0.001
    object_translation: float = 0.01
    object_rotation: float = 0.01
    friction: float = math.sqrt(DEXNET_SIGMA_FRICTION_COEF)
    samples: int = 25
    object_draws: int | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name not in ("samples", "object_draws"):
                value = real_number(getattr(self, f.name), f.name, minimum=0.0)
                object.__setattr__(self, f.name, value)
        count = whole_number(self.samples, "samples", minimum=1, maximum=MAX_SAMPLES)
        object.__setattr__(self, "samples", count)
        if self.object_draws is not None:
            draws = whole_number(self.object_draws, "object_draws", minimum=1, maximum=10**6)
            object.__setattr__(self, "object_draws", draws)


DEXNET = Perturbation(
    gripper_translation=0.005,
    gripper_rotation=0.001,
    object_translation=0.01,
    object_rotation=0.01,
    friction=math.sqrt(DEXNET_SIGMA_FRICTION_COEF),
    samples=25,
    object_draws=10,
)
"""Dex-Net's robust-quality sampling, each parameter from its configuration and code (listed in
:class:`Perturbation`)."""


def _rotations(rng: np.random.Generator, sigma: float, size: int) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(rng.normal(scale=sigma, size=(size, 3))).as_matrix()


def _object_motions(
    rng: np.random.Generator, perturbation: Perturbation, grasps: int
) -> tuple[np.ndarray, np.ndarray]:
    """The object's rotation and translation for each sample of each grasp (grasp-major)."""
    s, draws = perturbation.samples, perturbation.object_draws
    count = grasps * s if draws is None else draws
    rotations = _rotations(rng, perturbation.object_rotation, count)
    shifts = rng.normal(scale=perturbation.object_translation, size=(count, 3))
    if draws is None:
        return rotations, shifts
    index = np.tile(np.arange(s) % draws, grasps)  # (Dex-Net's preallocated poses, in turn)
    return rotations[index], shifts[index]


def perturbed_friction(
    mu: float, perturbation: Perturbation, rng: np.random.Generator, size: int
) -> np.ndarray:
    r"""``size`` friction coefficients :math:`\max(0, \mu + \sigma_\mu \varepsilon)`.

    Dex-Net's ``ParamsGaussianRV``: a Gaussian draw around ``mu``, a negative one set to 0.
    """
    return np.maximum(0.0, mu + perturbation.friction * rng.normal(size=size))


def perturbed_poses(
    obj: MeshObject, poses: GraspPoses, perturbation: Perturbation, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``samples`` perturbed poses per grasp (grasp-major order), in the object's centred frame.

    The gripper's jaw axis is turned and its approach angle kept, as Dex-Net's
    ``ParallelJawGraspPoseGaussianRV`` does; then the object moves (see the module docstring).
    Returns the centres relative to ``obj.center``, the unit axes and the frames.
    """
    s = perturbation.samples
    m = len(poses) * s
    offsets = np.repeat(poses.centers - obj.center, s, axis=0)
    Rg = _rotations(rng, perturbation.gripper_rotation, m)
    tg = rng.normal(scale=perturbation.gripper_translation, size=(m, 3))
    Ro, to = _object_motions(rng, perturbation, len(poses))
    axes = np.einsum("nij,nj->ni", Rg, np.repeat(poses.axes, s, axis=0))
    frames = grasp_frames(axes, np.repeat(poses.angles, s))
    offsets = offsets + tg
    # the gripper in the frame of the moved object: x -> Ro^T (x - c_o - t_o) + c_o
    RoT = np.transpose(Ro, (0, 2, 1))
    offsets = np.einsum("nij,nj->ni", RoT, offsets - to)
    frames = RoT @ frames
    axes = frames[:, :, 1]
    b0 = reference_directions(axes)
    x = frames[:, :, 0]
    angles = np.arctan2(np.einsum("ij,ij->i", x, np.cross(axes, b0)), np.einsum("ij,ij->i", x, b0))
    frames = grasp_frames(axes, angles)
    return offsets, frames[:, :, 1], frames


def robust_quality(
    obj: MeshObject,
    poses: GraspPoses,
    gripper: ParallelJawGripper,
    *,
    perturbation: Perturbation = DEXNET,
    norm: str = "l1",
    quantile: float = 0.1,
    seed: int = 0,
    mu: float | None = None,
    cone: str = "exact",
    edges: int = 8,
    tol: float = 1e-6,
    caster: RayCaster | None = None,
    **batch: Any,
) -> pd.DataFrame:
    """Robust quality of each grasp: ``robust_mean``, ``robust_q<quantile>``, ``robust_p_fc``.

    Each grasp is perturbed ``perturbation.samples`` times (see :mod:`._robust`), every perturbed
    grasp closed on the mesh again and its Q computed by the exact method in
    :func:`graspopt.quality_many` batches; a perturbed grasp whose jaws find no contact pair has
    Q = 0 and is not force closure.

    Parameters
    ----------
    obj : MeshObject
        The object.
    poses : GraspPoses
        The nominal grasps.
    gripper : ParallelJawGripper
        The gripper (its openings, ``torsion`` and pad, as in :func:`label_grasps`; its ``mu`` is
        the default friction).
    perturbation : Perturbation
        The standard deviations and the number of samples; default :data:`DEXNET`.
    norm : {"l1", "linf"}
        Q1 or Q∞ (per finger for grasps with face contacts); default ``"l1"``.
    quantile : float
        The low quantile reported, between 0 and 1; default 0.1 (the column ``robust_q10``).
    seed : int
        The seed of the one generator of all the perturbations (a whole number >= 0); default 0.
    mu : float, optional
        The nominal friction coefficient (finite, >= 0); default ``gripper.mu``. Each sample's is
        ``mu + friction * N(0, 1)``, clipped at 0.
    cone : {"exact", "pyramid"}
        The friction cone model; default ``"exact"``.
    edges : int
        The number of pyramid generators per contact, used with ``cone="pyramid"``; default 8.
    tol : float
        The exact method's relative tolerance, in [0, 0.1); default 1e-6 (with the retry of
        :func:`label_grasps`).
    caster : RayCaster, optional
        A ray caster built on ``obj``, to reuse; default a new one (engine ``"auto"``).
    **batch
        Passed to :func:`graspopt.quality_many`, as for :func:`label_grasps`.

    Returns
    -------
    pandas.DataFrame
        One row per grasp, in the order of ``poses``, with the columns ``robust_mean`` (the mean
        of Q over the samples), ``robust_qNN`` (its ``quantile``, ``NN`` being
        ``round(100 * quantile)`` on at least two digits), ``robust_p_fc`` (the fraction of
        samples that are force closure), ``robust_samples`` (the number of samples) and
        ``t_robust`` (the wall time per grasp, in seconds).

    Raises
    ------
    InvalidGraspError
        If an argument has the wrong type or value: those of :func:`label_grasps`, and
        ``perturbation`` not a :class:`Perturbation`, ``norm`` not ``"l1"`` or ``"linf"``,
        ``quantile`` outside [0, 1] or ``seed`` not a whole number >= 0 (all checked before
        any sample is drawn).
    """
    import pandas as pd

    start = time.perf_counter()
    check_label_arguments(
        obj,
        poses,
        gripper,
        mu=mu,
        cone=cone,
        edges=edges,
        faces=True,
        tol=tol,
        caster=caster,
        batch=batch,
    )
    instance(perturbation, Perturbation, "perturbation")
    check_option("norm", norm, NORMS)
    q_level = fraction(quantile, "quantile")
    rng = np.random.default_rng(seed_number(seed))
    caster = caster or RayCaster(obj.vertices, obj.faces)
    s = perturbation.samples
    offsets, axes, frames = perturbed_poses(obj, poses, perturbation, rng)
    base_mu = gripper.mu if mu is None else float(mu)
    mus = perturbed_friction(base_mu, perturbation, rng, len(offsets))
    jaws = contacts_in_object_frame(
        obj, caster, offsets, axes, gripper.max_opening, gripper.min_opening
    )
    items = mesh_grasps(obj, jaws, frames, gripper, mu=mus, cone=cone, edges=edges)
    idx = [i for i, m in enumerate(items) if m is not None]
    present = [m for m in items if m is not None]
    q = np.zeros(len(offsets))
    fc = np.zeros(len(offsets), dtype=bool)
    for i, res in zip(idx, mesh_qualities(present, norm, tol, **batch), strict=True):
        q[i], fc[i] = res.value, res.force_closure
    values = q.reshape(len(poses), s)
    closed = fc.reshape(len(poses), s)
    elapsed = time.perf_counter() - start
    label = f"robust_q{round(100 * q_level):02d}"
    return pd.DataFrame(
        {
            "robust_mean": values.mean(axis=1),
            label: np.quantile(values, q_level, axis=1),
            "robust_p_fc": closed.mean(axis=1),
            "robust_samples": s,
            "t_robust": elapsed / max(len(poses), 1),
        }
    )
