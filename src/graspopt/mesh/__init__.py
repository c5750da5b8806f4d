r"""Parallel-jaw grasps on 3-D meshes: sampled, closed on the mesh and labelled at dataset scale.

``pip install "graspopt[mesh]"`` (trimesh, python-fcl; Embree ray casting where embreex installs).

================================  ==============================================================
:mod:`.objects`                   a mesh in metres, its centre of mass and characteristic length
:mod:`.raycast`                   first hits of many segments (Embree or NumPy, double precision)
:mod:`.poses`                     grasp poses (centre, axis, approach angle) and their frames
:mod:`.gripper`                   the gripper's boxes and its python-fcl collision check
:mod:`.closing`                   closing the jaws: the contacts of many grasps by one ray query
:mod:`.contact_models`            soft fingers and pad face contacts, as graspopt grasps
:mod:`.critical_friction`         μ*: a closed form for two soft fingers, else a certified bisection
:mod:`.sampler`                   the antipodal sampler, seeded, with rejects by reason
:mod:`.labels`                    Q1, Q∞, force closure and μ* of many grasps
:mod:`.robust`                    robust quality under Gaussian perturbations (Dex-Net's preset)
:mod:`.dataset`                   many objects in parallel; tables to and from Parquet
================================  ==============================================================

>>> import trimesh
>>> from graspopt.mesh import load_object, ParallelJawGripper, sample_grasps, label_grasps
>>> box = load_object(trimesh.creation.box([0.04, 0.06, 0.05]), name="box")
>>> found = sample_grasps(box, ParallelJawGripper(), 20, seed=0)
>>> table = label_grasps(box, found.poses, ParallelJawGripper())
>>> bool(table.force_closure.all()), len(table)
(True, 20)
"""

from __future__ import annotations

from .closing import JawContacts, close_jaws
from .contact_models import MeshGrasp, PerFinger, mesh_grasps
from .critical_friction import antipodal_mu, bisection_mu_star, soft_pair_mu_star
from .dataset import LabelJob, label_objects, read_table, run_job, write_table
from .gripper import CollisionChecker, ParallelJawGripper
from .labels import label_grasps, poses_frame, poses_from_frame
from .objects import MeshObject, load_object
from .poses import GraspPoses, grasp_frames
from .raycast import RayCaster, embree_available
from .robust import DEXNET, Perturbation, robust_quality
from .sampler import SampleResult, sample_grasps

__all__ = [
    "DEXNET",
    "CollisionChecker",
    "GraspPoses",
    "JawContacts",
    "LabelJob",
    "MeshGrasp",
    "MeshObject",
    "ParallelJawGripper",
    "PerFinger",
    "Perturbation",
    "RayCaster",
    "SampleResult",
    "antipodal_mu",
    "bisection_mu_star",
    "close_jaws",
    "embree_available",
    "grasp_frames",
    "label_grasps",
    "label_objects",
    "load_object",
    "mesh_grasps",
    "poses_frame",
    "poses_from_frame",
    "read_table",
    "robust_quality",
    "run_job",
    "sample_grasps",
    "soft_pair_mu_star",
    "write_table",
]
