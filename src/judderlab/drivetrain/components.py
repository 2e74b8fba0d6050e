"""Drivetrain components: frozen dataclasses, SI units.

Nodes are named rotating shafts. A node is an :class:`Inertia`, the fixed node
``"ground"`` (or a :class:`Fixed` of another name), or the node a :class:`SpeedSource`
drives (which may be a massless node such as ``"motor"``).

Sign convention for two-node elements: relative quantities are node ``b`` minus node
``a`` (``w_rel = w_b - w_a``); an element's torque ``tau`` is the torque it applies to
node ``b`` [N*m]; node ``a`` receives ``-tau``. A brake is a clutch with ``a = ground``,
so its ``w_rel`` is the braked node's speed.

Clutch modes follow Modelica.Mechanics.Rotational.Components.Clutch: +1 forward slip
(w_rel > 0), 0 stuck, -1 backward slip, 2 free (normal force <= 0). A clutch with a
dynamic friction law (LuGre, Dahl) has no stuck mode: it reports +1 while w_rel >= 0,
-1 while w_rel < 0, and 2 when free.
"""

from __future__ import annotations

from dataclasses import dataclass

from judderlab.drivetrain.signals import Signal, as_signal
from judderlab.friction.laws import FrictionLaw

__all__ = [
    "GROUND",
    "Inertia",
    "Fixed",
    "SpringDamper",
    "Damper",
    "Gear",
    "Clutch",
    "Brake",
    "TorqueSource",
    "SpeedSource",
    "mean_radius_uniform_wear",
    "MODE_FORWARD",
    "MODE_STUCK",
    "MODE_BACKWARD",
    "MODE_FREE",
]

GROUND = "ground"
MODE_FORWARD, MODE_STUCK, MODE_BACKWARD, MODE_FREE = 1, 0, -1, 2


def mean_radius_uniform_wear(outer_radius, inner_radius):
    """Mean friction radius under uniform wear.

    r_m = (2/3) (r_a^3 - r_i^3) / (r_a^2 - r_i^2), Eq. (3.14) in [1] (thesis §3.17).

    Parameters
    ----------
    outer_radius, inner_radius : float or array_like
        facing radii r_a > r_i >= 0. [m]

    Returns
    -------
    float or ndarray
        mean radius. [m]
    """
    ra, ri = outer_radius, inner_radius
    return (2.0 / 3.0) * (ra**3 - ri**3) / (ra**2 - ri**2)


@dataclass(frozen=True)
class Inertia:
    """Rotating inertia. J [kg*m^2], phi0 initial angle [rad], w0 initial speed [rad/s]."""

    name: str
    J: float
    phi0: float = 0.0
    w0: float = 0.0


@dataclass(frozen=True)
class Fixed:
    """A fixed node (speed zero) under another name than ``ground``."""

    name: str


@dataclass(frozen=True)
class SpringDamper:
    """Linear spring and damper in parallel between nodes a and b.

    tau (on b) = -stiffness (phi_b - phi_a - phi_rel0) - damping (w_b - w_a).
    stiffness [N*m/rad], damping [N*m*s/rad], phi_rel0 unstretched relative angle [rad].
    """

    name: str
    a: str
    b: str
    stiffness: float = 0.0
    damping: float = 0.0
    phi_rel0: float = 0.0


@dataclass(frozen=True)
class Damper:
    """Viscous damper from ``node`` to ground: tau = -damping * w. damping [N*m*s/rad]."""

    name: str
    node: str
    damping: float


@dataclass(frozen=True)
class Gear:
    """Ideal gear: phi_a = ratio * phi_b (Modelica IdealGear), lossless. ratio [-] != 0."""

    name: str
    a: str
    b: str
    ratio: float


@dataclass(frozen=True)
class Clutch:
    """Dry friction clutch between nodes a and b.

    Sliding torque (on b) = -sign(w_rel) * surfaces * F_n(t) * r_m * mu(r_m |w_rel|);
    stuck while the torque needed to keep w_rel = 0 stays within the static capacity
    peak * surfaces * F_n * r_m * mu(0); free when F_n <= 0.

    Parameters
    ----------
    normal_force : Signal
        clamp load F_n(t). [N]
    friction : FrictionLaw, LuGreFriction or DahlFriction
        a static law mu(v) with v in [m/s], or a dynamic law of
        :mod:`judderlab.friction.dynamic` in its friction-coefficient form (forces per
        unit normal force): LuGre mu = sigma0 z + sigma1 dz/dt + sigma2 v with the
        bristle deflection z [m] at the mean radius and v = r_m w_rel [m/s] signed
        (sigma0 [1/m], sigma1, sigma2 [s/m], coulomb, static [-]); Dahl's state is mu.
        A dynamic clutch has no stick mode: its state (one extra ODE state) carries
        stiction, its torque on b is -surfaces * F_n(t) * r_m * mu(z, v) at all times
        while F_n > 0, ``peak`` is not used, and the state is reset to zero when the
        clutch opens (F_n <= 0: unloaded bristles) and held there while it is open.
        Networks with a dynamic clutch run on the reference integrator only (Radau).
    mean_radius : float
        r_m [m]; see :func:`mean_radius_uniform_wear` for facing radii.
    surfaces : int
        number of friction surfaces i (2 for a single-plate dry clutch). [-]
    peak : float
        static peak factor >= 1. [-]
    """

    name: str
    a: str
    b: str
    normal_force: Signal
    friction: FrictionLaw
    mean_radius: float
    surfaces: int = 2
    peak: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "normal_force", as_signal(self.normal_force))


@dataclass(frozen=True)
class Brake:
    """A clutch from ``node`` to ground (w_rel = w_node); same parameters as :class:`Clutch`,
    including dynamic friction laws (LuGre, Dahl)."""

    name: str
    node: str
    normal_force: Signal
    friction: FrictionLaw
    mean_radius: float
    surfaces: int = 2
    peak: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "normal_force", as_signal(self.normal_force))

    def as_clutch(self) -> Clutch:
        return Clutch(self.name, GROUND, self.node, self.normal_force, self.friction,
                      self.mean_radius, self.surfaces, self.peak)


@dataclass(frozen=True)
class TorqueSource:
    """Torque ``torque(t)`` [N*m] applied to ``node`` (reaction to ground)."""

    name: str
    node: str
    torque: Signal

    def __post_init__(self):
        object.__setattr__(self, "torque", as_signal(self.torque))


@dataclass(frozen=True)
class SpeedSource:
    """Prescribes the speed ``speed(t)`` [rad/s] of ``node``; phi0 its initial angle [rad].

    The node need not be an inertia (e.g. a motor shaft); if it is, the inertia is
    driven kinematically and its inertial torque counts in the source's work.
    """

    name: str
    node: str
    speed: Signal
    phi0: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "speed", as_signal(self.speed))
