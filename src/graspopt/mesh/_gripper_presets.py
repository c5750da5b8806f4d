"""The grippers of other datasets, as :class:`~._gripper.ParallelJawGripper` presets.

graspopt's gripper is two finger boxes and a palm box (:mod:`._gripper`); each preset takes the
dimensions the dataset's own code or files state, and says where a box only approximates its
model:

``default``
    graspopt's defaults: an 85 mm-stroke gripper (the opening of Dex-Net's ``robotiq_85``).
``graspnet``
    GraspNet-1Billion's collision model (graspnetAPI ``collision_detection``): height 0.02 m
    (``finger_width``), finger width 0.01 m along the closing axis (``finger_thickness``),
    ``depth_base`` 0.02 m behind the fingers (``palm_depth``), fingers as long as the largest
    label depth, 0.04 m, openings up to 0.1 m; μ 0.4, the friction its AP is most often quoted
    at. (GraspNet's fingers reach ``depth`` in front of its gripper origin and ``depth_base``
    behind it; graspopt's are centred on the closing line.)
``franka``
    ACRONYM's Franka hand (``acronym_tools.create_gripper_marker``): fingers at ±0.041 m (an
    opening of 0.082 m), their pads from 0.066 m to 0.112 m along the approach (0.046 m long),
    the hand 0.066 m deep behind them.
``dexnet``
    Dex-Net's default ``yumi_metal_spline`` (``data/grippers/.../params.json``): openings up to
    0.05 m (its boxes are graspopt's defaults: Dex-Net's params give no finger dimensions).
"""

from __future__ import annotations

from ..core._arrays import bounded_repr
from ..errors import InvalidGraspError
from ._gripper import ParallelJawGripper

GRIPPER_PRESETS: dict[str, ParallelJawGripper] = {
    "default": ParallelJawGripper(),
    "graspnet": ParallelJawGripper(
        max_opening=0.1,
        finger_length=0.04,
        finger_width=0.02,
        finger_thickness=0.01,
        palm_depth=0.02,
        mu=0.4,
    ),
    "franka": ParallelJawGripper(
        max_opening=0.082,
        finger_length=0.046,
        finger_width=0.02,
        finger_thickness=0.01,
        palm_depth=0.066,
    ),
    "dexnet": ParallelJawGripper(max_opening=0.05),
}
"""The presets by name (see the module docstring for their sources)."""


def gripper_preset(name: str) -> ParallelJawGripper:
    """The preset gripper ``name``.

    Parameters
    ----------
    name : str
        One of :data:`GRIPPER_PRESETS`.

    Returns
    -------
    ParallelJawGripper
        The preset.

    Raises
    ------
    InvalidGraspError
        If ``name`` is not a preset (the message lists them).
    """
    if not isinstance(name, str) or name not in GRIPPER_PRESETS:
        raise InvalidGraspError(
            f"unknown gripper {bounded_repr(name)}; choose one of {', '.join(map(repr, GRIPPER_PRESETS))}"
        )
    return GRIPPER_PRESETS[name]


__all__ = ["GRIPPER_PRESETS", "gripper_preset"]
