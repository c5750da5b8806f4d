r"""Robust quality: the distribution of Q under Gaussian perturbations of pose and friction.

For each grasp, ``samples`` perturbed grasps are drawn (one seeded generator):

* the gripper: centre :math:`c + \delta_g`, frame :math:`\exp([\xi_g]_\times) R`,
  :math:`\delta_g \sim N(0, \sigma_{g,t}^2 I)`, :math:`\xi_g \sim N(0, \sigma_{g,r}^2 I)`;
* the object: moved by :math:`x \mapsto \exp([\xi_o]_\times)(x - c_o) + c_o + \delta_o` about its
  centre of mass :math:`c_o`; the gripper is expressed in the moved object's frame;
* the friction: :math:`\mu + \sigma_\mu \varepsilon`, clipped at 0.

Each perturbed grasp is closed on the mesh again (one ray query for all of them) and evaluated
with the exact method on the whole batch; a perturbed grasp whose jaws find no contact pair has
Q = 0. The result per grasp: the mean of Q, a low quantile, and the probability of force closure.
:data:`DEXNET` holds Dex-Net's defaults (gripper 5 mm / 0.001 rad, object 1 cm / 0.01 rad,
friction 0.1, 25 samples): lengths are in metres, so load the object in metres.
"""

from __future__ import annotations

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


@dataclass(frozen=True)
class Perturbation:
    r"""Standard deviations of the perturbations (metres, radians) and the number of samples.

    The defaults are Dex-Net's (:data:`DEXNET`).

    Attributes
    ----------
    gripper_translation : float
        :math:`\sigma_{g,t}`, of each coordinate of the gripper's displacement, in metres;
        default 0.005.
    gripper_rotation : float
        :math:`\sigma_{g,r}`, of each coordinate of the gripper's rotation vector, in radians;
        default 0.001.
    object_translation : float
        The same for the object's displacement, in metres; default 0.01.
    object_rotation : float
        The same for the object's rotation vector about its centre of mass, in radians;
        default 0.01.
    friction : float
        :math:`\sigma_\mu`, of the friction coefficient; default 0.1.
    samples : int
        The number of perturbed grasps drawn per grasp (1 .. :data:`MAX_SAMPLES`); default 25.

    Raises
    ------
    InvalidGraspError
        If a standard deviation is not a finite number >= 0, or ``samples`` not a whole number
        in its range.

    Examples
    --------
    >>> Perturbation(samples=3).samples
    3
    """

    gripper_translation: float = 0.005
    gripper_rotation: float = 0.001
    object_translation: float = 0.01
    object_rotation: float = 0.01
    friction: float = 0.1
    samples: int = 25

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name != "samples":
                value = real_number(getattr(self, f.name), f.name, minimum=0.0)
                object.__setattr__(self, f.name, value)
        count = whole_number(self.samples, "samples", minimum=1, maximum=MAX_SAMPLES)
        object.__setattr__(self, "samples", count)


DEXNET = Perturbation()
"""Dex-Net's robust-quality defaults."""


def _rotations(rng: np.random.Generator, sigma: float, size: int) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(rng.normal(scale=sigma, size=(size, 3))).as_matrix()


def perturbed_poses(
    obj: MeshObject, poses: GraspPoses, perturbation: Perturbation, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``samples`` perturbed poses per grasp (grasp-major order), in the object's centred frame.

    Returns the centres relative to ``obj.center``, the unit axes and the frames.
    """
    s = perturbation.samples
    m = len(poses) * s
    frames = np.repeat(poses.frames(), s, axis=0)
    offsets = np.repeat(poses.centers - obj.center, s, axis=0)
    Rg = _rotations(rng, perturbation.gripper_rotation, m)
    tg = rng.normal(scale=perturbation.gripper_translation, size=(m, 3))
    Ro = _rotations(rng, perturbation.object_rotation, m)
    to = rng.normal(scale=perturbation.object_translation, size=(m, 3))
    frames = Rg @ frames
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
    mus = np.maximum(0.0, base_mu + perturbation.friction * rng.normal(size=len(offsets)))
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
