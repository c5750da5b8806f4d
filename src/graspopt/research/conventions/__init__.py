r"""Other tools' conventions, modelled so that graspopt reproduces their wrench sets and numbers.

Hull-based tools compute the same measure as graspopt, :math:`Q = \min_{\|u\|=1} h_W(u)`, on
wrench sets they build with their own choices: the friction pyramid's orientation about the
normal, its edges, how torques are scaled and about which point, cosine weights, extra torsion
wrenches; and around Q they have rules of their own (−1 or 0 without force closure, a slip
check, a distance reported as Q). Each preset models one tool from its source code and is
checked element by element against the tool's own wrenches:

============  =================================================================================
preset        module
============  =================================================================================
``graspopt``  :mod:`~._native`: graspopt's own :class:`~graspopt.Grasp` fields; 0 without closure
``graspit``   :mod:`~._graspit`: GraspIt!'s ``QualEpsilon`` (L1 and L∞)
``dexnet``    :mod:`~._dexnet`: Dex-Net's ``ferrari_canny_L1``
============  =================================================================================

:func:`build` turns a grasp description (the fields of a validation-table row) into a
:class:`ToolGrasp`: graspopt's grasp and force set — ``graspopt.quality`` on them is the Q of the
tool's wrench set — and the tool's own wrench list, in the tool's order.
``preset.tool_number(tool, result)`` is what the tool reports.

Examples
--------
>>> import graspopt
>>> tool = build([[0.03, 0, 0], [-0.03, 0, 0.01], [0, 0.03, -0.01], [0, -0.03, 0]],
...              [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], 0.8,
...              convention="dexnet", torque_scaling=20.0, center=[0, 0, 0])
>>> grasp, force_set = tool
>>> tool.wrenches.shape, grasp.lam
((32, 6), 400.0)
>>> result = graspopt.quality(grasp, force_set)
>>> get_convention("dexnet").tool_number(tool, result).value == result.value
True
"""

from __future__ import annotations

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
