"""The wear dynamometer as a drivetrain network (thesis §5.3).

An AC motor at a prescribed speed drives the clutch; the clutch disc carries the
exchangeable flywheel mass, which the clutch accelerates from rest to lock-up::

    motor (speed source, 1500 rpm) --clutch (i = 2)--> flywheel J = 2.0 kg*m^2

Components (their names are the result-column prefixes): ``motor`` (speed source on the
node ``motor``), ``clutch`` (a = motor, b = flywheel, so ``clutch.w_rel`` = w_flywheel -
w_motor < 0 while slipping and ``clutch.tau`` > 0 is the torque on the flywheel),
``flywheel`` (inertia).

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, §5.3; see docs/thesis.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = ["RPM", "DynoParameters", "dyno_network"]

from judderlab.units import RPM  # noqa: E402  [rad/s] per rpm, kept importable from here


@dataclass(frozen=True)
class DynoParameters:
    """Parameters of the KDK24 wear dynamometer; defaults from thesis §5.3.

    Attributes
    ----------
    inertia : float
        flywheel mass driven through the clutch. [kg*m^2] (2.0)
    motor_speed : float
        prescribed motor speed. [rad/s] (1500 rpm)
    outer_radius, inner_radius : float
        facing radii r_a, r_i. [m] (Ø200 / Ø134 mm standard facing: 0.100 / 0.067)
    surfaces : int
        friction surfaces i. [-] (2, single-plate dry clutch)
    normal_force : float
        diaphragm-spring clamp load F_n at the end of the ramp. [N] (1800; the thesis
        gives 1800 ± 200 N)
    ramp_duration : float
        time over which F_n rises linearly from 0 at closing. [s] (0.3, **[assumption]**
        the thesis gives no actuation time)
    """

    inertia: float = 2.0
    motor_speed: float = 1500.0 * RPM
    outer_radius: float = 0.100
    inner_radius: float = 0.067
    surfaces: int = 2
    normal_force: float = 1800.0
    ramp_duration: float = 0.3

    def __post_init__(self):
        for name in ("inertia", "motor_speed", "outer_radius", "normal_force", "ramp_duration"):
            check_number(getattr(self, name), name, positive=True, what="a finite value", field=f"dyno.{name}")
        if not (math.isfinite(self.inner_radius) and 0 <= self.inner_radius < self.outer_radius):
            raise ModelError(f"expected 0 <= inner_radius < outer_radius = {self.outer_radius!r} m, "
                             f"got {self.inner_radius!r}", field="dyno.inner_radius")
        if int(self.surfaces) != self.surfaces or self.surfaces < 1:
            raise ModelError(f"expected a whole number >= 1, got {self.surfaces!r}", field="dyno.surfaces")

    @property
    def mean_radius(self) -> float:
        """Mean friction radius under uniform wear, Eq. (3.14). [m] (0.0846 for Ø200/Ø134)"""
        from judderlab.drivetrain import mean_radius_uniform_wear

        return float(mean_radius_uniform_wear(self.outer_radius, self.inner_radius))

    @property
    def facing_area(self) -> float:
        """Friction area of one side of the facing, pi (r_a^2 - r_i^2). [m^2] (0.0173)"""
        return math.pi * (self.outer_radius**2 - self.inner_radius**2)

    @property
    def engagement_energy(self) -> float:
        """Energy dissipated by one engagement from rest to lock-up, J omega_motor^2 / 2. [J]

        With a prescribed motor speed the motor supplies J omega^2 (the torque times the
        motor speed over the slip); half is stored in the flywheel, half is dissipated
        in the clutch, whatever the friction law. 24.7 kJ with the defaults (the thesis
        quotes 25 kJ per engagement).
        """
        return 0.5 * self.inertia * self.motor_speed**2

    def with_(self, **changes) -> "DynoParameters":
        """A copy with some parameters changed (``dataclasses.replace``)."""
        return replace(self, **changes)


def dyno_network(friction, parameters: DynoParameters | None = None, normal_force=None):
    """The dynamometer as a :class:`~judderlab.drivetrain.Network`, flywheel at rest.

    Parameters
    ----------
    friction : FrictionLaw
        mu(v) of the facing, v in [m/s].
    parameters : DynoParameters, optional
        the KDK24 defaults if omitted.
    normal_force : Signal or float, optional
        clamp load F_n(t) [N]; default a :class:`~judderlab.drivetrain.Ramp` from 0 at
        t = 0 to ``parameters.normal_force`` over ``parameters.ramp_duration`` (so the
        parameter path ``clutch.normal_force.height`` sets the clamp load).

    Returns
    -------
    Network
        components ``motor``, ``clutch``, ``flywheel``.
    """
    from judderlab.drivetrain import Clutch, Constant, Inertia, Network, Ramp, SpeedSource

    p = DynoParameters() if parameters is None else parameters
    if normal_force is None:
        normal_force = Ramp(height=float(p.normal_force), duration=float(p.ramp_duration))
    return Network((
        SpeedSource("motor", "motor", Constant(float(p.motor_speed))),
        Inertia("flywheel", float(p.inertia)),
        Clutch("clutch", "motor", "flywheel", normal_force, friction, p.mean_radius, int(p.surfaces)),
    ))
