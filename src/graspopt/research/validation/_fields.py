"""The validation-table schema: the fields, what they mean, and the tools' names for them.

graspopt's grasp-file schema (:mod:`graspopt.io`: the fields of :meth:`graspopt.Grasp.to_dict`
plus ``id`` and ``normals_point``) is a subset, so a grasp file is a validation table without
``reported_q``. The tools' own names (Dex-Net's configuration keys and ``Contact3D`` attributes,
GraspIt!'s member names) are accepted as aliases; a field of neither kind is kept with its row
and reported, never fatal.
"""

from __future__ import annotations

FIELDS: dict[str, str] = {
    "id": "the grasp's name (default: its row number)",
    "source": "the tool that computed reported_q: graspit, dexnet, graspopt or any name; a "
    "modelled tool's preset fills the fields a row leaves out",
    "reported_q": "the Q the tool reported",
    "points": "contact points, (n, 3), or (n, 2) for the graspopt preset and for GraspIt!'s "
    "planar wrench space (fx, fy, tz)",
    "normals": "contact normals, same shape",
    "normals_point": "in or out (default: the tool's; Dex-Net stores outward normals)",
    "mu": "friction, one number or one per contact",
    "norm": "l1 or linf (GraspIt!'s 'L1 Norm' and 'LInfinity Norm' too); default l1",
    "edges": "friction-pyramid edges (default 8)",
    "contact": "graspopt's contact model: hard (default), soft or frictionless",
    "cone": "graspopt's cone: pyramid (default) or exact",
    "torsion": "graspopt's soft-contact torsion coefficient",
    "lam": "graspopt's torque weight λ (a number or 'auto')",
    "tangent": "each contact's first tangent t1, (n, 3): overrides the frame rule",
    "frame": "the tangent-frame rule: graspopt, graspit, dexnet or x_projection (default: "
    "the tool's)",
    "torque": "lambda, max_radius, scaling or none (default: the tool's)",
    "torque_scaling": "Dex-Net's torque_scaling (default: 1 / median of the bounding box's max)",
    "max_radius": "GraspIt!'s maxRadius (default: the largest vertex distance from the centre)",
    "center": "the torque reference point: GraspIt!'s CoG, Dex-Net's mesh.center_of_mass",
    "vertices": "the object's vertices, (k, 3): for maxRadius, the CoG and the bounding box",
    "faces": "the object's faces (lists of vertex indices): for GraspIt!'s default CoG",
    "bounding_box_max": "the upper corner of the mesh's bounding box (Dex-Net's fallback scaling)",
    "cosine_weighted": "true/false: edges times the cosine of the closing direction (default: "
    "Dex-Net's, when approach is given)",
    "cosine": "per-contact cosine factors (instead of approach)",
    "approach": "per-contact closing directions, Dex-Net's in_direction, (n, 3)",
    "slip_check": "true/false: Dex-Net's slip check (default: when approach is given)",
    "soft_fingers": "true/false: Dex-Net's soft-finger torsion wrenches",
    "finger_radius": "Dex-Net's finger_radius for soft fingers (default 0.005)",
    "wrench_norm_thresh": "Dex-Net's wrench_norm_thresh (default 1e-3)",
}
"""Every field of the schema and its meaning."""

ALIASES: dict[str, str] = {
    # Dex-Net (configuration keys, Contact3D and mesh attributes, database metric names)
    "friction_coef": "mu",
    "num_cone_faces": "edges",
    "in_direction": "approach",
    "in_directions": "approach",
    "center_of_mass": "center",
    "ferrari_canny": "reported_q",
    "ferrari_canny_l1": "reported_q",
    "contact_points": "points",
    "contact_normals": "normals",
    # GraspIt! (member names)
    "cog": "center",
    "maxradius": "max_radius",
    "tangentx": "tangent",
    "cof": "mu",
    "scof": "mu",
    "numfrictionedges": "edges",
    "num_friction_edges": "edges",
    "gws": "norm",
    "gws_type": "norm",
    "epsilon": "reported_q",
    "epsilon_quality": "reported_q",
    "qualepsilon": "reported_q",
    # common spellings
    "quality": "reported_q",
    "reported": "reported_q",
    "q": "reported_q",
    "friction": "mu",
    "closing_direction": "approach",
    "closing_directions": "approach",
    "centre": "center",
    "com": "center",
    "triangles": "faces",
    "bbox_max": "bounding_box_max",
    "tool": "source",
    "name": "id",
    "grasp_id": "id",
}
"""Other tools' field names, lower-cased, and the schema field each means."""

CONFIG_FIELDS: dict[str, str] = {
    "quality_method": "Dex-Net's metric: ferrari_canny_L1 is the one modelled",
}
"""Fields that say how a tool was configured: checked, not passed to a preset."""

REQUIRED = ("points", "normals")
"""Fields every row needs (``reported_q`` too, for validation)."""

__all__ = ["ALIASES", "CONFIG_FIELDS", "FIELDS", "REQUIRED"]
