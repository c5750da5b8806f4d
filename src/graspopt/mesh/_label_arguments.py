"""The argument checks of the labelling functions, made before any ray is cast.

:func:`~graspopt.mesh.label_grasps` and :func:`~graspopt.mesh.robust_quality` take the same
object, poses, gripper, contact model and batch options; :func:`check_label_arguments` checks
them all, so that a bad one is a typed error naming it instead of a table of NaN (the labels
record a grasp whose evaluation fails rather than stopping).
"""

from __future__ import annotations

from typing import Any

from ..core._arrays import check_option, real_number, whole_number
from ..core._grasp import MAX_EDGES, MIN_SPATIAL_EDGES
from ..errors import InvalidGraspError
from ._checks import batch_options, flag, friction, instance, same_mesh
from ._contact_models import CONES
from ._gripper import ParallelJawGripper
from ._objects import MeshObject
from ._poses import GraspPoses
from ._raycast import RayCaster

MAX_TOL = 0.1
"""The labels' tolerance is below this: a grasp that does not converge is computed again at
``10 * tol``, which must still be a tolerance (below 1)."""


def check_label_arguments(
    obj: Any,
    poses: Any,
    gripper: Any,
    *,
    mu: Any,
    cone: Any,
    edges: Any,
    faces: Any,
    tol: Any,
    caster: Any,
    batch: dict[str, Any],
) -> None:
    """Raise an :class:`~graspopt.InvalidGraspError` naming the first bad argument, if any."""
    instance(obj, MeshObject, "obj")
    instance(poses, GraspPoses, "poses")
    instance(gripper, ParallelJawGripper, "gripper")
    if mu is not None:
        friction(mu)
    check_option("cone", cone, CONES)
    whole_number(edges, "edges", minimum=MIN_SPATIAL_EDGES, maximum=MAX_EDGES)
    flag(faces, "faces")
    if not real_number(tol, "tol", minimum=0.0) < MAX_TOL:
        raise InvalidGraspError(
            f"tol={tol}: the labels' tolerance must be in [0, {MAX_TOL}) (a grasp that does not "
            "converge is computed again at 10 * tol, which must stay below 1)"
        )
    if caster is not None:
        same_mesh(instance(caster, RayCaster, "caster"), obj, "caster")
    batch_options(batch)


def numeric_pose_columns(table: Any, columns: list[str]) -> None:
    """Raise unless ``table`` is a DataFrame whose ``columns`` present hold numbers (not bools)."""
    import pandas as pd

    instance(table, pd.DataFrame, "table")
    present = [c for c in columns if c in table.columns]
    flags = [c for c in present if table[c].dtype.kind == "b"]
    if flags:
        raise InvalidGraspError(f"the grasp table's pose column {flags[0]!r} holds booleans")
    try:
        table[present].to_numpy(dtype=float)
    except (ValueError, TypeError) as exc:
        raise InvalidGraspError(
            f"the grasp table's pose columns must hold numbers ({type(exc).__name__}: {exc})"
        ) from None
