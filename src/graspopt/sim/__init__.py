r"""Simulated grasp trials in MuJoCo: does the label predict whether the grasp holds.

``pip install "graspopt[sim]"`` (mujoco, coacd, and the mesh extra's trimesh).

================================  ==============================================================
:mod:`._settings`                  MuJoCo's solver settings and the trial protocol, stated
:mod:`._decomposition`             the object's convex parts (CoACD), cached per object
:mod:`._scene`                     the scene: object, parallel-jaw gripper, mocap-driven palm
:mod:`._trial`                     one trial: place, close, lift, hold, shake; held and slip
:mod:`._simulate`                  many grasps of one object; the timestep-halving check
:mod:`._dataset`                   a grasp table in parallel, joined to its labels by grasp id
:mod:`._prediction`                how well a label predicts the outcome: ROC AUC, precision, CIs
================================  ==============================================================

It sits beside :mod:`graspopt.mesh`, on top of it: it uses the mesh's objects, poses and gripper,
and nothing below imports it.
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
