"""The judder bench as a drivetrain network (thesis §4.5 and §5.1-5.4).

An electric motor at a prescribed speed drives the clutch; the clutch disc sits on a long
torsion bar fixed at its far end, and an eddy-current brake adds (machine) damping::

    motor (speed source) --clutch--> disc J --bar K--> ground
                                          \\--brake C_maq--> ground

Components (their names are the result-column prefixes): ``motor`` (speed source on the
node ``motor``), ``clutch`` (a = motor, b = disc, so ``clutch.w_rel`` = w_disc - w_motor < 0
while the motor drags the disc), ``disc`` (inertia), ``bar`` (torsion spring to ground),
``brake`` (machine damping to ground).

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010; see docs/thesis.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = [
    "BenchParameters",
    "bench_network",
    "operating_sliding_speed",
    "clutch_damping_factor",
    "natural_frequency",
    "equilibrium_angle",
    "RPM",
]

from judderlab.units import RPM  # noqa: E402  [rad/s] per rpm, kept importable from here


_QUANTITIES = {"inertia": "inertia", "stiffness": "rotational_stiffness", "mean_radius": "length",
               "normal_force": "force", "motor_speed": "angular_velocity", "machine_damping": "rotational_damping"}


@dataclass(frozen=True)
class BenchParameters:
    """Parameters of the virtual judder bench; defaults are the thesis's (§5.2, §5.4).

    Attributes
    ----------
    inertia : float
        disc + bar inertia J. [kg*m^2] (0.035)
    stiffness : float
        torsion-bar stiffness K to ground. [N*m/rad] (100)
    mean_radius : float
        mean friction radius r_m. [m] (0.0845)
    surfaces : int
        friction surfaces i. [-] (2, single-plate dry clutch)
    normal_force : float
        clamp load F_n reached at the end of the engagement ramp. [N] (1800)
    motor_speed : float
        prescribed motor speed. [rad/s] (500 rpm; the programme also runs 200 and 800)
    machine_damping : float
        eddy-current brake damping C_maq to ground. [N*m*s/rad] (0.033, the first step
        of the bench's damping control)

    Each quantity may also be given as a unit string or a pint quantity
    (``BenchParameters(motor_speed="800 rpm", normal_force="1.8 kN")``); it is held in SI.
    A plain number is SI: ``motor_speed=500`` is 500 rad/s (4,775 rpm), not 500 rpm.
    """

    inertia: float = 0.035
    stiffness: float = 100.0
    mean_radius: float = 0.0845
    surfaces: int = 2
    normal_force: float = 1800.0
    motor_speed: float = 500.0 * RPM
    machine_damping: float = 0.033

    def __post_init__(self):
        from judderlab.quantity import coerce_fields

        coerce_fields(self, _QUANTITIES, prefix="bench.")
        for name in ("inertia", "stiffness", "mean_radius", "normal_force", "motor_speed"):
            check_number(getattr(self, name), name, positive=True, what="a finite value", field=f"bench.{name}")
        check_number(self.machine_damping, "machine_damping", nonnegative=True, what="a finite value",
                     field="bench.machine_damping")
        if int(self.surfaces) != self.surfaces or self.surfaces < 1:
            raise ModelError(f"expected a whole number >= 1, got {self.surfaces!r}", field="bench.surfaces")

    def with_(self, **changes) -> "BenchParameters":
        """A copy with some parameters changed (``dataclasses.replace``)."""
        return replace(self, **changes)


def operating_sliding_speed(parameters: BenchParameters) -> float:
    """Sliding speed at the mean radius while the disc oscillates about rest. [m/s]

    v_op = r_m * omega_motor (4.42 m/s at 500 rpm), the speed at which the local friction
    gradient sets the damping the clutch adds (docs/thesis.md, the judder bench).
    """
    return parameters.mean_radius * parameters.motor_speed


def clutch_damping_factor(parameters: BenchParameters) -> float:
    """i * F_n * r_m^2, the clutch's damping per unit friction gradient. [N*m*s/rad per s/m]

    While the disc slips, the clutch torque on it is i F_n r_m mu(r_m (omega_motor - w));
    its derivative with respect to the disc speed w is -i F_n r_m^2 mu'(v), so the
    clutch adds the damping i F_n r_m^2 mu' (a falling mu removes damping). With the
    thesis's parameters i F_n r_m^2 = 2 * 1800 * 0.0845^2 = 25.7 (docs/thesis.md, the judder bench).
    """
    return parameters.surfaces * parameters.normal_force * parameters.mean_radius**2


def natural_frequency(parameters: BenchParameters) -> float:
    """Undamped natural frequency sqrt(K/J) / (2 pi) of the disc on its bar. [Hz] (8.5)"""
    return math.sqrt(parameters.stiffness / parameters.inertia) / (2.0 * math.pi)


def equilibrium_angle(mu, parameters: BenchParameters) -> float:
    """Bar angle that balances the slipping clutch, theta_eq = i F_n r_m mu / K. [rad]

    mu : friction coefficient at the operating sliding speed. [-]
    """
    return parameters.surfaces * parameters.normal_force * parameters.mean_radius * mu / parameters.stiffness


def bench_network(friction, parameters: BenchParameters | None = None, normal_force=None):
    """The bench as a :class:`~judderlab.drivetrain.Network`.

    Parameters
    ----------
    friction : FrictionLaw
        mu(v) of the facing, v in [m/s].
    parameters : BenchParameters, optional
        the thesis defaults if omitted.
    normal_force : Signal or float, optional
        clamp load F_n(t) [N]; default: the engagement protocol's profile (see
        :meth:`judderlab.bench.protocol.EngagementProtocol.normal_force`) for the
        default protocol and ``parameters.normal_force``.

    Returns
    -------
    Network
        components ``motor``, ``clutch``, ``disc``, ``bar``, ``brake``; the disc starts
        at rest with the bar untwisted.
    """
    from judderlab.drivetrain import Clutch, Constant, Damper, Inertia, Network, SpeedSource, SpringDamper

    p = BenchParameters() if parameters is None else parameters
    if normal_force is None:
        from judderlab.bench.protocol import EngagementProtocol

        normal_force = EngagementProtocol().normal_force(p.normal_force)
    return Network((
        SpeedSource("motor", "motor", Constant(float(p.motor_speed))),
        Inertia("disc", float(p.inertia)),
        SpringDamper("bar", "disc", "ground", stiffness=float(p.stiffness)),
        Damper("brake", "disc", float(p.machine_damping)),
        Clutch("clutch", "motor", "disc", normal_force, friction, float(p.mean_radius), int(p.surfaces)),
    ))
