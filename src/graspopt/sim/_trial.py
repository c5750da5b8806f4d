r"""Simulated grasp trials in MuJoCo: one scene per object, one trial per grasp pose.

:class:`TrialRunner` compiles the scene of :mod:`._scene` once and runs the protocol of
:class:`~._settings.Protocol` for each pose: reset, place the open gripper at the pose
(gravity off), close, switch gravity on, lift, hold, shake; then read the outcome
(:class:`TrialOutcome`). MuJoCo is deterministic, and the shake's random directions come from
``numpy.random.default_rng([seed, index])``, so a trial gives the same outcome for the same seed
and grasp index, in any process and in any order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import FloatArray
from ..mesh._gripper import ParallelJawGripper
from ..mesh._objects import MeshObject
from ._decomposition import ConvexParts
from ._scene import MassProperties, compile_scene, scene_xml
from ._settings import Physics, Protocol

GRAVITY = 9.81
"""m/s², along :math:`-z` of the object's frame."""


@dataclass(frozen=True)
class TrialOutcome:
    """What one trial found.

    Attributes
    ----------
    held : bool
        The object touches both fingers at the end of the trial.
    slip : float
        Metres the object's centre of mass moved in the palm's frame, from the end of the closing
        to the end of the trial (NaN if the fingers closed on nothing).
    slip_angle : float
        Radians the object turned in the palm's frame over the same time.
    gripped : bool
        The object touched both fingers at the end of the closing.
    width : float
        Metres between the pads at the end of the closing.
    initial_contact : bool
        The open gripper touched the object where it was placed (the pose is not collision-free
        in MuJoCo's model: a margin, or the convex parts are larger than the mesh).
    """

    held: bool
    slip: float
    slip_angle: float
    gripped: bool
    width: float
    initial_contact: bool


def _quat(mujoco: Any, matrix: FloatArray) -> FloatArray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(matrix, dtype=float).ravel())
    return q


def _min_jerk(tau: FloatArray) -> FloatArray:
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def _unit_vectors(rng: np.random.Generator, n: int) -> FloatArray:
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _rotations(axis: FloatArray, angles: FloatArray) -> FloatArray:
    """Rotation matrices about one unit axis by each angle (Rodrigues)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


class TrialRunner:
    """The trial scene of one object and gripper, compiled once, run for many poses.

    Parameters
    ----------
    obj : MeshObject
        The object, in metres.
    parts : ConvexParts
        Its convex parts (:func:`~._decomposition.convex_parts`).
    gripper : ParallelJawGripper
        The gripper, opened to ``max_opening`` at the start of each trial.
    mu : float
        The friction coefficient of every object–gripper contact.
    physics : Physics
        MuJoCo's settings.
    protocol : Protocol
        What a trial does.
    """

    def __init__(
        self,
        obj: MeshObject,
        parts: ConvexParts,
        gripper: ParallelJawGripper,
        mu: float,
        physics: Physics,
        protocol: Protocol,
    ) -> None:
        self._mujoco = optional_import("mujoco", "a simulated grasp trial")
        self.physics, self.protocol, self.gripper = physics, protocol, gripper
        xml, self.mass = scene_xml(obj, parts, gripper, mu, physics, protocol)
        self.model = compile_scene(xml)
        self.data = self._mujoco.MjData(self.model)
        m = self.model
        name = self._mujoco.mj_name2id
        body, geom, joint = (
            self._mujoco.mjtObj.mjOBJ_BODY,
            self._mujoco.mjtObj.mjOBJ_GEOM,
            self._mujoco.mjtObj.mjOBJ_JOINT,
        )
        self._object = name(m, body, "object")
        self._palm = name(m, body, "palm")
        self._object_geoms = {name(m, geom, f"object{k}") for k in range(len(parts))}
        self._fingers = (name(m, geom, "finger1"), name(m, geom, "finger2"))
        self._gripper_geoms = {*self._fingers, name(m, geom, "palm")}
        self._finger_qpos = tuple(
            int(m.jnt_qposadr[name(m, joint, f)]) for f in ("finger1", "finger2")
        )
        self._palm_qpos = int(m.jnt_qposadr[name(m, joint, "palm")])

    @property
    def mass_properties(self) -> MassProperties:
        """The object's mass, centre of mass and inertia in the scene."""
        return self.mass

    def _steps(self, seconds: float) -> int:
        return max(1, round(seconds / self.physics.timestep))

    def _touching(self) -> tuple[bool, bool, bool]:
        """(finger 1, finger 2, any gripper geom) in contact with the object."""
        d = self.data
        touched: set[int] = set()
        for k in range(d.ncon):
            c = d.contact[k]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self._object_geoms:
                touched.add(g2)
            elif g2 in self._object_geoms:
                touched.add(g1)
        return (
            self._fingers[0] in touched,
            self._fingers[1] in touched,
            bool(touched & self._gripper_geoms),
        )

    def _relative_pose(self) -> tuple[FloatArray, FloatArray]:
        d = self.data
        rp = d.xmat[self._palm].reshape(3, 3)
        ro = d.xmat[self._object].reshape(3, 3)
        return rp.T @ (d.xipos[self._object] - d.xpos[self._palm]), rp.T @ ro

    def _trajectory(
        self, center: FloatArray, frame: FloatArray, rng: np.random.Generator
    ) -> tuple[FloatArray, FloatArray]:
        """The palm's positions and orientations (as matrices) at each step after the closing."""
        p, dt = self.protocol, self.physics.timestep
        up = np.array([0.0, 0.0, 1.0])
        n_lift, n_hold, n_tug = (
            self._steps(p.lift_time),
            self._steps(p.hold_time),
            self._steps(p.tug_time),
        )
        lift = _min_jerk(np.arange(1, n_lift + 1) / n_lift)
        top = center + p.lift_height * up
        positions = [center + p.lift_height * lift[:, None] * up, np.repeat(top[None], n_hold, 0)]
        frames = [np.repeat(frame[None], n_lift + n_hold, 0)]
        wave = np.sin(2 * np.pi * np.arange(1, n_tug + 1) * dt / p.tug_time)
        for u in _unit_vectors(rng, p.tugs):
            positions.append(top + p.shake_distance * wave[:, None] * u)
            frames.append(np.repeat(frame[None], n_tug, 0))
        for axis in _unit_vectors(rng, p.tugs):
            positions.append(np.repeat(top[None], n_tug, 0))
            frames.append(_rotations(axis, p.shake_angle * wave) @ frame)
        return np.concatenate(positions), np.concatenate(frames)

    def run(self, center: FloatArray, frame: FloatArray, rng: np.random.Generator) -> TrialOutcome:
        """One trial of the grasp at ``center`` with grasp frame ``frame`` (object frame).

        Parameters
        ----------
        center : ndarray, shape (3,)
            The grasp centre, in metres.
        frame : ndarray, shape (3, 3)
            The grasp frame [x, a, x × a] (a proper rotation).
        rng : numpy.random.Generator
            The source of the shake's directions.

        Returns
        -------
        TrialOutcome
            The outcome.
        """
        mj, m, d, p = self._mujoco, self.model, self.data, self.protocol
        mj.mj_resetData(m, d)
        q = _quat(mj, frame)
        d.qpos[self._palm_qpos : self._palm_qpos + 3] = center
        d.qpos[self._palm_qpos + 3 : self._palm_qpos + 7] = q
        d.mocap_pos[0], d.mocap_quat[0] = center, q
        m.opt.gravity[:] = 0.0
        mj.mj_forward(m, d)
        initial = self._touching()[2]
        d.ctrl[:] = p.grip_force
        mj.mj_step(m, d, nstep=self._steps(p.close_time))
        f1, f2, _ = self._touching()
        gripped = f1 and f2
        travel = d.qpos[self._finger_qpos[0]] + d.qpos[self._finger_qpos[1]]
        width = max(0.0, float(self.gripper.max_opening - travel))  # (soft joint limits overshoot)
        start_pos, start_rot = self._relative_pose()
        m.opt.gravity[:] = (0.0, 0.0, -GRAVITY)
        positions, frames = self._trajectory(center, frame, rng)
        quats = np.array([_quat(mj, r) for r in frames])
        for pos, quat in zip(positions, quats, strict=True):
            d.mocap_pos[0], d.mocap_quat[0] = pos, quat
            mj.mj_step(m, d)
        f1, f2, _ = self._touching()
        end_pos, end_rot = self._relative_pose()
        turn = np.clip((np.trace(start_rot.T @ end_rot) - 1) / 2, -1.0, 1.0)
        return TrialOutcome(
            held=bool(f1 and f2),
            slip=float(np.linalg.norm(end_pos - start_pos)) if gripped else float("nan"),
            slip_angle=float(np.arccos(turn)) if gripped else float("nan"),
            gripped=bool(gripped),
            width=width,
            initial_contact=bool(initial),
        )
