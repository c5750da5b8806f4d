r"""Parallel-jaw grasps on 3-D meshes: sampled, closed on the mesh and labelled at dataset scale.

``pip install "graspopt[mesh]"`` (trimesh, python-fcl; Embree ray casting where embreex installs).

================================  ==============================================================
:mod:`._objects`                   a mesh in metres, its centre of mass and characteristic length
:mod:`._raycast`                   first hits of many segments (Embree or NumPy, double precision)
:mod:`._poses`                     grasp poses (centre, axis, approach angle) and their frames
:mod:`._gripper`                   the gripper's boxes and its python-fcl collision check
:mod:`._closing`                   closing the jaws: the contacts of many grasps by one ray query
:mod:`._contact_models`            soft fingers and pad face contacts, as graspopt grasps
:mod:`._critical_friction`         μ*: a closed form for two soft fingers, else a certified bisection
:mod:`._sampler`                   the antipodal sampler, seeded, with rejects by reason
:mod:`._labels`                    Q1, Q∞, force closure and μ* of many grasps
:mod:`._robust`                    robust quality under Gaussian perturbations (Dex-Net's preset)
:mod:`._dataset`                   many objects in parallel; tables to and from Parquet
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

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
