r"""The MuJoCo scene of a grasp trial: the object, the parallel-jaw gripper, and the solver options.

* **Object**: a free body in its mesh frame (the world frame is the object's frame as loaded;
  gravity is :math:`-z` of it), its collision geoms the convex parts (:mod:`._decomposition`),
  its mass the density times its volume and its inertia that of the mesh (trimesh's volume
  integrals): of the mesh itself when it is watertight with a positive volume, else of the union
  of its convex parts (an open scan has no volume of its own; overlaps of parts count twice).
* **Gripper** (:class:`graspopt.mesh.ParallelJawGripper`): a palm on a free joint, welded to a
  mocap body that the protocol moves, and two fingers on prismatic joints along the closing axis,
  their boxes those of :meth:`~graspopt.mesh.ParallelJawGripper.boxes` (the collision model of
  the labels). Each finger has a motor (the grip force) and joint damping (the closing speed). The
  gripper is compensated for gravity and does not collide with itself.
* **Friction**: every contact between the object and the gripper has the friction μ of the
  label (MuJoCo takes the larger of two geoms' coefficients; both are μ), three dimensions
  (sliding friction only: the torsion a pad resists comes from its several contact points).

The palm's frame is the grasp frame :math:`[x, a, x \times a]` at the grasp centre
(:mod:`graspopt.mesh._poses`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._optional import optional_import
from ..core._arrays import FloatArray
from ..errors import InvalidGeometryError
from ..mesh._gripper import ParallelJawGripper
from ..mesh._objects import MeshObject
from ._decomposition import ConvexParts
from ._settings import Physics, Protocol

OBJECT_GROUP, GRIPPER_GROUP = 1, 2
"""Collision bits: the object's geoms collide with the gripper's only (contype/conaffinity)."""

PALM_MASS_RATIO = 4.0
"""The palm weighs this many times a finger."""


@dataclass(frozen=True)
class MassProperties:
    """Mass (kg), centre of mass (m, object frame), inertia about it (kg m², object axes).

    ``source`` is ``"mesh"`` (a watertight mesh's own volume) or ``"convex parts"``.
    """

    mass: float
    center: FloatArray
    inertia: FloatArray
    volume: float
    source: str


def mass_properties(obj: MeshObject, parts: ConvexParts, density: float) -> MassProperties:
    """The object's mass and inertia at ``density`` (see :mod:`._scene`)."""
    trimesh = optional_import("trimesh", "the mass of a simulated object")
    mesh, source = obj.mesh, "mesh"
    if not (obj.watertight and float(obj.mesh.volume) > 0):
        pieces = [
            trimesh.Trimesh(v, f, process=False)
            for v, f in zip(parts.vertices, parts.faces, strict=True)
        ]
        mesh, source = trimesh.util.concatenate(pieces), "convex parts"
    volume = float(mesh.volume)
    if not volume > 0:
        raise InvalidGeometryError(f"{obj.name!r} has no volume to give it a mass")
    mesh = mesh.copy()
    mesh.density = density
    props = mesh.mass_properties
    return MassProperties(
        float(props["mass"]),
        np.asarray(props["center_mass"], dtype=float),
        np.asarray(props["inertia"], dtype=float),
        volume,
        source,
    )


def _num(value: Any) -> str:
    return f"{float(value):.17g}"


def _numbers(values: Any) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(values))


def _options(physics: Physics) -> str:
    flag = '<flag multiccd="enable"/>' if physics.multiccd else ""
    return (
        f'<option timestep="{_num(physics.timestep)}" cone="{physics.cone}" '
        f'impratio="{_num(physics.impratio)}" integrator="{physics.integrator}" '
        f'solver="{physics.solver}" iterations="{physics.iterations}" '
        f'tolerance="{_num(physics.tolerance)}" gravity="0 0 0">{flag}</option>'
    )


def _object_xml(
    parts: ConvexParts, props: MassProperties, mu: float, margin: float
) -> tuple[str, str]:
    assets = "".join(
        f'<mesh name="part{k}" vertex="{_numbers(v)}" face="{" ".join(map(str, np.ravel(f)))}"/>'
        for k, (v, f) in enumerate(zip(parts.vertices, parts.faces, strict=True))
    )
    inertia = props.inertia
    full = [
        inertia[0, 0],
        inertia[1, 1],
        inertia[2, 2],
        inertia[0, 1],
        inertia[0, 2],
        inertia[1, 2],
    ]
    geoms = "".join(
        f'<geom name="object{k}" type="mesh" mesh="part{k}" friction="{_num(mu)} 0 0" condim="3" '
        f'margin="{_num(margin)}" contype="{OBJECT_GROUP}" conaffinity="{GRIPPER_GROUP}"/>'
        for k in range(len(parts))
    )
    body = (
        '<body name="object"><freejoint name="object"/>'
        f'<inertial pos="{_numbers(props.center)}" mass="{_num(props.mass)}" '
        f'fullinertia="{_numbers(full)}"/>{geoms}</body>'
    )
    return assets, body


def _box_inertia(mass: float, extents: FloatArray) -> str:
    x, y, z = extents
    return _numbers(
        [mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12]
    )


def _gripper_xml(gripper: ParallelJawGripper, protocol: Protocol, mu: float, margin: float) -> str:
    (f_ext, f1), (_, f2), (p_ext, p_centre) = gripper.boxes()
    m = protocol.gripper_mass
    palm_mass = PALM_MASS_RATIO * m
    damping = protocol.grip_force / protocol.close_speed
    travel = gripper.max_opening / 2
    collide = (
        f'contype="{GRIPPER_GROUP}" conaffinity="{OBJECT_GROUP}" condim="3" margin="{_num(margin)}"'
    )

    def finger(name: str, centre: FloatArray, axis: str) -> str:
        return (
            f'<body name="{name}" pos="{_numbers(centre)}" gravcomp="1">'
            f'<joint name="{name}" type="slide" axis="{axis}" range="0 {_num(travel)}" '
            f'damping="{_num(damping)}" armature="0.001"/>'
            f'<inertial pos="0 0 0" mass="{_num(m)}" diaginertia="{_box_inertia(m, f_ext)}"/>'
            f'<geom name="{name}" type="box" size="{_numbers(f_ext / 2)}" friction="{_num(mu)} 0 0" '
            f"{collide}/></body>"
        )

    return (
        '<body name="target" mocap="true"/>'
        '<body name="palm" gravcomp="1"><freejoint name="palm"/>'
        f'<inertial pos="{_numbers(p_centre)}" mass="{_num(palm_mass)}" '
        f'diaginertia="{_box_inertia(palm_mass, p_ext)}"/>'
        f'<geom name="palm" type="box" size="{_numbers(p_ext / 2)}" pos="{_numbers(p_centre)}" '
        f'friction="{_num(mu)} 0 0" {collide}/>'
        f"{finger('finger1', f1, '0 1 0')}{finger('finger2', f2, '0 -1 0')}</body>"
    )


def scene_xml(
    obj: MeshObject,
    parts: ConvexParts,
    gripper: ParallelJawGripper,
    mu: float,
    physics: Physics,
    protocol: Protocol,
) -> tuple[str, MassProperties]:
    """The MJCF text of the trial's scene, and the object's mass properties."""
    props = mass_properties(obj, parts, protocol.density)
    assets, body = _object_xml(parts, props, mu, physics.margin)
    fmax = protocol.grip_force
    return (
        '<mujoco model="graspopt-trial"><compiler angle="radian" inertiafromgeom="false"/>'
        f"{_options(physics)}"
        f'<default><geom solref="{_num(physics.contact_timeconst)} 1"/></default>'
        f"<asset>{assets}</asset>"
        f"<worldbody>{body}{_gripper_xml(gripper, protocol, mu, physics.margin)}</worldbody>"
        '<equality><weld body1="palm" body2="target" solref="0.01 1"/></equality>'
        "<actuator>"
        f'<motor name="finger1" joint="finger1" ctrlrange="0 {_num(fmax)}"/>'
        f'<motor name="finger2" joint="finger2" ctrlrange="0 {_num(fmax)}"/>'
        "</actuator></mujoco>"
    ), props


def compile_scene(xml: str) -> Any:
    """The compiled :class:`mujoco.MjModel` of an MJCF text (a MuJoCo error becomes a typed one)."""
    mujoco = optional_import("mujoco", "a simulated grasp trial")
    try:
        return mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:  # MuJoCo's compiler errors (a degenerate mesh part, ...)
        raise InvalidGeometryError(f"MuJoCo could not build the trial's scene: {exc}") from exc
