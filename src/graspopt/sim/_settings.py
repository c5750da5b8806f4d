r"""The settings of a simulated grasp trial: MuJoCo's solver (:class:`Physics`) and the protocol.

Every number that decides an outcome is a field here, with its unit, so a table of outcomes can
say how it was made (:meth:`Physics.as_dict`, :meth:`Protocol.as_dict`).

**Physics** (MuJoCo's ``<option>``; the reasons for each value are in :class:`Physics`): a
2 ms step with the ``implicitfast`` integrator and the Newton solver, **elliptic** friction cones
(the Coulomb cone itself, not a pyramid), ``impratio`` 10 (friction ten times stiffer than the
normal direction, so a grasp inside its cone does not creep), contacts with a 4 ms time
constant (stiff enough that a firm grip does not sink into a light object), a contact margin of
0.5 mm, and
MuJoCo's multi-point convex collisions (``multiccd``), so that a pad pressed on a face touches it
at several points, as a pad does.

**Protocol** (in the spirit of ACRONYM's and GraspDataGen's): the open gripper is placed at the
pose with gravity off; the fingers close, each pushing with ``grip_force`` (the force limit), for
``close_time``; gravity is switched on (:math:`-z` of the object's mesh frame) and the palm
lifts by ``lift_height`` over ``lift_time`` (a smooth, minimum-jerk profile), then holds for
``hold_time``; then it shakes: ``tugs`` linear tugs along random directions, each a full sine
period of amplitude ``shake_distance`` in ``tug_time``, and as many angular tugs about random
axes through the grasp centre, of amplitude ``shake_angle``. The directions come from the seed.
The grasp **holds** when the object still touches both fingers at the end; ``slip`` is how far
the object's centre moved in the palm's frame from the end of the closing to the end.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from ..core._arrays import check_option, real_number, whole_number

CONES = ("elliptic", "pyramidal")
INTEGRATORS = ("implicitfast", "Euler", "implicit", "RK4")
SOLVERS = ("Newton", "CG", "PGS")

MAX_TIMESTEP = 0.01
"""Seconds: a step longer than this cannot resolve a finger's contact (MuJoCo's default is 2 ms)."""

MAX_STEPS = 2_000_000
"""The most steps one trial may take (a protocol longer than this at its step is refused)."""


def _positive(value: Any, name: str, upper: float | None = None) -> float:
    number = real_number(value, name, positive=True)
    if upper is not None and number > upper:
        raise _too_large(name, number, upper)
    return number


def _non_negative(value: Any, name: str, upper: float | None = None) -> float:
    number = real_number(value, name, minimum=0.0)
    if upper is not None and number > upper:
        raise _too_large(name, number, upper)
    return number


def _too_large(name: str, number: float, upper: float) -> Exception:
    from ..errors import InvalidGraspError

    return InvalidGraspError(f"{name} must be at most {upper:g}, got {number:g}")


@dataclass(frozen=True)
class Physics:
    r"""MuJoCo's solver settings for a grasp trial (its ``<option>`` element, and the contacts').

    Attributes
    ----------
    timestep : float
        Seconds per step; default 0.002 (MuJoCo's default). :func:`timestep_check` runs the
        same trials at half of it.
    cone : {"elliptic", "pyramidal"}
        The friction cone; default ``"elliptic"``: MuJoCo's elliptic cone is the Coulomb cone
        :math:`\|f_t\| \le \mu f_n` that the labels' exact cone uses.
    impratio : float
        The ratio of the friction to the normal constraints' impedance (MuJoCo's
        ``impratio``); default 10. MuJoCo's contacts are soft, friction included: a grasp well
        inside its cone still creeps. Measured on the pinched box of the tests (grip 5 N, held
        above 1.05 times the μ that carries its weight): it slips 1.4 mm at ``impratio`` 1 and
        0.14 mm at 10, where the flip from slipping to held lies within 1 % of the analytic μ.
    margin : float
        Metres: contacts are detected at this distance, before the surfaces touch; default
        0.0005 (half a millimetre, small against a pad and against the objects).
    integrator : {"implicitfast", "Euler", "implicit", "RK4"}
        Default ``"implicitfast"`` (implicit in the joints' damping, which sets the closing
        speed: stable at any damping).
    solver : {"Newton", "CG", "PGS"}
        The constraint solver; default ``"Newton"`` (exact for a few contacts, and the one
        MuJoCo recommends with elliptic cones).
    iterations : int
        The solver's most iterations a step; default 100.
    tolerance : float
        The solver's tolerance; default 1e-10.
    multiccd : bool
        Several contact points between two convex shapes that touch along a face (MuJoCo's
        ``multiccd`` flag); default True: a pad on a flat face touches it at its corners, so the
        patch resists a torque about the closing axis as a pad does.
    contact_timeconst : float
        Seconds: the time constant of the contacts' ``solref`` (damping ratio 1); default
        0.004, twice the default step (the least MuJoCo allows; it is not tied to ``timestep``,
        so :meth:`halved` simulates the same contacts). MuJoCo's contacts are stiff in
        proportion to the bodies' masses, and its default of 0.02 s let a 20 N grip push the
        pads 7 mm into a 5 g tube and through its walls (the shared meshes' rod and tube: 13 %
        and 22 % held, and 10 % of the outcomes changed at half the step; at 0.004 s all hold,
        and none change). It must be at least twice ``timestep``.
    """

    timestep: float = 0.002
    cone: str = "elliptic"
    impratio: float = 10.0
    margin: float = 0.0005
    integrator: str = "implicitfast"
    solver: str = "Newton"
    iterations: int = 100
    tolerance: float = 1e-10
    multiccd: bool = True
    contact_timeconst: float = 0.004

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "timestep", _positive(self.timestep, "physics timestep", MAX_TIMESTEP)
        )
        check_option("physics cone", self.cone, CONES)
        object.__setattr__(self, "impratio", _positive(self.impratio, "physics impratio", 1e6))
        object.__setattr__(self, "margin", _non_negative(self.margin, "physics margin", 0.1))
        check_option("physics integrator", self.integrator, INTEGRATORS)
        check_option("physics solver", self.solver, SOLVERS)
        object.__setattr__(
            self,
            "iterations",
            whole_number(self.iterations, "physics iterations", minimum=1, maximum=10_000),
        )
        object.__setattr__(self, "tolerance", _non_negative(self.tolerance, "physics tolerance", 1))
        object.__setattr__(
            self,
            "contact_timeconst",
            _positive(self.contact_timeconst, "physics contact_timeconst", 1.0),
        )
        if self.contact_timeconst < 2 * self.timestep * (1 - 1e-12):
            from ..errors import InvalidGraspError

            raise InvalidGraspError(
                f"physics contact_timeconst = {self.contact_timeconst:g} s is below twice the "
                f"timestep ({self.timestep:g} s): MuJoCo would raise it to that without a word"
            )
        if not isinstance(self.multiccd, bool):
            from ..errors import InvalidGraspError

            raise InvalidGraspError(
                f"physics multiccd must be True or False, got {self.multiccd!r}"
            )

    def halved(self) -> Physics:
        """The same settings at half the timestep (for :func:`timestep_check`)."""
        return replace(self, timestep=self.timestep / 2)

    def as_dict(self) -> dict[str, Any]:
        """The fields, for a table's metadata."""
        return asdict(self)


@dataclass(frozen=True)
class Protocol:
    r"""What a trial does to a grasp: close, lift, hold, shake (see :mod:`._settings`).

    Attributes
    ----------
    grip_force : float
        Newtons each finger pushes with while closing and after: the force limit; default 20.
    close_speed : float
        Metres per second at which an unloaded finger closes (the joint damping is
        ``grip_force / close_speed``); default 0.2.
    close_time : float
        Seconds of closing, gravity off; default 0.3 (the default jaws, 85 mm apart, meet in
        about 0.21 s).
    lift_height : float
        Metres the palm rises, against gravity; default 0.1.
    lift_time : float
        Seconds of the lift (minimum jerk: a peak acceleration of 5.8 h / T^2, 0.65 g for the
        defaults); default 0.3.
    hold_time : float
        Seconds of holding still after the lift; default 0.4.
    tugs : int
        The number of linear tugs, and of angular tugs; default 2 (0: no shaking).
    tug_time : float
        Seconds of one tug (one sine period); default 0.2.
    shake_distance : float
        Metres: the amplitude of a linear tug; default 0.01 (a peak acceleration of
        :math:`(2\pi/T)^2 A`, 9.9 m/s² for the defaults).
    shake_angle : float
        Radians: the amplitude of an angular tug about an axis through the grasp centre;
        default 0.3.
    density : float
        kg/m³ of the object (its mass is the density times its volume); default 1000 (water).
    gripper_mass : float
        kg of each finger (the palm weighs four times as much); default 0.05. The gripper is
        compensated for gravity: only the object falls.

    Raises
    ------
    InvalidGraspError
        If a field is not a finite number in its range (forces, times, the density and masses
        positive; heights, distances, angles and tugs may be 0).
    """

    grip_force: float = 20.0
    close_speed: float = 0.25
    close_time: float = 0.25
    lift_height: float = 0.1
    lift_time: float = 0.3
    hold_time: float = 0.2
    tugs: int = 2
    tug_time: float = 0.25
    shake_distance: float = 0.008
    shake_angle: float = 0.15
    density: float = 1000.0
    gripper_mass: float = 0.05

    def __post_init__(self) -> None:
        for name, upper in (
            ("grip_force", 1e5),
            ("close_speed", 100.0),
            ("close_time", 60.0),
            ("lift_time", 60.0),
            ("tug_time", 60.0),
            ("density", 1e5),
            ("gripper_mass", 1e3),
        ):
            object.__setattr__(
                self, name, _positive(getattr(self, name), f"protocol {name}", upper)
            )
        for name, upper in (
            ("lift_height", 10.0),
            ("hold_time", 60.0),
            ("shake_distance", 1.0),
            ("shake_angle", 3.2),
        ):
            value = _non_negative(getattr(self, name), f"protocol {name}", upper)
            object.__setattr__(self, name, value)
        object.__setattr__(
            self, "tugs", whole_number(self.tugs, "protocol tugs", minimum=0, maximum=100)
        )

    @property
    def duration(self) -> float:
        """Seconds of simulated time of one trial."""
        return self.close_time + self.lift_time + self.hold_time + 2 * self.tugs * self.tug_time

    def as_dict(self) -> dict[str, Any]:
        """The fields, for a table's metadata."""
        return asdict(self)
